"""The DaISy benchmark records: whitespace-separated columns of numbers, no header, no time.

DaISy (KU Leuven's Database for the Identification of Systems) ships each record as a plain
text table, one sample per line; its description says which column is which signal and the
sampling time is often not given. :func:`read_daisy` reads such a file into named columns and
names the line and column of anything that is not a number.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from rplik.exceptions import DataFormatError

__all__ = ["read_daisy"]

#: Most problems listed in one error (the rest are counted).
_MAX_PROBLEMS = 20


def read_daisy(
    path: str | Path, names: Sequence[str] = ("u", "y")
) -> dict[str, NDArray[np.float64]]:
    """Read a DaISy record: one sample per line, the columns in the order of ``names``.

    Parameters
    ----------
    path : str or Path
        The ``.dat`` file (e.g. ``robot_arm.dat``, the flexible robot arm: ``u`` the reaction
        torque, ``y`` the arm's acceleration, units not given by DaISy).
    names : sequence of str, default ("u", "y")
        One name per column.

    Returns
    -------
    dict of str to numpy.ndarray
        ``{name: (n,) float array}`` in file order.

    Raises
    ------
    DataFormatError
        If a line has another number of values than ``names``, a value is not a finite
        number, or the file holds no sample; each problem names the file, line and column.
    OSError
        If the file cannot be read.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "rec.dat"
    >>> _ = p.write_text("  1.0e-01  2.0\\n -3.5  4.0\\n")
    >>> {k: v.tolist() for k, v in read_daisy(p).items()}
    {'u': [0.1, -3.5], 'y': [2.0, 4.0]}
    """
    path = Path(path)
    names = list(names)
    width = len(names)
    rows: list[list[float]] = []
    problems: list[str] = []
    with open(path, encoding="utf-8") as handle:
        for lineno, line in enumerate(handle, start=1):
            fields = line.split()
            if not fields:
                continue
            if len(fields) != width:
                problems.append(
                    f"{path}, line {lineno}: {len(fields)} values, expected {width} "
                    f"({', '.join(names)})"
                )
                continue
            row = []
            for col, text in enumerate(fields, start=1):
                try:
                    value = float(text)
                except ValueError:
                    value = float("nan")
                if not np.isfinite(value):
                    problems.append(
                        f"{path}, line {lineno}, column {col} ({names[col - 1]}): {text!r} is not "
                        "a finite number"
                    )
                row.append(value)
            rows.append(row)
    if problems:
        more = len(problems) - _MAX_PROBLEMS
        shown = problems[:_MAX_PROBLEMS] + ([f"... and {more} more"] if more > 0 else [])
        raise DataFormatError(f"{path} is not a DaISy table of {width} columns", shown)
    if not rows:
        raise DataFormatError(f"{path} holds no sample")
    table = np.array(rows, dtype=float)
    return {name: np.ascontiguousarray(table[:, j]) for j, name in enumerate(names)}
