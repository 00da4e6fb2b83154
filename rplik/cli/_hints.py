"""What to type next: a library error translated into the flags of the command line.

The library's messages name its Python API (``map foreign columns with a ColumnMap``,
``locked_joints``); a command line user needs the flag that does the same. Each function
here looks at the user's input after an error and returns one hint line, or ``None`` when it
has nothing better to say than the error itself.
"""

from __future__ import annotations

import csv
import os
import stat
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

__all__ = [
    "column_map_hint",
    "header_columns",
    "load_model",
    "lock_hint",
    "log_joints",
    "with_lock",
]

#: Bytes read from the start of a log to find its column header line.
HEADER_BYTES = 1 << 20


def header_columns(path: Path) -> list[str]:
    """The column names on the header line of a CSV log (after its ``#`` lines).

    Reads at most :data:`HEADER_BYTES` bytes of a regular file (a FIFO or a device is not
    opened for reading); returns ``[]`` where the file cannot be read or has no header line
    there (the loader's own error says why).
    """
    try:  # never block on a FIFO or a device: only a regular file is read
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError:
        return []
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            return []
        data = os.read(fd, HEADER_BYTES)
    except OSError:
        return []
    finally:
        os.close(fd)
    for raw in data.removeprefix(b"\xef\xbb\xbf").splitlines():
        if raw.startswith(b"#"):
            continue
        try:
            return [n.strip() for n in next(csv.reader([raw.decode("utf-8")]))]
        except (UnicodeDecodeError, csv.Error, StopIteration):
            return []
    return []


def column_map_hint(paths: Sequence[Path], column_maps: Mapping[str, str]) -> str | None:
    """``try --column-map NAME`` where the logs' header holds every column of a known map.

    Parameters
    ----------
    paths : sequence of Path
        The log files (one log joined column-wise).
    column_maps : mapping of str to str
        ``--column-map`` choice -> name of the :class:`~rplik.datasets.ColumnMap` in
        :mod:`rplik.datasets.maps`.

    Returns
    -------
    str or None
        The hint, or ``None`` where no known map fits the header.
    """
    from rplik.datasets import maps

    present = {name for p in paths for name in header_columns(p)}
    if not present:
        return None
    for choice, attr in column_maps.items():
        cmap = getattr(maps, attr)
        if set(cmap.columns) | set(cmap.ignore) <= present:
            robot = cmap.metadata.get("robot", choice)
            return (
                f"The header has every column of the {robot} log format: try --column-map {choice}"
            )
    return None


def log_joints(columns: Sequence[str]) -> int:
    """Joints 1..n that have a position column ``q{j}_rad`` or ``q{j}_m``, counted from 1."""
    have = set(columns)
    n = 0
    while f"q{n + 1}_rad" in have or f"q{n + 1}_m" in have:
        n += 1
    return n


def with_lock(spec: str, joints: Sequence[str]) -> str:
    """The ``urdf:`` spec with ``joints`` added to its ``lock=`` option.

    Examples
    --------
    >>> with_lock("urdf:panda", ["j8", "j9"])
    'urdf:panda?lock=j8,j9'
    >>> with_lock("urdf:arm.urdf?inertia=warn&lock=a", ["b"])
    'urdf:arm.urdf?inertia=warn&lock=a,b'
    """
    path, sep, query = spec.partition("?")
    options = query.split("&") if sep else []
    for i, option in enumerate(options):
        if option.startswith("lock="):
            options[i] = "lock=" + ",".join(filter(None, [option[len("lock=") :], *joints]))
            break
    else:
        options.append("lock=" + ",".join(joints))
    return f"{path}?{'&'.join(options)}"


def lock_hint(spec: str, robot: Any, columns: Sequence[str]) -> str | None:
    """Name the model's joints the log lacks, and the ``--model`` that locks them.

    Parameters
    ----------
    spec : str
        The ``--model`` text, ``urdf:...`` or ``dh:...``.
    robot : SerialManipulator
        The model it names.
    columns : sequence of str
        The log's columns (after any column map).

    Returns
    -------
    str or None
        The hint, or ``None`` where the log has every joint of the model or is missing some
        in the middle (then the error's own column name is the better help).
    """
    n = log_joints(columns)
    if n == 0 or n >= robot.n_joints:
        return None
    extra = list(robot.joint_names[n:])
    which = f"joint {n + 1}" if len(extra) == 1 else f"joints {n + 1}-{robot.n_joints}"
    names = ", ".join(extra)
    verb = "has" if len(extra) == 1 else "have"
    if not spec.startswith("urdf:"):
        return (
            f"The model has {robot.n_joints} joints and the log {n}: its {which} ({names}) "
            f"{verb} no columns. Remove them from the DH file, or log them."
        )
    return (
        f"The model has {robot.n_joints} joints and the log {n}: its {which} ({names}) "
        f"{verb} no columns. Lock {'it' if len(extra) == 1 else 'them'} at 0 with "
        f"--model '{with_lock(spec, extra)}'"
    )


def load_model(spec: str, **kwargs: Any) -> Any:
    """:func:`rplik.robots.spec.load_model_spec`, its ``locked_joints=`` advice as ``?lock=``.

    A URDF joint rplik cannot handle (floating, planar, ...) is refused with the Python
    advice ``Freeze it with locked_joints={'name': 0.0}``; on the command line that is the
    model's ``?lock=name`` option, spelled out in full.
    """
    import re

    from rplik.exceptions import ParameterError
    from rplik.robots.spec import load_model_spec

    try:
        return load_model_spec(spec, **kwargs)
    except ParameterError as exc:
        match = re.search(r"Freeze it with locked_joints=\{'([^']+)': 0\.0\}\.", str(exc))
        if match is None or not spec.startswith("urdf:"):
            raise
        text = str(exc)[: match.start()] + f"Lock it with --model '{with_lock(spec, [match[1]])}'."
        raise ParameterError(text) from exc
