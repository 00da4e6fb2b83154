"""Checks of an encoder log's columns and values (all vectorised).

Every check appends located messages to a :class:`~rplik.datasets._csvread.Problems` list so the
loader can raise one :class:`~rplik.exceptions.DataFormatError` naming every problem at once.
Recoverable oddities (irregular sampling, gaps) are returned as warning texts instead.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rplik.datasets._csvread import Problems
from rplik.datasets.schema import (
    NAME_FORM,
    TIME_COLUMN,
    ColumnSpec,
    NotASchemaName,
    SchemaProblem,
    parse_column,
)
from rplik.datasets.units import EncoderResolution

__all__ = [
    "check_columns",
    "check_resolutions",
    "check_time",
    "check_values",
    "sampling_warnings",
]

#: Relative spread of the sampling interval, (max - min) / median, above which sampling is
#: called irregular.
IRREGULAR_TOLERANCE = 0.01
#: A step longer than this many median steps is a gap.
GAP_FACTOR = 2.0
#: Largest encoder count magnitude read exactly (cells are parsed as float64).
MAX_COUNTS = 2**53


def check_columns(
    names: Sequence[str],
    problems: Problems,
    header_line: int,
    required: Sequence[str] = (),
) -> list[ColumnSpec | None]:
    """Parse every column name; report unknown names/units, duplicates, missing columns.

    Returns
    -------
    list of ColumnSpec or None
        One entry per column, ``None`` where the name is invalid.
    """
    specs: list[ColumnSpec | None] = []
    seen: dict[str, int] = {}
    foreign: list[tuple[int, str]] = []  # one problem for all of them: a foreign log
    first = ""
    for j, name in enumerate(names, start=1):
        if name in seen:
            problems.add(
                f"duplicated column (first at column {seen[name]})", header_line, (j, name)
            )
            specs.append(None)
            continue
        seen[name] = j
        try:
            specs.append(parse_column(name))
        except NotASchemaName as exc:
            if name:  # an empty name has its own problem already
                foreign.append((j, name))
                first = first or str(exc)
            specs.append(None)
        except SchemaProblem as exc:
            if name:
                problems.add(str(exc), header_line, (j, name))
            specs.append(None)
    if len(foreign) == 1:
        problems.add(first, header_line, foreign[0])
    elif foreign:
        problems.add(
            f"{len(foreign)} columns are not schema column names: {compact_names(foreign)}; "
            f"a schema name is {NAME_FORM}",
            header_line,
        )
    for name in [TIME_COLUMN, *required]:
        if name not in seen:
            problems.add(f"missing column '{name}'", header_line)

    # One joint, one kind: q1_rad with qd1_m_s, or q1_rad with q1_m, is contradictory.
    kinds: dict[int, tuple[str, str]] = {}
    for j, spec in enumerate(specs, start=1):
        if spec is None or spec.joint is None or spec.joint_type is None:
            continue
        if spec.joint in kinds and kinds[spec.joint][0] != spec.joint_type:
            other = kinds[spec.joint][1]
            problems.add(
                f"joint {spec.joint} is {spec.joint_type} here but {kinds[spec.joint][0]} in "
                f"'{other}'",
                header_line,
                (j, spec.name),
            )
        else:
            kinds.setdefault(spec.joint, (spec.joint_type, spec.name))
    return specs


def compact_names(columns: Sequence[tuple[int, str]], most: int = 12) -> str:
    """Column names for a message, numbered runs shortened: ``'q1'..'q7' (columns 2-8)``.

    ``columns`` holds ``(column number, name)`` pairs in header order; runs of three or more
    names that differ only by a joint number counting up by one are shown by their ends. At
    most ``most`` entries are listed, then a count of the rest.

    Examples
    --------
    >>> compact_names([(1, "t"), (2, "q1"), (3, "q2"), (4, "q3"), (5, "x")])
    "'t', 'q1'..'q3', 'x' (columns 1-5)"
    """
    runs: list[list[str]] = []
    last: tuple[str, int, str] | None = None
    for _, name in columns:
        m = _NUMBERED.fullmatch(name)
        key = (m[1], int(m[2]), m[3]) if m else None
        if key and last and key[0::2] == last[0::2] and key[1] == last[1] + 1:
            runs[-1].append(name)
        else:
            runs.append([name])
        last = key
    shown = [
        f"'{r[0]}'..'{r[-1]}'" if len(r) >= 3 else ", ".join(f"'{n}'" for n in r)
        for r in runs[:most]
    ]
    rest = sum(len(r) for r in runs[most:])
    more = f" and {rest} more" if rest else ""
    numbers = [j for j, _ in columns]
    span = numbers[-1] - numbers[0] + 1 == len(numbers)
    where = f"columns {numbers[0]}-{numbers[-1]}" if span else f"{len(numbers)} columns"
    return f"{', '.join(shown)}{more} ({where})"


_NUMBERED = re.compile(r"(.*?)(\d+)(\D*)")

#: The largest magnitude a value of a robot log may have in its unit (rad, deg, m, mm, s, N·m,
#: N, A, ...): 1e15 is beyond any robot's position, speed, effort or current in any of them, and
#: one such cell would otherwise dominate a fit without naming its line.
MAX_ABS_VALUE = 1e15


def check_values(
    names: Sequence[str],
    specs: Sequence[ColumnSpec | None],
    values: Sequence[NDArray[np.float64]],
    empty: Sequence[NDArray[np.bool_]],
    lines: NDArray[np.int64],
    problems: Problems,
) -> None:
    """Report NaN / infinite cells, absurd magnitudes, and encoder counts that are not integers."""
    columns = zip(names, specs, values, empty, strict=True)
    for j, (name, spec, col, blank) in enumerate(columns, start=1):
        finite = np.isfinite(col)
        nan = np.isnan(col) & ~blank
        inf = ~finite & ~np.isnan(col)
        problems.add_cells("NaN value", lines[nan], (j, name))
        problems.add_cells("infinite value", lines[inf], (j, name))
        if spec is None or spec.unit != "counts":
            absurd = finite & (np.abs(col) > MAX_ABS_VALUE)
            problems.add_cells(
                f"|value| above {MAX_ABS_VALUE:g}: not a measurement of a robot in any unit "
                "the schema knows (a corrupted cell, or a logger that overflowed)",
                lines[absurd],
                (j, name),
            )
        if spec is not None and spec.unit == "counts":
            frac = finite & (col != np.round(col))
            problems.add_cells("encoder counts must be whole numbers", lines[frac], (j, name))
            huge = finite & (np.abs(col) > MAX_COUNTS)
            problems.add_cells(
                "encoder count outside ±2⁵³ (not exactly representable; neighbouring counts "
                "would collide)",
                lines[huge],
                (j, name),
            )


def check_time(
    t: NDArray[np.float64], lines: NDArray[np.int64], column: int, problems: Problems
) -> None:
    """Report time stamps that repeat or go backwards (t must increase strictly)."""
    if t.size < 2:
        return
    with np.errstate(over="ignore", invalid="ignore"):
        dt = np.diff(t)
    ok = np.isfinite(dt)
    dup = ok & (dt == 0)
    back = ok & (dt < 0)
    if dup.any():
        idx = np.flatnonzero(dup) + 1
        problems.add_cells(
            f"duplicate time stamp (e.g. t = {float(t[idx[0]])!r} s "
            f"also on line {lines[idx[0] - 1]})",
            lines[idx],
            (column, TIME_COLUMN),
        )
    if back.any():
        idx = np.flatnonzero(back) + 1
        problems.add_cells(
            f"time not strictly increasing (e.g. t = {float(t[idx[0]])!r} s "
            f"after {float(t[idx[0] - 1])!r} s)",
            lines[idx],
            (column, TIME_COLUMN),
        )


def check_resolutions(
    specs: Sequence[ColumnSpec | None], metadata: Mapping[str, Any], problems: Problems
) -> dict[int, EncoderResolution]:
    """Build the encoder resolution of every joint that has an ``enc{j}_counts`` column."""
    joints = metadata.get("joints") or {}
    out: dict[int, EncoderResolution] = {}
    for j, spec in enumerate(specs, start=1):
        if spec is None or spec.unit != "counts" or spec.joint is None:
            continue
        entry = joints.get(spec.joint) if isinstance(joints, Mapping) else None
        if entry is None:
            problems.add(
                "encoder counts without a resolution: add metadata "
                f"'joints: {{{spec.joint}: {{counts_per_rev: ..., gear_ratio: ...}}}}' "
                "(plus lead_m for a prismatic joint)",
                column=(j, spec.name),
            )
            continue
        try:
            out[spec.joint] = EncoderResolution.from_metadata(entry)
        except ValueError as exc:
            problems.add(
                f"bad resolution in metadata joints.{spec.joint}: {exc}", column=(j, spec.name)
            )
    # The converted position must agree with the joint type other columns imply.
    for spec in specs:
        if spec is None or spec.joint not in out or spec.joint_type is None:
            continue
        res = out[spec.joint]
        if res.joint_type != spec.joint_type:
            problems.add(
                f"joint {spec.joint} is {spec.joint_type} ('{spec.name}') but its encoder "
                f"resolution describes a {res.joint_type} joint"
                + (" (it has lead_m)" if res.lead_m is not None else " (no lead_m)")
            )
    return out


def sampling_warnings(t: NDArray[np.float64], lines: NDArray[np.int64], path: str) -> list[str]:
    """Texts of warnings about irregular sampling and gaps (nothing is changed)."""
    if t.size < 3:
        return []
    with np.errstate(over="ignore", invalid="ignore"):
        dt = np.diff(t)
    median = float(np.median(dt))
    if not median > 0:
        return []
    out = []
    spread = (float(dt.max()) - float(dt.min())) / median
    if spread > IRREGULAR_TOLERANCE:
        out.append(
            f"{path}: irregular sampling: time step median {median:.6g} s, min {dt.min():.6g} s, "
            f"max {dt.max():.6g} s; rows kept as recorded (use rplik.preprocess.resample for "
            "a uniform grid)"
        )
    gaps = np.flatnonzero(dt > GAP_FACTOR * median)
    if gaps.size:
        worst = gaps[np.argmax(dt[gaps])]
        out.append(
            f"{path}: {gaps.size} gap(s) longer than {GAP_FACTOR:g} median steps, the longest "
            f"{dt[worst]:.6g} s before line {lines[worst + 1]}; nothing was filled in"
        )
    return out
