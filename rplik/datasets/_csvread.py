"""Low-level CSV reading with pyarrow: header block, column names, numeric cells, line numbers.

Internal module. :func:`read_raw` never raises on a malformed file: it returns what it could read
and a :class:`Problems` list naming file, line and column of every defect. All checks over the
data rows are vectorised (numpy / pyarrow); only the rows pyarrow rejects are visited one by one.
"""

from __future__ import annotations

import csv
import os
import re
import stat
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.csv as pacsv
from numpy.typing import NDArray

from rplik.datasets.directive import DIRECTIVE_PREFIX, Directive, parse_directive
from rplik.datasets.metadata import MetadataProblem, parse_header_block

_MAX_LISTED = 8
_NON_SPACE = re.compile(rb"\S")


@dataclass(frozen=True)
class ReadLimits:
    """Caps the loader applies before it parses anything (a hostile file fails fast).

    Parameters
    ----------
    max_header_bytes : int, default 1 MiB
        Size of the ``#`` metadata block (and of a sidecar file), bytes.
    max_columns : int, default 4096
        Number of columns of the column header line.
    max_line_bytes : int, default 1 MiB
        Length of any one line, bytes.

    Examples
    --------
    >>> ReadLimits(max_columns=100_000).max_columns
    100000
    """

    max_header_bytes: int = 1 << 20
    max_columns: int = 4096
    max_line_bytes: int = 1 << 20

    def __post_init__(self) -> None:
        for name in ("max_header_bytes", "max_columns", "max_line_bytes"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                from rplik.exceptions import ParameterError

                raise ParameterError(
                    f"The '{name}' parameter of ReadLimits must be a positive int. "
                    f"Got {value!r} instead."
                )


DEFAULT_LIMITS = ReadLimits()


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
    directive: Directive | None = None

    @property
    def n_rows(self) -> int:
        return int(self.lines.size)


def _decode(raw: bytes, path: Path, problems: Problems, line: int) -> str | None:
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        problems.add(f"not UTF-8 text (byte {exc.start}: {raw[exc.start : exc.start + 1]!r})", line)
        return None


_READ_CHUNK = 1 << 22  # 4 MiB
_CR_ONLY = "lines end in CR only (classic Mac OS); save the file with LF or CRLF line endings"


def _read_regular(
    path: Path, problems: Problems, max_line_bytes: int
) -> tuple[bytes, os.stat_result] | None:
    """The bytes of ``path`` and its ``fstat`` if it is a regular file (else ``None``).

    A FIFO, device or folder is refused. The file is read in chunks and the line-length cap is
    applied as it is read: the first line longer than ``max_line_bytes`` stops the reading (its
    true length is counted on, without holding it), so a valid log followed by gigabytes
    without a newline costs one chunk of memory beyond the log, never the file.
    """
    try:
        info = os.stat(path)  # follows symlinks: a link to /dev/zero is a device
        if not stat.S_ISREG(info.st_mode):
            kind = (
                "a named pipe (FIFO)"
                if stat.S_ISFIFO(info.st_mode)
                else "a folder"
                if stat.S_ISDIR(info.st_mode)
                else "a device"
                if stat.S_ISCHR(info.st_mode) or stat.S_ISBLK(info.st_mode)
                else "not a regular file"
            )
            problems.add(f"cannot read: {kind}; the loader reads regular files only")
            return None
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with os.fdopen(fd, "rb") as fh:
            info = os.fstat(fh.fileno())
            if not stat.S_ISREG(info.st_mode):  # swapped since the stat
                problems.add("cannot read: not a regular file")
                return None
            data = bytearray()
            scan = _LineScan(max_line_bytes)
            buffer = bytearray(_READ_CHUNK)  # one buffer for every chunk: no allocation per read
            while n := fh.readinto(buffer):
                chunk = memoryview(buffer)[:n]
                over = scan.feed(chunk)
                if over is not None:
                    if over == 1 and b"\r" in bytes(chunk) and b"\n" not in bytes(chunk):
                        problems.add(_CR_ONLY, 1)
                        return None
                    while not scan.ended and (n := fh.readinto(buffer)):
                        scan.count_on(memoryview(buffer)[:n])  # the line's true length, not kept
                    problems.add(
                        f"line of {scan.long_length} bytes, longer than the limit of "
                        f"{max_line_bytes} (ReadLimits.max_line_bytes)",
                        over,
                    )
                    return None
                data += chunk
            return bytes(data), info
    except OSError as exc:
        problems.add(f"cannot read file: {exc.strerror or exc}")
    except MemoryError:
        problems.add("cannot read file: not enough memory to hold it")
    return None


class _LineScan:
    """The length of the current line across chunks; the first line longer than the cap."""

    def __init__(self, limit: int) -> None:
        self.limit = limit
        self.lines_before = 0  # complete lines seen
        self.current = 0  # bytes of the line being read
        self.long_line: int | None = None  # its number, from 1
        self.long_length = 0
        self.ended = False  # the long line's newline was found

    def feed(self, chunk: bytes | memoryview) -> int | None:
        """Scan ``chunk``; the number of the first line longer than the limit, or None."""
        buf = np.frombuffer(chunk, dtype=np.uint8)
        nl = np.flatnonzero(buf == 10)
        if nl.size:
            lengths = np.diff(nl, prepend=-1) - 1
            lengths[0] += self.current
            over = np.flatnonzero(lengths > self.limit)
            if over.size:
                k = int(over[0])
                self.long_line, self.long_length = self.lines_before + k + 1, int(lengths[k])
                self.ended = True
                return self.long_line
            self.lines_before += nl.size
            self.current = buf.size - int(nl[-1]) - 1
        else:
            self.current += buf.size
        if self.current > self.limit:
            self.long_line, self.long_length = self.lines_before + 1, self.current
            return self.long_line
        return None

    def count_on(self, chunk: bytes | memoryview) -> None:
        """Count the long line on in ``chunk`` up to its newline."""
        nl = np.flatnonzero(np.frombuffer(chunk, dtype=np.uint8) == 10)
        self.long_length += len(chunk) if nl.size == 0 else int(nl[0])
        self.ended = nl.size > 0


def read_raw(
    path: str | Path, skip: frozenset[str] = frozenset(), limits: ReadLimits = DEFAULT_LIMITS
) -> RawTable:
    """Read one CSV log into float64 columns with the physical line number of each row.

    Columns named in ``skip`` (ignored by a column map) are read as text and not checked; their
    entry in ``values`` is an empty array. The caps of ``limits`` are checked before anything
    is parsed; a problem in the header block or the column header line stops the reading
    before the data rows are parsed.
    """
    path = Path(path)
    problems = Problems(path)
    read = _read_regular(path, problems, limits.max_line_bytes)
    if read is None:
        return RawTable(path, {}, [], 0, problems=problems)
    data, identity = read
    del read  # only `data` may hold the bytes: they are released before the body is parsed
    offset = 0  # of data[0] in the file
    if _NON_SPACE.search(data) is None:
        problems.add("the file is empty")
        return RawTable(path, {}, [], 0, problems=problems)
    if data.startswith(b"\xef\xbb\xbf"):
        data, offset = data[3:], 3
    if b"\r" in data[: limits.max_line_bytes + 1] and b"\n" not in data:
        problems.add(_CR_ONLY, 1)
        return RawTable(path, {}, [], 0, problems=problems)

    # Header block: leading '#' lines (a short Python loop over header lines only).
    pos = 0
    header_text: list[str] = []
    line_no = 0
    directive: Directive | None = None
    while pos < len(data) and data.startswith(b"#", pos):
        end = data.find(b"\n", pos)
        end = len(data) if end < 0 else end
        if end > limits.max_header_bytes:
            problems.add(
                f"the '#' metadata block is longer than {limits.max_header_bytes} bytes "
                "(ReadLimits.max_header_bytes)",
                line_no + 1,
            )
            return RawTable(path, {}, [], line_no + 1, problems=problems)
        line_no += 1
        text = _decode(data[pos:end].rstrip(b"\r"), path, problems, line_no)
        if line_no == 1 and data.startswith(DIRECTIVE_PREFIX):
            directive = parse_directive(text or "")
            if directive is None:
                problems.add(f"malformed first line {(text or '')[:80]!r}", 1)
            text = "#"  # not metadata; keeps YAML's line numbers those of the file
        header_text.append(text or "#")
        pos = end + 1
    metadata: dict[str, Any] = {}
    try:
        metadata, _ = parse_header_block(header_text, path)
    except MetadataProblem as exc:
        problems.items.append(str(exc))
    if problems:  # the first header error stops the reading: the body is not parsed
        return RawTable(path, metadata, [], line_no, problems=problems, directive=directive)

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
    if header_raw.count(b",") >= limits.max_columns:
        problems.add(
            f"{header_raw.count(b',') + 1} columns, more than the limit of "
            f"{limits.max_columns} (ReadLimits.max_columns)",
            line_no,
        )
        return RawTable(path, metadata, [], line_no, problems=problems)
    try:
        names = [n.strip() for n in next(csv.reader([header_str], strict=True))]
    except (csv.Error, StopIteration) as exc:
        problems.add(f"the column header line cannot be parsed as CSV: {exc}", line_no)
        return RawTable(path, metadata, [], line_no, problems=problems)
    header_line = line_no
    for j, name in enumerate(names, start=1):
        if not name:
            problems.add("empty column name", header_line, (j, name))
    table = RawTable(path, metadata, names, header_line, problems=problems, directive=directive)
    if _NON_SPACE.search(data, end + 1) is None:
        problems.add("no data rows after the column header", header_line)
        return table
    body = _Body(
        path,
        offset + end + 1,
        identity,
        data.endswith(b"\n"),
        _trailing_blank_lines(memoryview(data)[max(end + 1, len(data) - 4096) :]),
    )
    del data  # pyarrow reads the body from the file: the bytes and the table never coexist
    try:
        _read_body(body, table, problems, skip)
    except (pa.ArrowException, ValueError, OverflowError, MemoryError, OSError) as exc:
        problems.add(f"cannot be parsed as CSV: {str(exc).splitlines()[0][:200]}")
        return table
    if directive is not None and not problems and table.n_rows != directive.rows:
        problems.add(
            f"the first line records {directive.rows} data rows but the file holds "
            f"{table.n_rows}: it was truncated or edited",
            1,
        )
    return table


def _trailing_blank_lines(body: memoryview) -> int:
    """Number of blank lines at the very end of ``body`` (they hold no data)."""
    tail = bytes(body[-4096:])
    stripped = tail.rstrip(b"\r\n")
    newlines = tail[len(stripped) :].count(b"\n")
    # The newline that ends the last data line does not start a blank line.
    return max(newlines - 1, 0) if stripped else newlines


@dataclass(frozen=True)
class _Body:
    """Where the data rows start in a file already read once, and what was seen of them."""

    path: Path
    offset: int
    identity: os.stat_result
    ends_with_newline: bool
    trailing_blank_lines: int

    def open(self) -> Any:
        """The file positioned at the data rows; refused if it changed since the first read."""
        fd = os.open(self.path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        fh = os.fdopen(fd, "rb")
        now, was = os.fstat(fd), self.identity
        key = ("st_dev", "st_ino", "st_size", "st_mtime_ns")
        if [getattr(now, k) for k in key] != [getattr(was, k) for k in key]:
            fh.close()
            raise ValueError("the file changed while it was being read")
        fh.seek(self.offset)
        return fh


def _read_body(body: _Body, table: RawTable, problems: Problems, skip: frozenset[str]) -> None:
    n_cols = len(table.names)
    first_line = table.header_line + 1
    keys = [f"c{j}" for j in range(n_cols)]
    ends_with_newline = body.ends_with_newline

    # Single-threaded: pyarrow's multi-threaded reader gains under 10 % on a 10^6-row log here
    # (0.83-0.93 s against 0.92-0.98 s for the whole load_encoder_log), and its CPU thread pool
    # can still be alive when the interpreter exits, which aborts the process ("terminate called
    # without an active exception", exit 134; apache/arrow#34314): 1 exit in 20 to 60 after a
    # load, without it 0 in 60. A serial read also numbers the rejected rows.
    def parse(types: pa.DataType):
        invalid: list[tuple[int | None, int, str]] = []

        def handler(row: Any) -> str:
            invalid.append((row.number, row.actual_columns, row.text))
            return "skip"

        # Blank lines are kept as all-null rows (ignore_empty_lines=False), so every physical
        # line is either a row or an invalid row and line numbers follow from row positions.
        with body.open() as fh:
            tab = pacsv.read_csv(
                fh,
                read_options=pacsv.ReadOptions(use_threads=False, column_names=keys),
                parse_options=pacsv.ParseOptions(
                    invalid_row_handler=handler, ignore_empty_lines=False
                ),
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
        tab, invalid = parse(pa.float64())
        typed = True
    except pa.ArrowInvalid:
        typed = False
        try:
            tab, invalid = parse(pa.string())
        except pa.ArrowInvalid as exc:  # e.g. an unterminated quote
            problems.add(f"cannot be parsed as CSV: {exc}")
            return

    n_lines = tab.num_rows + len(invalid)
    bad_lines = np.array([r[0] for r in invalid], dtype=np.int64) + table.header_line
    last_line = table.header_line + n_lines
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
    if invalid:
        lines = np.setdiff1d(
            np.arange(first_line, first_line + n_lines, dtype=np.int64),
            bad_lines,
            assume_unique=True,
        )
    else:
        lines = np.arange(first_line, first_line + n_lines, dtype=np.int64)
    trailing = body.trailing_blank_lines
    if trailing:
        tab = tab.slice(0, tab.num_rows - trailing)
        lines = lines[: tab.num_rows]
    if any(tab.column(k).null_count for k in keys):
        all_null = np.ones(tab.num_rows, dtype=bool)
        for k in keys:
            all_null &= tab.column(k).is_null().to_numpy(zero_copy_only=False)
        if all_null.any():
            for line in lines[all_null]:
                problems.add("blank line inside the data (remove it or fill it)", int(line))
            keep = ~all_null
            tab = tab.filter(pa.array(keep))
            lines = lines[keep]
    table.lines = lines

    values: list[NDArray[np.float64]] = []
    empties: list[NDArray[np.bool_]] = []
    columns: list[Any] = [tab.column(k) for k in keys]
    col = None
    del tab  # each column is released once converted: the table and the arrays never coexist
    for j in range(len(keys)):
        col, columns[j] = columns[j], None
        if table.names[j] in skip:
            values.append(np.zeros(0))
            empties.append(np.zeros(0, dtype=bool))
            continue
        if typed:
            arr = col.to_numpy(zero_copy_only=False)
            empty = (
                col.is_null().to_numpy(zero_copy_only=False)
                if col.null_count
                else np.zeros(len(arr), dtype=bool)
            )
        else:
            arr, reported = _strings_to_float(col, lines, (j + 1, table.names[j]), problems)
            empty = col.is_null().to_numpy(zero_copy_only=False)
        if empty.any():
            problems.add_cells("empty cell", lines[empty], (j + 1, table.names[j]))
        values.append(np.asarray(arr, dtype=np.float64))
        empties.append(np.asarray(empty if typed else reported, dtype=bool))
    table.values = values
    table.empty = empties
    del col
    pa.default_memory_pool().release_unused()  # hand the parsed table's pages back to the OS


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
