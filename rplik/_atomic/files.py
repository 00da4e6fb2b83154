"""Atomic, no-clobber writes of single files (:mod:`rplik._atomic` re-exports them).

A write goes to a temporary file in the target's folder, is flushed and ``fsync``-ed, and then
takes the target's name in one step (:func:`os.replace`, or :func:`os.link` when the target must
not exist yet). A reader, or a process killed at any point, sees either the complete old file or
the complete new one, never a partial file. The target itself is never opened, so a symlink
planted at the target's name is replaced, not followed. An existing target (a file, a directory
or a symlink, even a dangling one) is refused unless ``overwrite=True``.

Inside an :func:`rplik._atomic.output_set` block a finished file is not published at once: it
waits, complete and fsync-ed under its temporary name, and the set publishes all of its files
together when the block ends (:mod:`rplik._atomic.sets`).

This package imports only the standard library and :mod:`rplik.exceptions`, so every layer (the
pure-I/O :mod:`rplik.datasets` included) may use it.

Examples
--------
>>> import tempfile, pathlib
>>> target = pathlib.Path(tempfile.mkdtemp()) / "notes.txt"
>>> atomic_write(target, "first\\n").read_text()
'first\\n'
>>> try:
...     atomic_write(target, "second\\n")
... except OutputExistsError as exc:
...     print("refused:", "overwrite=True" in str(exc))
refused: True
>>> atomic_write(target, "second\\n", overwrite=True).read_text()
'second\\n'
"""

from __future__ import annotations

import contextlib
import contextvars
import errno
import os
import stat
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, Any

from rplik._atomic._fs import _alive, _exists, _fsync_folder
from rplik._atomic.journal import recover_interrupted
from rplik.exceptions import OutputError, OutputExistsError

#: The output set whose block is running in this context (rplik._atomic.sets), or None.
_CURRENT: contextvars.ContextVar[Any] = contextvars.ContextVar("rplik_output_set", default=None)


def current_set() -> Any:
    """The :class:`~rplik._atomic.sets.OutputSet` whose block runs in this context, or None."""
    return _CURRENT.get()


__all__ = [
    "atomic_open",
    "atomic_write",
    "check_output_dir",
    "check_output_file",
    "clean_stale_temps",
]


def _refuse_existing(path: Path, flag: str) -> None:
    kind = "symlink" if path.is_symlink() else "folder" if path.is_dir() else "file"
    raise OutputExistsError(
        f"{path}: the output {kind} exists; rplik does not overwrite files unless told to "
        f"({flag}). Nothing was written."
    )


def check_output_file(path: str | Path, *, overwrite: bool = False, flag: str = "") -> Path:
    """Check before any work that ``path`` can be written as a new file.

    Parameters
    ----------
    path : str or Path
        The file to be written.
    overwrite : bool, default False
        Whether an existing regular file (or symlink) may be replaced.
    flag : str, optional
        How the user allows overwriting (e.g. ``"--force"``), for the message; default
        ``"overwrite=True"``.

    Returns
    -------
    Path

    Raises
    ------
    OutputExistsError
        If the target exists and ``overwrite`` is False, or it is a folder.
    OutputError
        If the parent folder does not exist, is not a folder or is not writable.
    """
    path = Path(path)
    flag = flag or "overwrite=True"
    if path.is_dir() and not path.is_symlink():
        raise OutputExistsError(f"{path}: is a folder; the output must be a file name.")
    if _exists(path) and not overwrite:
        _refuse_existing(path, flag)
    _check_folder(path.parent if str(path.parent) else Path("."), what="the output's folder")
    return path


def check_output_dir(
    path: str | Path, names: tuple[str, ...] = (), *, overwrite: bool = False, flag: str = ""
) -> Path:
    """Check before any work that folder ``path`` can receive the files ``names``.

    The folder may exist or not (it is created later with its parents); the nearest existing
    ancestor must be a writable folder. Each of ``names`` (paths relative to ``path``) that
    already exists is refused unless ``overwrite``.

    Raises
    ------
    OutputExistsError
        If ``path`` is an existing non-folder, or one of ``names`` exists and not ``overwrite``.
    OutputError
        If the nearest existing ancestor is not a writable folder.
    """
    path = Path(path)
    flag = flag or "overwrite=True"
    if _exists(path) and not path.is_dir():
        raise OutputExistsError(
            f"{path}: exists and is not a folder; the output must be a folder. Nothing was written."
        )
    if path.is_dir():
        _check_folder(path, what="the output folder")
        if not overwrite:
            taken = [n for n in names if _exists(path / n)]
            if taken:
                raise OutputExistsError(
                    f"{path}: would overwrite {', '.join(taken)}; rplik does not overwrite "
                    f"files unless told to ({flag}). Nothing was written."
                )
        return path
    ancestor = path.parent
    while not _exists(ancestor) and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    _check_folder(ancestor, what=f"the nearest existing folder above {path}")
    return path


def _check_folder(folder: Path, *, what: str) -> None:
    if not folder.exists():
        raise OutputError(
            f"{folder}: {what} does not exist (create it first). Nothing was written."
        )
    if not folder.is_dir():
        raise OutputError(f"{folder}: {what} is not a folder. Nothing was written.")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(f"{folder}: {what} is not writable. Nothing was written.")


@contextlib.contextmanager
def atomic_open(
    path: str | Path,
    mode: str = "wb",
    *,
    overwrite: bool = False,
    encoding: str | None = None,
    newline: str | None = None,
) -> Iterator[IO[Any]]:
    """Open a temporary file that becomes ``path`` when the ``with`` block ends without error.

    Parameters
    ----------
    path : str or Path
        The target file.
    mode : {"wb", "w"}
        Binary or text.
    overwrite : bool, default False
        Replace an existing target. Otherwise an existing target is refused before anything is
        written, and again (atomically, by a hard link) when the new file takes its name.
    encoding, newline : str, optional
        For text mode (default UTF-8).

    Yields
    ------
    file object
        Write to it; do not close it.

    Raises
    ------
    OutputExistsError
        The target exists and ``overwrite`` is False.
    OutputError
        The folder is missing or not writable, or the device is full (``ENOSPC``), ...; the
        target is untouched and the temporary file removed.
    """
    if mode not in ("wb", "w"):
        raise ValueError(f"atomic_open writes with mode 'wb' or 'w', got {mode!r}")
    path = Path(path)
    check_output_file(path, overwrite=overwrite)
    folder = path.parent if str(path.parent) else Path(".")
    for where in (folder, folder.parent):  # a killed set's journal first: it needs its temps
        recover_interrupted(where)
    clean_stale_temps(path)
    try:
        fd, tmp_name = tempfile.mkstemp(dir=folder, prefix=_temp_prefix(path), suffix=_TEMP_SUFFIX)
    except OSError as exc:
        raise OutputError(f"{path}: cannot create a file in {folder}: {exc.strerror}") from None
    tmp = Path(tmp_name)
    done = False
    try:
        try:
            umask = os.umask(0)
            os.umask(umask)
            os.fchmod(fd, 0o666 & ~umask)
            if mode == "wb":
                handle: IO[Any] = os.fdopen(fd, "wb")
            else:
                handle = os.fdopen(fd, "w", encoding=encoding or "utf-8", newline=newline)
        except BaseException:
            os.close(fd)
            raise
        with handle:
            yield _opened(handle, path)
            handle.flush()
            os.fsync(handle.fileno())
        group = current_set()
        if group is None:
            _publish(tmp, path, overwrite)
        else:  # published with the rest of the set when its block ends
            group.add(tmp, path, overwrite)
        done = True
    except OSError as exc:
        if isinstance(exc, OutputError):
            raise
        detail = "the device is full" if exc.errno == errno.ENOSPC else exc.strerror or str(exc)
        raise OutputError(f"{path}: cannot write: {detail}. The target is untouched.") from None
    finally:
        if not done:
            with contextlib.suppress(OSError):
                tmp.unlink()


_TEMP_SUFFIX = ".tmp"


def _temp_prefix(path: Path) -> str:
    """``.<name>.<pid>.``: a temporary file names its target and the process writing it."""
    return f".{path.name}.{os.getpid()}."


def clean_stale_temps(path: str | Path) -> list[Path]:
    """Remove the temporary files a killed writer of ``path`` left beside it.

    A temporary file of :func:`atomic_open` is named ``.<name>.<pid>.<random>.tmp``; one whose
    process no longer exists can never be published and is removed. Those of running processes
    (another writer at work) are kept. On systems without POSIX process signals nothing is
    removed.

    Parameters
    ----------
    path : str or Path
        The target whose leftovers are removed.

    Returns
    -------
    list of Path
        The files removed.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / ".log.csv.999999999.x1.tmp").write_bytes(b"half a log")
    >>> [p.name for p in clean_stale_temps(folder / "log.csv")]
    ['.log.csv.999999999.x1.tmp']
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if os.name != "posix":
        return []
    head = f".{path.name}."
    removed = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return []
    for entry in entries:
        name = entry.name
        if not (name.startswith(head) and name.endswith(_TEMP_SUFFIX)):
            continue
        pid = name[len(head) :].split(".", 1)[0]
        if not pid.isdigit() or int(pid) == os.getpid() or _alive(int(pid)):
            continue
        try:
            if entry.is_file(follow_symlinks=False) or entry.is_symlink():
                os.unlink(entry.path)
                removed.append(Path(entry.path))
        except OSError:
            continue
    return removed


def _opened(handle: IO[Any], path: Path) -> IO[Any]:
    """Hook for tests (they swap it to simulate a full device); returns ``handle``."""
    return handle


def _publish(tmp: Path, path: Path, overwrite: bool) -> None:
    """Give ``tmp`` the name ``path``: replaced, or linked exclusively without ``overwrite``."""
    if overwrite:
        os.replace(tmp, path)  # replaces a symlink itself, never its target
    else:
        try:
            os.link(tmp, path, follow_symlinks=False)  # fails if anything took the name
        except FileExistsError:
            _refuse_existing(path, "overwrite=True")
        except OSError as exc:
            if exc.errno not in (errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EXDEV):
                raise
            if _exists(path):  # no hard links here (some network / FAT file systems)
                _refuse_existing(path, "overwrite=True")
            os.replace(tmp, path)
        else:
            tmp.unlink()
    _fsync_folder(path.parent if str(path.parent) else Path("."))


def atomic_write(
    path: str | Path,
    data: bytes | str | Callable[[IO[Any]], object],
    *,
    overwrite: bool = False,
    encoding: str = "utf-8",
) -> Path:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_open`).

    Parameters
    ----------
    path : str or Path
        The target file.
    data : bytes, str or callable
        The content, or a function that writes it to the binary file object it is given
        (e.g. ``lambda fh: fig.savefig(fh, format="png")``).
    overwrite : bool, default False
        Replace an existing target.
    encoding : str, default "utf-8"
        For ``str`` data.

    Returns
    -------
    Path
        ``path``.
    """
    with atomic_open(path, "wb", overwrite=overwrite) as fh:
        if isinstance(data, str):
            fh.write(data.encode(encoding))
        elif isinstance(data, (bytes, bytearray, memoryview)):
            fh.write(data)
        else:
            data(fh)
    return Path(path)


def is_regular_file(path: str | Path) -> bool:
    """Whether ``path`` resolves to a regular file (not a FIFO, device, socket or folder)."""
    try:
        return stat.S_ISREG(os.stat(path).st_mode)
    except OSError:
        return False
