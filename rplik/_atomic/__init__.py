"""The output layer: every file rplik writes goes through here.

* :func:`atomic_write`, :func:`atomic_open` (:mod:`rplik._atomic.files`): one file, written
  under a temporary name, fsync-ed and given its name in one step; a symlink at the target is
  replaced, never followed; no clobber unless ``overwrite=True``; a killed writer's temporary
  files are removed by the next write.
* :func:`output_set` (:mod:`rplik._atomic.sets`): the files of one command (or a log and its
  sidecar) appear together or not at all; one writer per folder at a time; a publication cut
  short by a kill is finished by the next write.

The package imports only the standard library and :mod:`rplik.exceptions`, so every layer (the
pure-I/O :mod:`rplik.datasets` included) may use it.
"""

from rplik._atomic.files import (
    atomic_open,
    atomic_write,
    check_output_dir,
    check_output_file,
    clean_stale_temps,
    is_regular_file,
)
from rplik._atomic.journal import recover_interrupted
from rplik._atomic.sets import LOCK_NAME, OutputSet, file_lock_name, output_set

__all__ = [
    "LOCK_NAME",
    "OutputSet",
    "atomic_open",
    "atomic_write",
    "check_output_dir",
    "check_output_file",
    "clean_stale_temps",
    "file_lock_name",
    "is_regular_file",
    "output_set",
    "recover_interrupted",
]
