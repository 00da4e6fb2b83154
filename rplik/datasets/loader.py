"""Load encoder logs (CSV) into pandas DataFrames with SI columns and metadata in ``attrs``.

See :mod:`rplik.datasets.schema` for the column names and :mod:`rplik.datasets.metadata` for the
header block and sidecar files. The loader never drops, reorders or alters a row: every defect is
an error naming file, line and column, all listed in one
:class:`~rplik.exceptions.DataFormatError`; recoverable oddities are
:class:`~rplik.exceptions.DataFormatWarning` saying what was (not) done.
"""

from __future__ import annotations

import hashlib
import time
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from rplik.datasets._csvread import DEFAULT_LIMITS, Problems, RawTable, ReadLimits, read_raw
from rplik.datasets.columnmap import ColumnMap
from rplik.datasets.metadata import (
    MetadataProblem,
    merge_metadata,
    normalise_metadata,
    parse_sidecar,
    read_sidecar_bytes,
    sidecar_paths,
)
from rplik.datasets.schema import TIME_COLUMN, ColumnSpec, column_name
from rplik.datasets.validation import (
    check_columns,
    check_resolutions,
    check_time,
    check_values,
    sampling_warnings,
)
from rplik.exceptions import DataFormatError, DataFormatWarning

__all__ = ["load_encoder_log"]

#: Key of ``df.attrs`` under which the loader records provenance; never written back to files.
RPLIK_ATTR = "rplik"


def load_encoder_log(
    path: str | Path | Sequence[str | Path],
    *,
    column_map: ColumnMap | None = None,
    metadata: Mapping[str, Any] | None = None,
    required: Sequence[str] = (),
    max_gap_s: float | None = None,
    limits: ReadLimits | None = None,
) -> pd.DataFrame:
    """Read an encoder log into a DataFrame indexed by time.

    Parameters
    ----------
    path : str, Path or sequence of them
        The CSV file. Several files (e.g. positions, velocities and efforts logged apart) are
        joined column-wise; they must hold exactly the same time stamps.
    column_map : ColumnMap, optional
        Renames and converts the columns of a foreign log to the schema.
    metadata : mapping, optional
        Extra metadata (e.g. encoder resolution); conflicts with the file's own are errors.
    required : sequence of str, optional
        Schema columns that must be present besides ``t_s``.
    max_gap_s : float, optional
        Time steps longer than this [s] are errors; shorter gaps only warn.
    limits : ReadLimits, optional
        Caps on the metadata block, the number of columns and the line length, checked before
        anything is parsed (default :class:`ReadLimits()`: 1 MiB, 4096 columns, 1 MiB).

    Returns
    -------
    pandas.DataFrame
        Index ``t_s`` [s]; one column per schema column in file order (``enc{j}_counts`` as
        int64, everything else float64, SI units); for every encoder column the SI position
        ``q{j}_rad`` or ``q{j}_m`` is inserted after it. ``df.attrs`` holds the file metadata
        plus ``attrs["rplik"]`` (source files, derived columns, column map, warnings).

    Raises
    ------
    DataFormatError
        Listing every problem: unreadable, empty or not a regular file (a FIFO, a device),
        a cap of ``limits`` exceeded, CR-only line endings, missing header, wrong field
        counts, truncated last line, fewer or more rows than the first line rplik writes
        records, a sidecar that is not the one the log was written with, empty or non-numeric
        cells, NaN/inf, unknown or duplicated columns, unknown units, time not strictly
        increasing or repeated, counts without a resolution or outside ±2⁵³, positions per
        count or converted positions that are not finite, bad or conflicting metadata (YAML
        anchors and aliases included). A problem in a file's header stops the reading of that
        file before its data rows.

    Warns
    -----
    DataFormatWarning
        Irregular sampling or gaps (rows are kept as recorded), or an SI position given both
        in the file and by encoder counts (the file's column is kept).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / "log.csv").write_text(
    ...     "# joints: {1: {counts_per_rev: 4000, gear_ratio: 1}}\\n"
    ...     "t_s,enc1_counts,tau1_Nm\\n0.0,0,0.5\\n0.001,1000,0.25\\n0.002,2000,0.0\\n"
    ... )
    >>> df = load_encoder_log(d / "log.csv")
    >>> list(df.columns)
    ['enc1_counts', 'q1_rad', 'tau1_Nm']
    >>> float(df["q1_rad"].iloc[1])  # a quarter turn
    1.5707963267948966
    """
    paths = [Path(path)] if isinstance(path, (str, Path)) else [Path(p) for p in path]
    if not paths:
        raise DataFormatError("load_encoder_log needs at least one file")
    for attempt in range(STALE_PAIR_RETRIES):
        try:
            return _load(paths, column_map, metadata, required, max_gap_s, limits)
        except DataFormatError as exc:  # the checks fail before any warning is issued
            if not _is_a_pair_being_replaced(exc):
                raise
        time.sleep(0.002 * 2**attempt)  # a writer is giving the pair its names
    return _load(paths, column_map, metadata, required, max_gap_s, limits)


#: How often a load that finds a log and a sidecar that do not belong together is retried:
#: :func:`rplik.datasets.save_encoder_log` replaces the two back to back, so a reader racing a
#: rewrite can see the new sidecar beside the old log for a few microseconds.
STALE_PAIR_RETRIES = 8
_PAIR_PROBLEMS = (
    "is not the one the log was written with",
    "the log was written with is missing",
    "the file changed while it was being read",
)


def _is_a_pair_being_replaced(exc: DataFormatError) -> bool:
    problems = getattr(exc, "problems", ()) or ()
    return bool(problems) and all(any(p in q for p in _PAIR_PROBLEMS) for q in problems)


def _load(
    paths: list[Path],
    column_map: ColumnMap | None,
    metadata: Mapping[str, Any] | None,
    required: Sequence[str],
    max_gap_s: float | None,
    limits: ReadLimits | None,
) -> pd.DataFrame:
    """One reading of :func:`load_encoder_log`'s files."""
    label = str(paths[0]) if len(paths) == 1 else f"{len(paths)} files ({paths[0].name}, ...)"
    all_problems: list[str] = []
    tables: list[tuple[RawTable, list[ColumnSpec | None]]] = []
    meta_sources: list[tuple[str, Mapping[str, Any]]] = []
    found: set[str] = set()

    limits = DEFAULT_LIMITS if limits is None else limits
    notes: list[str] = []
    for p in paths:
        raw = read_raw(
            p,
            frozenset(column_map.ignore) if column_map is not None else frozenset(),
            limits,
        )
        problems = raw.problems or Problems(p)
        meta_sources.append((f"the header of {p}", raw.metadata))
        sidecars = _paired_sidecars(raw, problems, notes, limits.max_header_bytes)
        if len(sidecars) > 1:
            problems.add(f"several sidecar files, keep one: {[s.name for s, _ in sidecars]}")
        for sc, content in sidecars[:1]:
            try:
                meta_sources.append((f"sidecar {sc}", parse_sidecar(content, sc)))
            except MetadataProblem as exc:
                problems.items.append(str(exc))
        if raw.names:
            if column_map is not None:
                found.update(n for n in raw.names if n in column_map.columns)
                found.update(n for n in raw.names if n in column_map.ignore)
                _apply_column_map(raw, column_map)
            specs = check_columns(raw.names, problems, raw.header_line, ())
            if raw.values:
                check_values(raw.names, specs, raw.values, raw.empty, raw.lines, problems)
                if TIME_COLUMN in raw.names:
                    k = raw.names.index(TIME_COLUMN)
                    check_time(raw.values[k], raw.lines, k + 1, problems)
                    if max_gap_s is not None and raw.values[k].size > 1:
                        _check_max_gap(raw.values[k], raw.lines, k + 1, max_gap_s, problems)
            tables.append((raw, specs))
        all_problems.extend(problems.items)

    if column_map is not None:
        for foreign in [*column_map.columns, *column_map.ignore]:
            if foreign not in found:
                all_problems.append(
                    f"{label}: the column map names '{foreign}' but no file has such a column"
                )
    if column_map is not None and column_map.metadata:
        meta_sources.append(("the column map", normalise_metadata(column_map.metadata)))
    if metadata:
        meta_sources.append(("the 'metadata' argument", normalise_metadata(metadata)))
    merged: dict[str, Any] = {}
    try:
        merged = merge_metadata(meta_sources)
    except MetadataProblem as exc:
        all_problems.append(f"{label}: {exc}")

    if RPLIK_ATTR in merged:
        all_problems.append(f"{label}: metadata key '{RPLIK_ATTR}' is reserved for the loader")
    if len(tables) > 1 and not all_problems:
        _check_join(tables, all_problems)
    present = {n for raw, _ in tables for n in raw.names}
    for name in required:
        if name not in present:
            all_problems.append(f"{label}: missing required column '{name}'")
    resolutions = {}
    for raw, specs in tables:
        problems = Problems(raw.path)
        resolutions.update(check_resolutions(specs, merged, problems))
        all_problems.extend(problems.items)

    if not all_problems:
        _check_derived(tables, resolutions, all_problems)
    if all_problems:
        raise DataFormatError(
            f"{label}: {len(all_problems)} problem(s) in the encoder log", all_problems
        ) from None
    return _build_frame(tables, merged, resolutions, paths, column_map, notes)


def _paired_sidecars(
    raw: RawTable, problems: Problems, notes: list[str], max_bytes: int
) -> list[tuple[Path, bytes]]:
    """The sidecars to read and their bytes: those next to the file, or the one its first line
    names (checked against its digest: the bytes hashed are the bytes parsed)."""
    found = sidecar_paths(raw.path)
    d = raw.directive
    if d is None:  # a log rplik did not write (or an older rplik): every sidecar counts
        out = []
        for sc in found:
            try:
                out.append((sc, read_sidecar_bytes(sc, max_bytes)))
            except MetadataProblem as exc:
                problems.items.append(str(exc))
        return out
    stem = raw.path.name[: -len(raw.path.suffix)] if raw.path.suffix else raw.path.name
    want = raw.path.with_name(f"{stem}.meta.{d.sidecar_kind}") if d.sidecar_kind else None
    for other in found:
        if other != want:
            notes.append(
                f"{raw.path}: ignored the sidecar {other.name}: the log's first line says it "
                + (f"was written with {want.name}" if want else "was written without a sidecar")
            )
    if want is None:
        return []
    if want not in found:
        problems.add(f"the sidecar {want.name} the log was written with is missing", 1)
        return []
    try:
        content = read_sidecar_bytes(want, max_bytes)
    except MetadataProblem as exc:
        problems.add(f"cannot read the sidecar {want.name}: {exc}", 1)
        return []
    digest = hashlib.sha256(content).hexdigest()
    if digest != d.sidecar_sha256:
        problems.add(
            f"the sidecar {want.name} is not the one the log was written with (SHA-256 "
            f"{digest[:12]}... instead of {d.sidecar_sha256[:12]}...): a stale or edited "
            "sidecar; save the log again, or delete the 'sidecar=' part of line 1 if you "
            "edited the sidecar on purpose",
            1,
        )
        return []
    return [(want, content)]


def _check_derived(tables, resolutions, problems: list[str]) -> None:
    """Counts converted with their resolution must give finite positions."""
    for raw, specs in tables:
        where = Problems(raw.path)
        for j, (spec, values) in enumerate(zip(specs, raw.values, strict=True), start=1):
            if spec is None or spec.unit != "counts" or spec.joint not in resolutions:
                continue
            with np.errstate(over="ignore", invalid="ignore"):
                q = resolutions[spec.joint].to_si(values)
            bad = ~np.isfinite(q)
            where.add_cells(
                "the converted position (counts times the position per count) is not finite",
                raw.lines[bad],
                (j, spec.name),
            )
        problems.extend(where.items)


def _apply_column_map(raw: RawTable, cmap: ColumnMap) -> None:
    names = list(raw.names)
    keep = [j for j, n in enumerate(names) if n not in cmap.ignore]
    new_names = []
    for j in keep:
        name = names[j]
        if name in cmap.columns:
            target, factor = cmap.resolve(name)
            if factor != 1.0 and raw.values:
                raw.values[j] = raw.values[j] * factor
            name = target
        new_names.append(name)
    raw.names = new_names
    if raw.values:
        raw.values = [raw.values[j] for j in keep]
        raw.empty = [raw.empty[j] for j in keep]


def _check_max_gap(t, lines, column, max_gap_s, problems) -> None:
    dt = np.diff(t)
    idx = np.flatnonzero(dt > max_gap_s) + 1
    problems.add_cells(
        f"time gap longer than max_gap_s = {max_gap_s:g} s (e.g. {dt[idx[0] - 1]:.6g} s)"
        if idx.size
        else "",
        lines[idx],
        (column, TIME_COLUMN),
    )


def _check_join(tables, problems: list[str]) -> None:
    """Files joined column-wise must share their time stamps exactly and no other column."""
    first, _ = tables[0]
    t0 = first.values[first.names.index(TIME_COLUMN)]
    owner = {n: first.path for n in first.names if n != TIME_COLUMN}
    for raw, _ in tables[1:]:
        t = raw.values[raw.names.index(TIME_COLUMN)]
        if t.size != t0.size:
            problems.append(
                f"{raw.path}: {t.size} rows but {first.path} has {t0.size}; joined files must "
                "share their time stamps"
            )
        else:
            diff = np.flatnonzero(t != t0)
            if diff.size:
                i = diff[0]
                problems.append(
                    f"{raw.path}, line {raw.lines[i]}: t = {float(t[i])!r} s differs from {float(t0[i])!r} s "
                    f"in {first.path} ({diff.size} differing time stamps)"
                )
        for n in raw.names:
            if n == TIME_COLUMN:
                continue
            if n in owner:
                problems.append(f"{raw.path}: column '{n}' is also in {owner[n]}")
            owner[n] = raw.path


def _build_frame(tables, merged, resolutions, paths, column_map, notes) -> pd.DataFrame:
    first, _ = tables[0]
    t = first.values[first.names.index(TIME_COLUMN)]
    columns: dict[str, np.ndarray] = {}
    derived: list[str] = []
    notes = list(notes)
    file_names = {n for raw, _ in tables for n in raw.names}
    for raw, specs in tables:
        for spec, values in zip(specs, raw.values, strict=True):
            if spec.name == TIME_COLUMN:
                continue
            if spec.unit == "counts":
                columns[spec.name] = values.astype(np.int64)
                res = resolutions[spec.joint]
                q_name = column_name("q", spec.joint, res.si_unit, spec.tag)
                if q_name in file_names:
                    notes.append(
                        f"{raw.path}: '{q_name}' is in the file and also follows from "
                        f"'{spec.name}'; kept the file's '{q_name}', did not convert the counts"
                    )
                else:
                    columns[q_name] = res.to_si(values)
                    derived.append(q_name)
            else:
                columns[spec.name] = values
    frame = pd.DataFrame(columns, index=pd.Index(t, name=TIME_COLUMN), copy=False)
    for raw, _ in tables:
        notes.extend(sampling_warnings(t, raw.lines, str(raw.path)))
        break  # joined files share t: one report
    for text in notes:
        warnings.warn(text, DataFormatWarning, stacklevel=4)  # the caller of load_encoder_log
    attrs = dict(merged)
    attrs[RPLIK_ATTR] = {
        "source": [str(p) for p in paths] if len(paths) > 1 else str(paths[0]),
        "derived_columns": derived,
        "column_map": column_map.describe() if column_map is not None else None,
        "warnings": notes,
    }
    frame.attrs = attrs
    return frame
