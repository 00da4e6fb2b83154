"""Write encoder logs: the inverse of :func:`~rplik.datasets.loader.load_encoder_log`.

Floats are written in the shortest form that reads back to the same float64 (pyarrow's writer),
so ``load_encoder_log(save_encoder_log(df, p))`` reproduces ``df`` exactly: index, columns,
dtypes, values and metadata (``df.attrs`` without the loader's ``attrs["rplik"]`` record).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.csv as pacsv

from rplik.datasets.loader import RPLIK_ATTR
from rplik.datasets.metadata import dump_header_block, dump_sidecar
from rplik.datasets.schema import TIME_COLUMN, SchemaProblem, parse_column
from rplik.datasets.units import EncoderResolution
from rplik.exceptions import DataFormatError, ParameterError

__all__ = ["save_encoder_log"]


def save_encoder_log(df: pd.DataFrame, path: str | Path, *, metadata: str = "header") -> Path:
    """Write a log DataFrame as a schema CSV file.

    Parameters
    ----------
    df : pandas.DataFrame
        Indexed by time ``t_s`` [s] (strictly increasing, finite), columns named by the schema
        (SI units), finite values; encoder columns integer. ``df.attrs`` (minus
        ``attrs["rplik"]``) is written as metadata. SI positions the loader derived from encoder
        counts (``attrs["rplik"]["derived_columns"]``) are not written when they still equal the
        conversion of the counts: loading recomputes them bit for bit.
    path : str or Path
        Destination ``.csv`` file (overwritten).
    metadata : {"header", "yaml", "json"}, optional
        Where the metadata goes: the ``#`` header block (default), or a sidecar
        ``<stem>.meta.yaml`` / ``<stem>.meta.json``.

    Returns
    -------
    Path
        The CSV path.

    Raises
    ------
    ParameterError
        If ``metadata`` is not one of the choices or ``df.attrs`` holds values that cannot be
        written (only None, bool, int, float, str, lists and mappings).
    DataFormatError
        Listing every reason ``df`` is not a valid log (index name, time order, column names,
        non-finite values, non-integer counts).

    Examples
    --------
    >>> import tempfile, pathlib, pandas as pd
    >>> from rplik.datasets import load_encoder_log
    >>> df = pd.DataFrame({"q1_rad": [0.0, 0.1]}, index=pd.Index([0.0, 0.01], name="t_s"))
    >>> p = save_encoder_log(df, pathlib.Path(tempfile.mkdtemp()) / "log.csv")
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

    try:
        header = dump_header_block(meta) if metadata == "header" else ""
    except TypeError as exc:
        raise ParameterError(f"df.attrs cannot be written: {exc}") from None
    arrays: dict[str, Any] = {TIME_COLUMN: np.asarray(df.index, dtype=np.float64)}
    for c in names:
        values = df[c].to_numpy()
        arrays[c] = values if parse_column(c).unit == "counts" else values.astype(np.float64)
    table = pa.table(arrays)
    with path.open("wb") as fh:
        fh.write(header.encode("utf-8"))
        fh.write((",".join(arrays) + "\n").encode("utf-8"))
        pacsv.write_csv(
            table, fh, write_options=pacsv.WriteOptions(include_header=False, quoting_style="none")
        )
    for ext in (".yaml", ".yml", ".json"):  # a stale sidecar would be merged on load
        stale = path.with_name(path.stem + ".meta" + ext)
        if stale.exists() and metadata != ext.lstrip("."):
            stale.unlink()
    if metadata in ("yaml", "json"):
        try:
            dump_sidecar(meta, path.with_name(f"{path.stem}.meta.{metadata}"))
        except TypeError as exc:
            raise ParameterError(f"df.attrs cannot be written: {exc}") from None
    return path


def _check_frame(df: pd.DataFrame) -> list[str]:
    problems: list[str] = []
    if df.index.name != TIME_COLUMN:
        problems.append(f"the index must be the time '{TIME_COLUMN}', got {df.index.name!r}")
    t = np.asarray(df.index, dtype=np.float64)
    if not np.all(np.isfinite(t)):
        problems.append("the time index holds NaN or infinite values")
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
