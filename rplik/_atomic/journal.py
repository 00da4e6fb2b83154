"""The journal of a set's publication, and the recovery of one a kill cut short.

Before an :class:`~rplik._atomic.sets.OutputSet` gives its files their names it writes a journal
(``.rplik-journal.<pid>.<random>.json``: each temporary file and its target, relative to the
journal's folder) beside its first file. :func:`recover_interrupted` finishes the publication of
a journal whose process is gone, before any other write into that folder.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from pathlib import Path

from rplik._atomic._fs import _alive, _exists, _fsync_folder

__all__ = ["JOURNAL_PREFIX", "recover_interrupted", "write_journal"]

#: The name every journal starts with.
JOURNAL_PREFIX = ".rplik-journal."


def write_journal(staged: list[tuple[Path, Path, bool]]) -> Path:
    """The journal of a publication, written atomically beside the first target."""
    folder = staged[0][1].parent if str(staged[0][1].parent) else Path(".")
    moves = [
        [os.path.relpath(tmp, folder), os.path.relpath(target, folder), overwrite]
        for tmp, target, overwrite in staged
    ]
    text = json.dumps({"pid": os.getpid(), "moves": moves})
    fd, name = tempfile.mkstemp(dir=folder, prefix=f"{JOURNAL_PREFIX}{os.getpid()}.", suffix=".w")
    with os.fdopen(fd, "w", encoding="utf-8") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    journal = Path(name[: -len(".w")] + ".json")
    os.replace(name, journal)
    _fsync_folder(folder)
    return journal


def recover_interrupted(folder: str | Path) -> list[Path]:
    """Finish the publications that killed writers left in ``folder``; the files published.

    A journal whose process is gone names temporary files that are complete (they were
    fsync-ed before the journal was written); each still present takes its target's name as the
    set meant it to (replaced, or linked where nothing holds the name yet). Then the journal is
    removed. Journals of running processes are left alone.

    Parameters
    ----------
    folder : str or Path
        Where to look.

    Returns
    -------
    list of Path
        The targets this call published.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> recover_interrupted(pathlib.Path(tempfile.mkdtemp()))
    []
    """
    folder = Path(folder)
    published: list[Path] = []
    try:
        entries = [e for e in os.scandir(folder) if e.name.startswith(JOURNAL_PREFIX)]
    except OSError:
        return published
    for entry in entries:
        pid = entry.name[len(JOURNAL_PREFIX) :].split(".", 1)[0]
        if not pid.isdigit() or int(pid) == os.getpid() or _alive(int(pid)):
            continue
        if entry.name.endswith(".w"):  # killed while writing its journal: nothing published
            with contextlib.suppress(OSError):
                os.unlink(entry.path)
            continue
        if not entry.name.endswith(".json"):
            continue
        try:
            moves = json.loads(Path(entry.path).read_text(encoding="utf-8"))["moves"]
        except (OSError, ValueError, KeyError, TypeError):
            continue  # not a journal rplik wrote: left for a person to look at
        for tmp_name, target_name, overwrite in moves:
            tmp, target = folder / tmp_name, folder / target_name
            if not tmp.exists():
                continue  # published before the kill
            try:
                if overwrite or not _exists(target):
                    os.replace(tmp, target)
                    published.append(target)
                else:
                    tmp.unlink()
            except OSError:
                continue
        with contextlib.suppress(OSError):
            os.unlink(entry.path)
        _fsync_folder(folder)
    return published
