"""Loader behaviour on valid files: SI conversion, metadata, warnings, column maps, joins."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from rplik.datasets import ColumnMap, EncoderResolution, load_encoder_log, parse_column
from rplik.datasets.schema import QUANTITIES, UNITS, column_name
from rplik.exceptions import DataFormatError, DataFormatWarning, ParameterError


def write(tmp_path, text, name="log.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_counts_to_si_revolute_and_prismatic(tmp_path):
    p = write(
        tmp_path,
        "# joints:\n"
        "#   1: {counts_per_rev: 2000, gear_ratio: 4}\n"
        "#   2: {counts_per_rev: 500, gear_ratio: 2, lead_m: 0.004, zero_counts: 100}\n"
        "t_s,enc1_counts,enc2_counts\n0,0,100\n0.01,2000,600\n0.02,-8000,1100\n",
    )
    df = load_encoder_log(p)
    assert list(df.columns) == ["enc1_counts", "q1_rad", "enc2_counts", "q2_m"]
    assert df["enc1_counts"].dtype == np.int64
    # 2000 counts = one motor turn = a quarter joint turn; -8000 = minus one joint turn.
    np.testing.assert_allclose(df["q1_rad"], [0.0, np.pi / 2, -2 * np.pi], rtol=0, atol=1e-15)
    # 500 counts past zero = one motor turn = half a screw turn = 2 mm.
    np.testing.assert_allclose(df["q2_m"], [0.0, 0.002, 0.004], rtol=0, atol=1e-18)
    assert df.attrs["rplik"]["derived_columns"] == ["q1_rad", "q2_m"]
    assert df.attrs["joints"][2]["lead_m"] == 0.004


def test_index_and_metadata(tmp_path):
    p = write(tmp_path, "# robot: rpp\n# dt: 0.5\nt_s,q1_rad\n0,1\n0.5,2\n1.0,3\n")
    df = load_encoder_log(p)
    assert df.index.name == "t_s"
    assert df.index.tolist() == [0.0, 0.5, 1.0]
    assert df.attrs["robot"] == "rpp" and df.attrs["dt"] == 0.5
    assert df.attrs["rplik"]["source"] == str(p)


def test_sidecar_and_argument_metadata_merge(tmp_path):
    p = write(tmp_path, "# robot: rpp\nt_s,enc1_counts\n0,0\n1,10\n")
    (tmp_path / "log.meta.json").write_text('{"joints": {"1": {"counts_per_rev": 10}}}')
    df = load_encoder_log(p, metadata={"joints": {1: {"gear_ratio": 1.0}}})
    assert df["q1_rad"].iloc[1] == pytest.approx(2 * np.pi)
    assert df.attrs["joints"] == {1: {"counts_per_rev": 10, "gear_ratio": 1.0}}
    with pytest.raises(DataFormatError, match=r"conflicting metadata: 'joints\.1\.counts_per_rev'"):
        load_encoder_log(p, metadata={"joints": {1: {"counts_per_rev": 20, "gear_ratio": 1}}})


def test_crlf_and_no_final_newline(tmp_path):
    p = tmp_path / "log.csv"
    p.write_bytes(b"t_s,q1_rad\r\n0,1\r\n0.1,2")
    df = load_encoder_log(p)
    assert df["q1_rad"].tolist() == [1.0, 2.0]


def test_trailing_blank_lines_are_harmless(tmp_path):
    df = load_encoder_log(write(tmp_path, "t_s,q1_rad\n0,1\n0.1,2\n\n\n"))
    assert len(df) == 2


def test_irregular_sampling_warns_and_keeps_rows(tmp_path):
    p = write(tmp_path, "t_s,q1_rad\n0,0\n0.010,1\n0.021,2\n0.030,3\n0.040,4\n")
    with pytest.warns(DataFormatWarning, match="irregular sampling.*rows kept as recorded"):
        df = load_encoder_log(p)
    assert df.index.tolist() == [0.0, 0.010, 0.021, 0.030, 0.040]
    assert "irregular" in df.attrs["rplik"]["warnings"][0]


def test_gap_warns_and_names_the_line(tmp_path):
    p = write(tmp_path, "t_s,q1_rad\n0,0\n0.01,1\n0.02,2\n0.05,3\n0.06,4\n")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        df = load_encoder_log(p)
    texts = [str(w.message) for w in caught if issubclass(w.category, DataFormatWarning)]
    assert any(
        "1 gap(s)" in t and "before line 5" in t and "nothing was filled in" in t for t in texts
    )
    assert len(df) == 5


def test_regular_log_gives_no_warning(tmp_path):
    t = np.arange(100) * 0.004
    body = "".join(f"{float(x)!r},{float(np.sin(x))!r}\n" for x in t)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_encoder_log(write(tmp_path, "t_s,q1_rad\n" + body))


def test_column_map_converts_units_and_ignores(tmp_path):
    p = write(tmp_path, "time,pos,vel,torque_raw,status\n0,90,180,2,ok\n1,180,0,4,ok\n")
    cmap = ColumnMap(
        {
            "time": "t_s",
            "pos": ("q1_rad", "deg"),
            "vel": ("qd1_rad_s", "deg/s"),
            "torque_raw": ("tau1_Nm", 0.5),
        },
        ignore=["status"],
    )
    df = load_encoder_log(p, column_map=cmap)
    np.testing.assert_allclose(df["q1_rad"], [np.pi / 2, np.pi])
    np.testing.assert_allclose(df["qd1_rad_s"], [np.pi, 0.0])
    np.testing.assert_allclose(df["tau1_Nm"], [1.0, 2.0])
    assert df.attrs["rplik"]["column_map"]["status"] == "(ignored)"


def test_column_map_unknown_foreign_column(tmp_path):
    p = write(tmp_path, "time,pos\n0,1\n")
    cmap = ColumnMap({"time": "t_s", "pos": "q1_rad", "speed": "qd1_rad_s"})
    with pytest.raises(DataFormatError, match="names 'speed' but no file has such a column"):
        load_encoder_log(p, column_map=cmap)


@pytest.mark.parametrize(
    ("columns", "match"),
    [
        ({"a": "q1_deg"}, "unknown unit suffix 'deg'"),
        ({"a": ("q1_rad", "mm")}, "converts to 'm', but 'q1_rad' is in 'rad'"),
        ({"a": ("q1_rad", "furlong")}, "unknown unit 'furlong'"),
        ({"a": ("q1_rad", 0.0)}, "finite and non-zero"),
        ({"a": "q1_rad", "b": "q1_rad"}, "both map to 'q1_rad'"),
    ],
)
def test_column_map_rejects_bad_entries(columns, match):
    with pytest.raises(ParameterError, match=match):
        ColumnMap(columns)


def test_joined_files_must_share_time(tmp_path):
    a = write(tmp_path, "t,p\n0,1\n0.1,2\n", "a.csv")
    b = write(tmp_path, "t,v\n0,1\n0.2,2\n", "b.csv")
    cmap = ColumnMap({"t": "t_s", "p": "q1_rad", "v": "qd1_rad_s"})
    with pytest.raises(DataFormatError, match=r"b.csv, line 3: t = 0.2 s differs from 0.1 s"):
        load_encoder_log([a, b], column_map=cmap)
    c = write(tmp_path, "t,v\n0,1\n0.1,2\n", "c.csv")
    df = load_encoder_log([a, c], column_map=cmap)
    assert list(df.columns) == ["q1_rad", "qd1_rad_s"]


def test_schema_tables_are_consistent():
    for quantity, (units, has_joint, _) in QUANTITIES.items():
        for unit in units:
            assert unit in UNITS
            name = column_name(quantity, 3 if has_joint else None, unit)
            spec = parse_column(name)
            assert (spec.quantity, spec.unit) == (quantity, unit)


def test_encoder_resolution_closed_form():
    res = EncoderResolution(counts_per_rev=1024, gear_ratio=-2.0, zero_counts=512)
    assert res.to_si(np.array([512 + 2048]))[0] == pytest.approx(-2 * np.pi)
    with pytest.raises(ValueError, match="'lead_m' must be a positive"):
        EncoderResolution.from_metadata({"counts_per_rev": 1, "gear_ratio": 1, "lead_m": -1})


# -- issue 14: caps, line endings, logs rplik did not write ---------------------------------------
def test_limits_are_stated_and_overridable(tmp_path):
    from rplik.datasets import ReadLimits

    path = tmp_path / "wide.csv"
    path.write_text(
        "t_s," + ",".join(f"q{j}_rad" for j in range(1, 5000)) + "\n" + "0" + ",0" * 4999 + "\n"
    )
    with pytest.raises(DataFormatError, match=r"5000 columns, more than the limit of 4096"):
        load_encoder_log(path)
    df = load_encoder_log(path, limits=ReadLimits(max_columns=5000))
    assert df.shape == (1, 4999)
    with pytest.raises(ParameterError, match="'max_columns' parameter of ReadLimits"):
        ReadLimits(max_columns=0)


def test_crlf_is_read_and_cr_only_is_refused(tmp_path):
    (tmp_path / "crlf.csv").write_bytes(b"# robot: rpp\r\nt_s,q1_rad\r\n0,1\r\n0.1,2\r\n")
    df = load_encoder_log(tmp_path / "crlf.csv")
    assert df["q1_rad"].tolist() == [1.0, 2.0] and df.attrs["robot"] == "rpp"
    (tmp_path / "cr.csv").write_bytes(b"t_s,q1_rad\r0,1\r0.1,2\r")
    with pytest.raises(DataFormatError, match="line 1: lines end in CR only"):
        load_encoder_log(tmp_path / "cr.csv")


def test_a_log_without_the_first_line_loads_as_before(tmp_path):
    (tmp_path / "old.csv").write_text("t_s,q1_rad\n0,1\n0.1,2\n")
    (tmp_path / "old.meta.yaml").write_text("robot: rpp\n")
    assert load_encoder_log(tmp_path / "old.csv").attrs["robot"] == "rpp"
