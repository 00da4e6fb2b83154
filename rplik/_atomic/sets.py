"""Files that appear together or not at all: a command's outputs, a log and its sidecar.

Inside ``with output_set(folder):`` every :func:`~rplik._atomic.atomic_open` /
:func:`~rplik._atomic.atomic_write` (of this thread) writes its file completely under a
temporary name and waits. When the block ends without error the set publishes all its files
back to back, in the order they were written; when it ends with an error, none.

* **One writer at a time.** ``output_set(folder)`` first creates ``folder/.rplik-lock``
  exclusively (holding the writer's pid). A second process that wants the folder gets a clear
  :class:`~rplik.exceptions.OutputExistsError` at once, so of two racing commands exactly one
  writes; a lock whose process is gone is taken over.
* **No clobber, all or nothing.** Without ``overwrite`` each file takes its name by a hard link,
  which fails if anything holds the name; if one fails, the files this set already published
  are removed again and nothing of it is left.
* **A kill cannot leave half a set.** Before publishing, the set writes a journal
  (``.rplik-journal.<pid>.<random>.json``: each temporary file and its target) into the folder
  of its first file. A process killed while publishing leaves the journal and the temporary
  files it names; the next write into that folder (any :func:`atomic_open` there, or the next
  ``output_set``) finishes the publication before anything else (:func:`recover_interrupted`):
  the set becomes the complete new one. A process killed before its journal was written never
  published anything: its temporary files are removed as stale.

A reader that wants the guarantee without writing (a loader) retries when it finds the pair of
a log and a sidecar that do not belong together (:func:`rplik.datasets.load_encoder_log`).
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path

from rplik._atomic._fs import _alive, _exists, _fsync_folder
from rplik._atomic.files import _CURRENT, _publish
from rplik._atomic.journal import recover_interrupted, write_journal
from rplik.exceptions import OutputError, OutputExistsError

__all__ = ["LOCK_NAME", "OutputSet", "file_lock_name", "output_set"]

#: The lock file of a folder being written by an :func:`output_set`.
LOCK_NAME = ".rplik-lock"


class OutputSet:
    """Files written completely and not yet published (see the module's description).

    Parameters
    ----------
    folder : Path, optional
        The folder the set writes into, locked while it runs; None: no lock (a set of a few
        files named by their caller, e.g. a log and its sidecar).

    Attributes
    ----------
    staged : list of tuple
        ``(temporary file, target, overwrite)`` in the order written.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from rplik._atomic import atomic_write
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> with output_set(d):
    ...     _ = atomic_write(d / "a.txt", "a")
    ...     print((d / "a.txt").exists())  # not yet: published when the block ends
    False
    >>> sorted(p.name for p in d.iterdir())
    ['a.txt']
    """

    def __init__(self, folder: Path | None = None) -> None:
        self.folder = folder
        self.staged: list[tuple[Path, Path, bool]] = []

    def add(self, tmp: Path, target: Path, overwrite: bool) -> None:
        """Hold ``tmp`` (complete, fsync-ed) until the set publishes it as ``target``."""
        if any(t == target for _, t, _ in self.staged):
            raise OutputError(f"{target}: written twice in one output set")
        self.staged.append((tmp, target, overwrite))

    def discard(self) -> None:
        """Remove every held temporary file (the block failed): nothing is published."""
        for tmp, _, _ in self.staged:
            with contextlib.suppress(OSError):
                tmp.unlink()
        self.staged.clear()

    def publish(self) -> None:
        """Give every held file its name, back to back, under a journal (see the module)."""
        if not self.staged:
            return
        journal = write_journal(self.staged)
        done: list[tuple[Path, bool]] = []
        try:
            for tmp, target, overwrite in self.staged:
                existed = overwrite and _exists(target)
                _publish(tmp, target, overwrite)
                done.append((target, existed))
        except BaseException:
            # an exclusive link failed (a racing writer took a name): undo this set's new names
            for target, existed in done:
                if not existed:
                    with contextlib.suppress(OSError):
                        os.unlink(target)
            self.discard()
            with contextlib.suppress(OSError):
                journal.unlink()
            raise
        journal.unlink()
        _fsync_folder(journal.parent)
        self.staged.clear()


@contextlib.contextmanager
def output_set(
    folder: str | Path | None = None, *, lock_name: str = LOCK_NAME
) -> Iterator[OutputSet]:
    """Publish every file written inside the block together, or none (see the module).

    Parameters
    ----------
    folder : str or Path, optional
        The output folder: locked for the block (created if missing) and recovered first. None:
        no lock. A set inside another set's block joins the outer one.
    lock_name : str, optional
        The lock file's name in ``folder``: the default locks the whole folder (a command's
        output folder); :func:`file_lock_name` locks one output file's name in a shared folder.

    Yields
    ------
    OutputSet

    Raises
    ------
    OutputExistsError
        Another running process holds the folder's lock; or, at the end, a file without
        ``overwrite`` found its name taken (nothing of the set is left).
    """
    if folder is not None:
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
    outer = _CURRENT.get()
    if outer is not None:  # one set per context: its lock and its publication
        yield outer
        return
    lock = None
    if folder is not None:
        recover_interrupted(folder)
        lock = _take_lock(folder, lock_name)
    group = OutputSet(folder)
    token = _CURRENT.set(group)
    try:
        try:
            yield group
        except BaseException:
            group.discard()
            raise
        finally:
            _CURRENT.reset(token)
        group.publish()
    finally:
        if lock is not None:
            with contextlib.suppress(OSError):
                lock.unlink()


def file_lock_name(path: str | Path) -> str:
    """The lock name of one output file (``.<name>.rplik-lock``), for :func:`output_set`.

    Examples
    --------
    >>> file_lock_name("runs/run1.csv")
    '.run1.csv.rplik-lock'
    """
    return f".{Path(path).name}{LOCK_NAME}"


def _take_lock(folder: Path, lock_name: str) -> Path:
    lock = folder / lock_name
    for _ in range(3):
        try:
            fd = os.open(lock, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        except FileExistsError:
            holder = _lock_holder(lock)
            if holder is not None and _alive(holder) and holder != os.getpid():
                what = "this folder" if lock_name == LOCK_NAME else lock_name[1 : -len(LOCK_NAME)]
                raise OutputExistsError(
                    f"{folder}: another rplik process (pid {holder}) is writing {what} now; "
                    "wait for it, or choose another output. Nothing was written."
                ) from None
            with contextlib.suppress(OSError):  # its process is gone: a stale lock
                lock.unlink()
            continue
        except OSError as exc:
            raise OutputError(f"{folder}: cannot lock the output folder: {exc.strerror}") from None
        with os.fdopen(fd, "w", encoding="ascii") as fh:
            fh.write(str(os.getpid()))
        return lock
    raise OutputError(f"{folder}: could not take the output folder's lock {LOCK_NAME}")


def _lock_holder(lock: Path) -> int | None:
    try:
        text = lock.read_text(encoding="ascii").strip()
    except (OSError, UnicodeDecodeError):
        return None
    return int(text) if text.isdigit() else None
