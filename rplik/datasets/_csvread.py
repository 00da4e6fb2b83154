"""Low-level CSV reading with pyarrow: header block, column names, numeric cells, line numbers.

Internal module. :func:`read_raw` never raises on a malformed file: it returns what it could read
and a :class:`Problems` list naming file, line and column of every defect. All checks over the
data rows are vectorised (numpy / pyarrow); only the rows pyarrow rejects are visited one by one.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.csv as pacsv
from numpy.typing import NDArray

from rplik.datasets.metadata import MetadataProblem, parse_header_block

_MAX_LISTED = 8


class Problems:
    """Collects located problems of one file."""

    def __init__(self, path: str | Path) -> None:
        self.path = str(path)
        self.items: list[str] = []

    def add(self, what: str, line: int | None = None, column: tuple[int, str] | None = None):
        where = [self.path]
        if line is not None:
            where.append(f"line {line}")
        if column is not None:
            where.append(f"column {column[0]} ('{column[1]}')")
        self.items.append(", ".join(where) + ": " + what)

    def add_cells(self, what: str, lines: NDArray[np.int64], column: tuple[int, str]) -> None:
        """One entry for many cells of one column: the first lines, then a count."""
        if lines.size == 0:
            return
        shown = ", ".join(str(int(v)) for v in lines[:_MAX_LISTED])
        more = f" and {lines.size - _MAX_LISTED} more" if lines.size > _MAX_LISTED else ""
        label = "line" if lines.size == 1 else "lines"
        self.items.append(
            f"{self.path}, {label} {shown}{more}, column {column[0]} ('{column[1]}'): {what}"
        )

    def __bool__(self) -> bool:
        return bool(self.items)


@dataclass
class RawTable:
    """What :func:`read_raw` could read from one file."""

    path: Path
    metadata: dict[str, Any]
    names: list[str]
    header_line: int
    values: list[NDArray[np.float64]] = field(default_factory=list)
    # Per column: cells already reported (empty or not a number), so NaN checks skip them.
    empty: list[NDArray[np.bool_]] = field(default_factory=list)
    lines: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, np.int64))
    problems: Problems | None = None

    @property
    def n_rows(self) -> int:
        return int(self.lines.size)


def _decode(raw: bytes, path: Path, problems: Problems, line: int) -> str | None:
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        problems.add(f"not UTF-8 text (byte {exc.start}: {raw[exc.start : exc.start + 1]!r})", line)
        return None


def read_raw(path: str | Path, skip: frozenset[str] = frozenset()) -> RawTable:
    """Read one CSV log into float64 columns with the physical line number of each row.

    Columns named in ``skip`` (ignored by a column map) are read as text and not checked; their
    entry in ``values`` is an empty array.
    """
    path = Path(path)
    problems = Problems(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        problems.add(f"cannot read file: {exc.strerror or exc}")
        return RawTable(path, {}, [], 0, problems=problems)
    if not data.strip():
        problems.add("the file is empty")
        return RawTable(path, {}, [], 0, problems=problems)
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]

    # Header block: leading '#' lines (a short Python loop over header lines only).
    pos = 0
    header_text: list[str] = []
    line_no = 0
    while pos < len(data) and data.startswith(b"#", pos):
        end = data.find(b"\n", pos)
        end = len(data) if end < 0 else end
        line_no += 1
        text = _decode(data[pos:end].rstrip(b"\r"), path, problems, line_no)
        header_text.append(text or "#")
        pos = end + 1
    metadata: dict[str, Any] = {}
    try:
        metadata, _ = parse_header_block(header_text, path)
    except MetadataProblem as exc:
        problems.items.append(str(exc))

    # Column header line (blank lines before it are an error, not skipped).
    end = data.find(b"\n", pos)
    end = len(data) if end < 0 else end
    line_no += 1
    header_raw = data[pos:end].rstrip(b"\r")
    if not header_raw.strip():
        what = (
            "no column header line after the metadata block"
            if header_text
            else ("the first line is blank; expected the column header line")
        )
        if pos >= len(data):
            what = "the file has a metadata block but no column header line"
        problems.add(what, line_no)
        return RawTable(path, metadata, [], line_no, problems=problems)
    header_str = _decode(header_raw, path, problems, line_no)
    if header_str is None:
        return RawTable(path, metadata, [], line_no, problems=problems)
    names = [n.strip() for n in next(csv.reader([header_str]))]
    header_line = line_no
    for j, name in enumerate(names, start=1):
        if not name:
            problems.add("empty column name", header_line, (j, name))
    body = data[end + 1 :]
    table = RawTable(path, metadata, names, header_line, problems=problems)
    if not body.strip():
        problems.add("no data rows after the column header", header_line)
        return table
    _read_body(body, table, problems, skip)
    return table


def _line_map(body: bytes, first_line: int) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Physical line numbers of the non-blank and of the blank lines of ``body``."""
    arr = np.frombuffer(body, dtype=np.uint8)
    nl = np.flatnonzero(arr == 10)
    starts = np.concatenate(([0], nl + 1))
    ends = np.concatenate((nl, [arr.size]))
    if starts[-1] == arr.size:  # the body ends with a newline: no last line after it
        starts, ends = starts[:-1], ends[:-1]
    lengths = ends - starts
    has_cr = np.zeros(lengths.shape, dtype=bool)
    nz = lengths > 0
    has_cr[nz] = arr[ends[nz] - 1] == 13
    blank = (lengths - has_cr) == 0
    numbers = np.arange(first_line, first_line + lengths.size, dtype=np.int64)
    return numbers[~blank], numbers[blank]


def _read_body(body: bytes, table: RawTable, problems: Problems, skip: frozenset[str]) -> None:
    n_cols = len(table.names)
    first_line = table.header_line + 1
    keys = [f"c{j}" for j in range(n_cols)]
    has_blank = b"\n\n" in body or b"\n\r\n" in body or body.startswith((b"\n", b"\r\n"))
    ends_with_newline = body.endswith(b"\n")

    def parse(threads: bool, types: pa.DataType):
        invalid: list[tuple[int | None, int, str]] = []

        def handler(row: Any) -> str:
            invalid.append((row.number, row.actual_columns, row.text))
            return "skip"

        tab = pacsv.read_csv(
            io.BytesIO(body),
            read_options=pacsv.ReadOptions(use_threads=threads, column_names=keys),
            parse_options=pacsv.ParseOptions(invalid_row_handler=handler),
            convert_options=pacsv.ConvertOptions(
                column_types={
                    k: pa.string() if n in skip else types
                    for k, n in zip(keys, table.names, strict=True)
                },
                null_values=[""],
                strings_can_be_null=True,
                quoted_strings_can_be_null=True,
            ),
        )
        return tab, invalid

    try:
        tab, invalid = parse(True, pa.float64())
        typed = True
        if invalid:
            tab, invalid = parse(False, pa.float64())
    except pa.ArrowInvalid:
        typed = False
        try:
            tab, invalid = parse(False, pa.string())
        except pa.ArrowInvalid as exc:  # e.g. an unterminated quote
            problems.add(f"cannot be parsed as CSV: {exc}")
            return

    if has_blank or invalid:
        nonblank, blank = _line_map(body, first_line)
        last_data = int(nonblank[-1]) if nonblank.size else 0
        for line in blank[blank < last_data]:  # blank lines at the very end hold nothing
            problems.add("blank line inside the data (remove it or fill it)", int(line))
        bad_numbers = np.array([r[0] for r in invalid], dtype=np.int64)
        bad_lines = nonblank[bad_numbers - 1] if bad_numbers.size else bad_numbers
        last_line = int(nonblank[-1]) if nonblank.size else None
        for (_, actual, text), line in zip(invalid, bad_lines, strict=True):
            snippet = text if len(text) <= 60 else text[:57] + "..."
            if int(line) == last_line and not ends_with_newline and actual < n_cols:
                problems.add(
                    f"truncated last line: {actual} of {n_cols} fields and no final newline "
                    f"({snippet!r})",
                    int(line),
                )
            else:
                problems.add(f"expected {n_cols} fields, found {actual} ({snippet!r})", int(line))
        lines = np.setdiff1d(nonblank, bad_lines, assume_unique=True)
    else:
        lines = np.arange(first_line, first_line + tab.num_rows, dtype=np.int64)
    table.lines = lines

    values: list[NDArray[np.float64]] = []
    empties: list[NDArray[np.bool_]] = []
    for j, key in enumerate(keys):
        col = tab.column(key)
        if table.names[j] in skip:
            values.append(np.zeros(0))
            empties.append(np.zeros(0, dtype=bool))
            continue
        if typed:
            arr = col.to_numpy(zero_copy_only=False)
            empty = col.is_null().to_numpy(zero_copy_only=False)
        else:
            arr, reported = _strings_to_float(col, lines, (j + 1, table.names[j]), problems)
            empty = col.is_null().to_numpy(zero_copy_only=False)
        if empty.any():
            problems.add_cells("empty cell", lines[empty], (j + 1, table.names[j]))
        values.append(np.asarray(arr, dtype=np.float64))
        empties.append(np.asarray(empty if typed else reported, dtype=bool))
    table.values = values
    table.empty = empties


def _strings_to_float(
    col: pa.ChunkedArray, lines: NDArray[np.int64], column: tuple[int, str], problems: Problems
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Convert a string column, reporting the cells that are not numbers."""
    import pandas as pd

    empty = col.is_null().to_numpy(zero_copy_only=False)
    strings = pd.Series(col.to_numpy(zero_copy_only=False), dtype=object)
    values = pd.to_numeric(strings, errors="coerce").to_numpy(dtype=np.float64, na_value=np.nan)
    nan_literal = strings.str.strip().str.lower().isin(["nan", "+nan", "-nan"]).to_numpy()
    bad = np.isnan(values) & ~empty & ~nan_literal
    if bad.any():
        idx = np.flatnonzero(bad)
        examples = ", ".join(repr(strings.iloc[i]) for i in idx[:3])
        problems.add_cells(f"not a number (e.g. {examples})", lines[idx], column)
    return values, empty | bad
