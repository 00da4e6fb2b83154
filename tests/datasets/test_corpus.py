"""The malformed-file corpus: every defect gives a DataFormatError naming file, line and column.

Each case is written as a real file into ``tmp_path`` (plus a sidecar where the case needs one)
and loaded; the error must list every expected problem, and no frame of pandas or pyarrow may
appear in what the user sees.
"""

from __future__ import annotations

import traceback

import pytest

from rplik.datasets import load_encoder_log
from rplik.exceptions import DataFormatError

RES1 = "# joints: {1: {counts_per_rev: 4096, gear_ratio: 10}}\n"

# (id, file bytes, sidecar (name suffix, text) or None, expected substrings, n_problems or None)
CORPUS = [
    ("empty", b"", None, ["the file is empty"], 1),
    ("whitespace_only", b"\n  \n\n", None, ["the file is empty"], 1),
    ("metadata_only", b"# robot: rpp\n", None, ["no column header line"], 1),
    ("header_only", b"t_s,q1_rad\n", None, ["line 1: no data rows"], 1),
    ("missing_time", b"q1_rad,tau1_Nm\n0.1,0.2\n", None, ["line 1: missing column 't_s'"], 1),
    (
        "duplicated_column",
        b"t_s,q1_rad,q1_rad\n0,1,2\n0.1,1,2\n",
        None,
        ["line 1, column 3 ('q1_rad'): duplicated column (first at column 2)"],
        1,
    ),
    (
        "non_numeric",
        b"t_s,q1_rad\n0,0.1\n0.001,abc\n0.002,0.3\n",
        None,
        ["line 3, column 2 ('q1_rad'): not a number (e.g. 'abc')"],
        1,
    ),
    (
        "empty_cell",
        b"t_s,q1_rad\n0,\n0.1,0.2\n",
        None,
        ["line 2, column 2 ('q1_rad'): empty cell"],
        1,
    ),
    ("nan", b"t_s,q1_rad\n0,0\n0.1,nan\n", None, ["line 3, column 2 ('q1_rad'): NaN value"], 1),
    (
        "inf",
        b"t_s,q1_rad\n0,0\n0.1,-inf\n0.2,inf\n",
        None,
        ["lines 3, 4, column 2 ('q1_rad'): infinite value"],
        1,
    ),
    (
        "time_backwards",
        b"t_s,q1_rad\n0,0\n0.2,0\n0.1,0\n0.3,0\n",
        None,
        ["line 4, column 1 ('t_s'): time not strictly increasing (e.g. t = 0.1 s after 0.2 s)"],
        1,
    ),
    (
        "duplicate_time",
        b"t_s,q1_rad\n0,0\n0.1,0\n0.1,1\n",
        None,
        ["line 4, column 1 ('t_s'): duplicate time stamp (e.g. t = 0.1 s also on line 3)"],
        1,
    ),
    (
        "unknown_unit",
        b"t_s,q1_deg\n0,0\n",
        None,
        ["line 1, column 2 ('q1_deg'): unknown unit suffix 'deg' for joint position"],
        1,
    ),
    (
        "unit_of_other_quantity",
        b"t_s,tau1_N\n0,0\n",
        None,
        ["column 2 ('tau1_N'): unit suffix 'N' not valid for joint torque (allowed: Nm)"],
        1,
    ),
    (
        "time_in_ms",
        b"t_ms,q1_rad\n0,0\n",
        None,
        ["column 1 ('t_ms'): unknown unit suffix 'ms' for time", "missing column 't_s'"],
        2,
    ),
    (
        "unknown_quantity",
        b"t_s,temp1_C\n0,20\n",
        None,
        ["column 2 ('temp1_C'): not a schema column name"],
        1,
    ),
    ("joint_zero", b"t_s,q0_rad\n0,0\n", None, ["joint numbers start at 1"], 1),
    ("joint_missing", b"t_s,q_rad\n0,0\n", None, ["joint position needs a joint number"], 1),
    (
        "joint_kind_conflict",
        b"t_s,q1_rad,qd1_m_s\n0,0,0\n",
        None,
        ["column 3 ('qd1_m_s'): joint 1 is prismatic here but revolute in 'q1_rad'"],
        1,
    ),
    (
        "counts_without_resolution",
        b"t_s,enc1_counts\n0,0\n0.1,5\n",
        None,
        ["column 2 ('enc1_counts'): encoder counts without a resolution"],
        1,
    ),
    (
        "counts_not_integer",
        RES1.encode() + b"t_s,enc1_counts\n0,0\n0.1,5.5\n",
        None,
        ["line 4, column 2 ('enc1_counts'): encoder counts must be whole numbers"],
        1,
    ),
    (
        "bad_resolution",
        b"# joints: {1: {counts_per_rev: -5, gear_ratio: 0}}\nt_s,enc1_counts\n0,0\n",
        None,
        ["'counts_per_rev' must be a positive number", "'gear_ratio' must be a non-zero number"],
        1,
    ),
    (
        "prismatic_without_lead",
        b"# joints: {2: {type: prismatic, counts_per_rev: 100, gear_ratio: 1}}\n"
        b"t_s,enc2_counts\n0,0\n",
        None,
        ["column 2 ('enc2_counts'): bad resolution", "needs 'lead_m'"],
        1,
    ),
    (
        "resolution_kind_conflict",
        b"# joints: {1: {counts_per_rev: 100, gear_ratio: 1, lead_m: 0.01}}\n"
        b"t_s,enc1_counts,qd1_rad_s\n0,0,0\n",
        None,
        ["joint 1 is revolute ('qd1_rad_s') but its encoder resolution describes a prismatic"],
        1,
    ),
    (
        "truncated_last_line",
        b"t_s,q1_rad,q2_m\n0,1,2\n0.001,1",
        None,
        ["line 3: truncated last line: 2 of 3 fields and no final newline ('0.001,1')"],
        1,
    ),
    (
        "too_many_fields",
        b"t_s,q1_rad\n0,1\n0.1,2,3\n0.2,3\n",
        None,
        ["line 3: expected 2 fields, found 3 ('0.1,2,3')"],
        1,
    ),
    (
        "blank_line_inside",
        b"t_s,q1_rad\n0,1\n\n0.2,3\n",
        None,
        ["line 3: blank line inside the data"],
        1,
    ),
    (
        "blank_line_before_header",
        b"\nt_s,q1_rad\n0,1\n",
        None,
        ["line 1: the first line is blank; expected the column header line"],
        1,
    ),
    ("empty_column_name", b"t_s,,q1_rad\n0,1,2\n", None, ["column 2 (''): empty column name"], 1),
    (
        "invalid_yaml_header",
        b"# robot: rpp\n# joints: [1,\nt_s,q1_rad\n0,1\n",
        None,
        ["line ", "header block is not valid YAML"],
        1,
    ),
    (
        "header_not_mapping",
        b"# - a\n# - b\nt_s,q1_rad\n0,1\n",
        None,
        ["lines 1-2: header block must be a 'key: value' mapping, got a list"],
        1,
    ),
    (
        "reserved_metadata_key",
        b"# rplik: 1\nt_s,q1_rad\n0,1\n",
        None,
        ["metadata key 'rplik' is reserved"],
        1,
    ),
    (
        "sidecar_conflict",
        b"# robot: rpp\nt_s,q1_rad\n0,1\n",
        (".meta.yaml", "robot: scara\n"),
        ["conflicting metadata: 'robot' is 'rpp' in the header of", "but 'scara' in sidecar"],
        1,
    ),
    (
        "sidecar_invalid_json",
        b"t_s,q1_rad\n0,1\n",
        (".meta.json", '{"robot": "rpp",\n "dt": }\n'),
        [".meta.json, line 2, column 8: invalid JSON"],
        1,
    ),
    (
        "sidecar_resolution_bad",
        b"t_s,enc1_counts\n0,1\n",
        (".meta.json", '{"joints": {"1": {"counts_per_rev": "many", "gear_ratio": 1}}}'),
        ["'counts_per_rev' must be a number, got 'many'"],
        1,
    ),
    (
        "not_utf8_header",
        b"t_s,q1_rad,\xff\xfe\n0,1,2\n",
        None,
        ["line 1: not UTF-8 text"],
        1,
    ),
    (
        "combination",
        b"t_s,q1_rad,q1_rad,tau1_Nms,enc2_counts\n"
        b"0,1,2,3,4\n"
        b"0,x,2,3,4\n"
        b"-1,1,nan,3,4\n"
        b"0.5,1,2\n"
        b"0.6,1,2,3,4",
        None,
        [
            "line 1, column 3 ('q1_rad'): duplicated column",
            "line 1, column 4 ('tau1_Nms'): unknown unit suffix 'Nms'",
            "line 5: expected 5 fields, found 3",
            "line 3, column 2 ('q1_rad'): not a number (e.g. 'x')",
            "line 4, column 3 ('q1_rad'): NaN value",
            "line 3, column 1 ('t_s'): duplicate time stamp",
            "line 4, column 1 ('t_s'): time not strictly increasing",
            "column 5 ('enc2_counts'): encoder counts without a resolution",
        ],
        8,
    ),
]


@pytest.mark.parametrize(
    ("case", "content", "sidecar", "expected", "n"), CORPUS, ids=[c[0] for c in CORPUS]
)
def test_malformed_file(tmp_path, case, content, sidecar, expected, n):
    path = tmp_path / f"{case}.csv"
    path.write_bytes(content)
    if sidecar is not None:
        (tmp_path / f"{case}{sidecar[0]}").write_text(sidecar[1])
    with pytest.raises(DataFormatError) as info:
        load_encoder_log(path)
    err = info.value
    text = str(err)
    assert str(path) in text
    for piece in expected:
        assert piece in text, f"{piece!r} not in:\n{text}"
    if n is not None:
        assert len(err.problems) == n, text
    assert all(str(tmp_path) in p for p in err.problems)
    shown = "".join(traceback.format_exception(err))
    assert "pandas" not in shown and "pyarrow" not in shown
    assert err.__cause__ is None


def test_corpus_is_large_enough():
    assert len(CORPUS) >= 20


def test_many_bad_cells_are_counted_not_all_printed(tmp_path):
    rows = "".join(f"{i * 0.1},{'x' if i % 2 else '1'}\n" for i in range(100))
    path = tmp_path / "many.csv"
    path.write_text("t_s,q1_rad\n" + rows)
    with pytest.raises(DataFormatError, match=r"lines 3, 5, 7, 9, 11, 13, 15, 17 and 42 more"):
        load_encoder_log(path)


def test_missing_file(tmp_path):
    with pytest.raises(DataFormatError, match="cannot read file"):
        load_encoder_log(tmp_path / "nope.csv")


def test_required_columns(tmp_path):
    path = tmp_path / "log.csv"
    path.write_text("t_s,q1_rad\n0,1\n")
    with pytest.raises(DataFormatError, match="missing required column 'tau1_Nm'"):
        load_encoder_log(path, required=["tau1_Nm"])


def test_max_gap(tmp_path):
    path = tmp_path / "log.csv"
    path.write_text("t_s,q1_rad\n0,1\n0.1,1\n0.5,1\n")
    with pytest.raises(DataFormatError, match=r"line 4, column 1 \('t_s'\): time gap longer"):
        load_encoder_log(path, max_gap_s=0.2)


def test_two_sidecars(tmp_path):
    path = tmp_path / "log.csv"
    path.write_text("t_s,q1_rad\n0,1\n")
    (tmp_path / "log.meta.yaml").write_text("a: 1\n")
    (tmp_path / "log.meta.json").write_text('{"a": 1}')
    with pytest.raises(DataFormatError, match="several sidecar files"):
        load_encoder_log(path)


def test_yaml_header_is_never_executed(tmp_path):
    path = tmp_path / "log.csv"
    path.write_text("# x: !!python/object/apply:os.system ['echo hacked']\nt_s,q1_rad\n0,1\n")
    with pytest.raises(DataFormatError, match="not valid YAML"):
        load_encoder_log(path)
