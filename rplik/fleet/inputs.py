"""The logs of a fleet: a list of files, a glob pattern or a folder, in a fixed order."""

from __future__ import annotations

import glob
from collections.abc import Iterable
from pathlib import Path

from rplik.exceptions import ParameterError

__all__ = ["GLOB_CHARS", "is_pattern", "resolve_logs"]

#: Characters that make a LOG argument a glob pattern.
GLOB_CHARS = frozenset("*?[")

#: Suffixes of log files picked up from a folder.
LOG_SUFFIXES = (".csv", ".csv.gz", ".parquet")


def is_pattern(text: str | Path) -> bool:
    """Whether ``text`` is a glob pattern (holds ``*``, ``?`` or ``[``)."""
    return bool(GLOB_CHARS & set(str(text)))


def _expand(item: str | Path) -> list[str]:
    s = str(item)
    if is_pattern(s):
        found = sorted(glob.glob(s, recursive=True))
        if not found:
            raise ParameterError(f"The glob pattern {s!r} matches no file.")
        return found
    p = Path(s)
    if p.is_dir():
        found = sorted(str(f) for f in p.iterdir() if f.is_file() and f.name.endswith(LOG_SUFFIXES))
        if not found:
            raise ParameterError(f"The folder {s!r} holds no log ({', '.join(LOG_SUFFIXES)}).")
        return found
    return [s]  # a missing file becomes that log's error row


def resolve_logs(logs: str | Path | Iterable[str | Path]) -> list[str]:
    """The log paths of ``logs``, in order: a list as given, a glob or folder sorted by name.

    Parameters
    ----------
    logs : str, Path or iterable of them
        Files, glob patterns (``"logs/*.csv"``, ``**`` recursive) or folders (their ``.csv``,
        ``.csv.gz`` and ``.parquet`` files).

    Returns
    -------
    list of str
        The paths; a file that does not exist is kept (its row will carry the error).

    Raises
    ------
    ParameterError
        If ``logs`` is empty, or a pattern or folder matches nothing.

    Examples
    --------
    >>> resolve_logs(["b.csv", "a.csv"])
    ['b.csv', 'a.csv']
    """
    items = [logs] if isinstance(logs, (str, Path)) else list(logs)
    out = [p for item in items for p in _expand(item)]
    if not out:
        raise ParameterError("The 'logs' parameter holds no log.")
    return out
