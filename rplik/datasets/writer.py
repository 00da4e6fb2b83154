"""Write encoder logs: the inverse of :func:`~rplik.datasets.loader.load_encoder_log`.

Floats are written in the shortest form that reads back to the same float64 (pyarrow's writer),
so ``load_encoder_log(save_encoder_log(df, p))`` reproduces ``df`` exactly: index, columns,
dtypes, values and metadata (``df.attrs`` without the loader's ``attrs["rplik"]`` record), up to
the conversions stated in :func:`save_encoder_log` (32-bit columns load back as 64-bit, numpy
scalars as Python scalars). Every write is atomic and refuses to replace files unless asked.
"""

from __future__ import annotations

import hashlib
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.csv as pacsv

from rplik._atomic import atomic_open, atomic_write, check_output_file, output_set
from rplik.datasets.directive import render_directive
from rplik.datasets.loader import RPLIK_ATTR
from rplik.datasets.metadata import dump_header_block, render_sidecar, sidecar_paths
from rplik.datasets.schema import TIME_COLUMN, SchemaProblem, parse_column
from rplik.datasets.units import EncoderResolution
from rplik.datasets.validation import MAX_ABS_VALUE
from rplik.exceptions import DataFormatError, DataFormatWarning, OutputExistsError, ParameterError

__all__ = ["save_encoder_log"]


def save_encoder_log(
    df: pd.DataFrame, path: str | Path, *, metadata: str = "header", overwrite: bool = False
) -> Path:
    """Write a log DataFrame as a schema CSV file, atomically.

    The file is written to a temporary file in the same folder, flushed to disk and renamed
    over the target in one step: a reader or a killed process sees the complete old file or
    the complete new one, never a partial one. Its first line records the number of data rows
    (and the SHA-256 of the sidecar, if any), which the loader checks.

    Parameters
    ----------
    df : pandas.DataFrame
        Indexed by time ``t_s`` [s] (strictly increasing, finite), columns named by the schema
        (SI units), finite values; encoder columns integer. ``df.attrs`` (minus
        ``attrs["rplik"]``) is written as metadata. SI positions the loader derived from encoder
        counts (``attrs["rplik"]["derived_columns"]``) are not written when they still equal the
        conversion of the counts: loading recomputes them bit for bit.
    path : str or Path
        Destination ``.csv`` file.
    metadata : {"header", "yaml", "json"}, optional
        Where the metadata goes: the ``#`` header block (default), or a sidecar
        ``<stem>.meta.yaml`` / ``<stem>.meta.json``.
    overwrite : bool, default False
        Replace an existing log (and its sidecar). Without it an existing ``path``, or any
        ``<stem>.meta.*`` sidecar next to it, is refused before anything is written. No file
        is ever deleted: a sidecar of another kind left next to the new log is ignored by the
        loader (with a warning), since the log's first line names its own.

    Returns
    -------
    Path
        The CSV path.

    Raises
    ------
    ParameterError
        If ``metadata`` is not one of the choices or ``df.attrs`` holds values that cannot be
        written (only None, bool, int, float, str, numpy scalars, lists and mappings with string
        keys; the joint numbers under ``joints`` are ints).
    DataFormatError
        Listing every reason ``df`` is not a valid log (index name, time order, column names,
        non-finite values, non-integer counts).
    OutputExistsError
        If the log or a sidecar exists and ``overwrite`` is False.
    OutputError
        If the folder is missing or not writable, or the device is full; nothing is changed.

    Warns
    -----
    DataFormatWarning
        For every column (or the index) that is not float64 or int64: it is written as float64
        (counts as int64) and loads back so; the values are kept exactly.

    Notes
    -----
    Stated conversions of the round trip: float32 (and other float or integer) columns load
    back as float64, integer encoder counts as int64; numpy scalars in ``attrs`` load back as
    the equal Python ``bool``/``int``/``float``; tuples as lists.

    Examples
    --------
    >>> import tempfile, pathlib, pandas as pd
    >>> from rplik.datasets import load_encoder_log
    >>> df = pd.DataFrame({"q1_rad": [0.0, 0.1]}, index=pd.Index([0.0, 0.01], name="t_s"))
    >>> p = save_encoder_log(df, pathlib.Path(tempfile.mkdtemp()) / "log.csv")
    >>> p.read_text().splitlines()[0]
    '#@rplik-log v1 rows=2'
    >>> load_encoder_log(p).equals(df)
    True
    """
    if metadata not in ("header", "yaml", "json"):
        raise ParameterError(
            "The 'metadata' parameter of save_encoder_log must be 'header', 'yaml' or 'json'. "
            f"Got {metadata!r} instead."
        )
    path = Path(path)
    meta = {k: v for k, v in df.attrs.items() if k != RPLIK_ATTR}
    problems = _check_frame(df)
    if problems:
        raise DataFormatError(f"cannot save the DataFrame to {path}", problems)
    names = [c for c in df.columns if not _is_rederived(df, c, meta)]
    for c in names:  # what the loader would refuse is not written
        values = df[c].to_numpy()
        if (
            parse_column(c).unit != "counts"
            and values.size
            and np.abs(values).max() > MAX_ABS_VALUE
        ):
            n = int(np.count_nonzero(np.abs(values) > MAX_ABS_VALUE))
            problems.append(
                f"column '{c}': {n} value(s) beyond ±{MAX_ABS_VALUE:g}, which the loader "
                "refuses as no robot measurement"
            )
    if problems:
        raise DataFormatError(f"cannot save the DataFrame to {path}", problems)

    try:
        header = dump_header_block(meta) if metadata == "header" else ""
        side = render_sidecar(meta, f".{metadata}") if metadata != "header" else b""
    except TypeError as exc:
        raise ParameterError(f"df.attrs cannot be written: {exc}") from None
    sidecar = path.with_name(f"{path.stem}.meta.{metadata}") if metadata != "header" else None
    check_output_file(path, overwrite=overwrite)
    if not overwrite:
        for other in sidecar_paths(path):
            raise OutputExistsError(
                f"{other}: a sidecar exists next to {path.name}; rplik does not overwrite or "
                "re-pair files unless told to (overwrite=True). Nothing was written."
            )
    if sidecar is not None:
        check_output_file(sidecar, overwrite=overwrite)
    arrays: dict[str, Any] = {TIME_COLUMN: np.asarray(df.index, dtype=np.float64)}
    widened = [] if df.index.dtype == np.float64 else [f"the index ({df.index.dtype})"]
    for c in names:
        values = df[c].to_numpy()
        if parse_column(c).unit == "counts":
            arrays[c] = values.astype(np.int64, copy=False)
            if values.dtype != np.int64:
                widened.append(f"'{c}' ({values.dtype}, written as int64)")
        else:
            arrays[c] = values.astype(np.float64, copy=False)
            if values.dtype != np.float64:
                widened.append(f"'{c}' ({values.dtype}, written as float64)")
    if widened:
        warnings.warn(
            f"{path}: {', '.join(widened)} load back as 64-bit; the values are kept exactly",
            DataFormatWarning,
            stacklevel=2,
        )
    table = pa.table(arrays)
    signature = None
    # The log and its sidecar are one output set: both written completely, then given their
    # names back to back (the sidecar first: a log never names a sidecar not yet on disk), so
    # a reader finds the old pair or the new one, and a kill leaves no half pair behind.
    with output_set():
        if sidecar is not None:
            atomic_write(sidecar, side, overwrite=overwrite)
            signature = (metadata, hashlib.sha256(side).hexdigest())
        with atomic_open(path, "wb", overwrite=overwrite) as fh:
            fh.write(render_directive(table.num_rows, signature).encode("utf-8"))
            fh.write(header.encode("utf-8"))
            fh.write((",".join(arrays) + "\n").encode("utf-8"))
            pacsv.write_csv(
                table,
                fh,
                write_options=pacsv.WriteOptions(include_header=False, quoting_style="none"),
            )
    return path


def _check_frame(df: pd.DataFrame) -> list[str]:
    problems: list[str] = []
    if df.index.name != TIME_COLUMN:
        problems.append(f"the index must be the time '{TIME_COLUMN}', got {df.index.name!r}")
    t = np.asarray(df.index, dtype=np.float64)
    if not np.all(np.isfinite(t)):
        problems.append("the time index holds NaN or infinite values")
    elif t.size and np.abs(t).max() > MAX_ABS_VALUE:
        problems.append(f"the time index holds values beyond ±{MAX_ABS_VALUE:g} s")
    elif t.size > 1 and not np.all(np.diff(t) > 0):
        i = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1
        problems.append(f"the time index must increase strictly (row {i}: {t[i]!r} s)")
    if len(set(df.columns)) != len(df.columns):
        problems.append("duplicated column names")
    for c in df.columns:
        if not isinstance(c, str):
            problems.append(f"column {c!r}: names must be strings")
            continue
        if c == TIME_COLUMN:
            problems.append(f"'{TIME_COLUMN}' must be the index, not a column")
            continue
        try:
            spec = parse_column(c)
        except SchemaProblem as exc:
            problems.append(f"column '{c}': {exc}")
            continue
        values = df[c].to_numpy()
        if spec.unit == "counts":
            if not np.issubdtype(values.dtype, np.integer):
                problems.append(f"column '{c}': encoder counts must have an integer dtype")
        elif not np.issubdtype(values.dtype, np.floating) and not np.issubdtype(
            values.dtype, np.integer
        ):
            problems.append(f"column '{c}': must be numeric, got dtype {values.dtype}")
        elif not np.all(np.isfinite(values)):
            n = int(np.count_nonzero(~np.isfinite(values)))
            problems.append(f"column '{c}': {n} NaN or infinite value(s)")

    return problems


def _is_rederived(df: pd.DataFrame, name: str, meta: dict[str, Any]) -> bool:
    """Whether ``name`` is a derived SI position the loader will recompute identically."""
    record = df.attrs.get(RPLIK_ATTR) or {}
    if name not in (record.get("derived_columns") or ()):
        return False
    spec = parse_column(name)
    enc = f"enc{spec.joint}{'' if spec.tag is None else '_' + spec.tag}_counts"
    entry = (meta.get("joints") or {}).get(spec.joint)
    if enc not in df.columns or entry is None:
        return False
    try:
        res = EncoderResolution.from_metadata(entry)
    except ValueError:
        return False
    expected = res.to_si(df[enc].to_numpy())
    return bool(np.array_equal(expected, df[name].to_numpy(dtype=np.float64)))
