"""save_encoder_log / load_encoder_log round trips are exact (hypothesis)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from rplik.datasets import load_encoder_log, save_encoder_log
from rplik.datasets.validation import MAX_ABS_VALUE

FLOAT_COLUMNS = [
    "q1_rad",
    "q2_m",
    "qd1_rad_s",
    "qdd2_m_s2",
    "tau1_Nm",
    "f2_N",
    "i3_A",
    "q1_ref_rad",
    "px_m",
    "tau_m3_Nm",
    "w3_rad_s",
    "u3_V",
]
finite = st.floats(allow_nan=False, allow_infinity=False, width=64)
# A log's values: any float up to the magnitude a robot log may hold (MAX_ABS_VALUE, 1e15).
sample = st.floats(-MAX_ABS_VALUE, MAX_ABS_VALUE, allow_nan=False, width=64)
# Letters, digits, punctuation, spaces, and YAML's other line breaks (U+0085, U+2028, U+2029).
text = st.text(
    st.characters(categories=["L", "N", "P", "Zs", "Zl", "Zp"], include_characters="\x85\t"),
    max_size=12,
)
numpy_scalar = st.one_of(
    st.integers(-(2**31), 2**31 - 1).map(np.int32),
    st.integers(-(2**62), 2**62).map(np.int64),
    finite.map(np.float64),
    st.floats(allow_nan=False, allow_infinity=False, width=32).map(np.float32),
    st.booleans().map(np.bool_),
)
leaf = st.one_of(st.none(), st.booleans(), st.integers(-(2**62), 2**62), finite, text, numpy_scalar)
meta_values = st.recursive(
    leaf,
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(text, inner, max_size=3),
    max_leaves=8,
)


@st.composite
def logs(draw):
    n = draw(st.integers(1, 40))
    t = np.sort(np.array(draw(st.lists(sample, min_size=n, max_size=n, unique=True))))
    t = t + 0.0  # normalise -0.0 so sorting and uniqueness agree
    if np.unique(t).size != n:
        t = np.arange(n) * 0.001
    names = draw(st.lists(st.sampled_from(FLOAT_COLUMNS), unique=True, max_size=5))
    cols = {}
    for c in names:
        if draw(st.booleans()):
            cols[c] = draw(hnp.arrays(np.float64, n, elements=sample))
        else:  # float32 columns load back as float64 with the same values (stated)
            f32 = st.floats(-999999986991104.0, 999999986991104.0, allow_nan=False, width=32)
            cols[c] = draw(hnp.arrays(np.float32, n, elements=f32))
    if draw(st.booleans()):
        dtype = draw(st.sampled_from([np.int64, np.int32]))
        bound = 2**53 if dtype is np.int64 else 2**31 - 1
        cols["enc1_counts"] = draw(hnp.arrays(dtype, n, elements=st.integers(-bound, bound)))
    df = pd.DataFrame(cols, index=pd.Index(t, name="t_s"))
    meta = draw(
        st.dictionaries(
            text.filter(lambda k: k not in ("rplik", "joints")), meta_values, max_size=4
        )
    )
    if "enc1_counts" in cols:
        meta["joints"] = {
            1: {
                "counts_per_rev": draw(st.integers(1, 10**6)),
                "gear_ratio": draw(st.floats(0.1, 500)),
            }
        }
    df.attrs = meta
    return df


def _bits(a: np.ndarray) -> np.ndarray:
    return np.asarray(a).view(np.int64) if np.asarray(a).dtype == np.float64 else np.asarray(a)


@pytest.mark.filterwarnings("ignore::rplik.exceptions.DataFormatWarning")
@pytest.mark.parametrize("where", ["header", "yaml", "json"])
@settings(
    max_examples=70, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(df=logs())
def test_round_trip_is_exact(tmp_path_factory, where, df):
    folder = tmp_path_factory.mktemp("rt")
    path = save_encoder_log(df, folder / "log.csv", metadata=where)
    back = load_encoder_log(path)
    assert np.array_equal(_bits(back.index.to_numpy()), _bits(df.index.to_numpy()))
    derived = back.attrs["rplik"]["derived_columns"]
    assert list(back.columns.drop(derived)) == list(df.columns)
    for c in df.columns:
        # The stated conversion: 32-bit columns come back as 64-bit, values unchanged.
        wide = np.int64 if df[c].dtype.kind in "iu" else np.float64
        assert back[c].dtype == wide
        assert np.array_equal(_bits(back[c].to_numpy()), _bits(df[c].to_numpy().astype(wide))), c
    meta = {k: v for k, v in back.attrs.items() if k != "rplik"}
    assert _typed(meta) == _typed(_listed(df.attrs))
    # Saving the loaded frame again gives the same bytes: derived columns are not duplicated.
    again = save_encoder_log(back, folder / "again.csv", metadata=where)
    assert again.read_bytes() == path.read_bytes()


def _listed(v):
    """The stated conversions: tuples become lists, numpy scalars the equal Python scalars."""
    if isinstance(v, dict):
        return {k: _listed(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_listed(x) for x in v]
    if isinstance(v, np.generic):
        return v.item()
    return v


def _typed(v):
    """Values with their exact type (so 1 == 1.0 == True does not hide a change), bits of floats."""
    if isinstance(v, dict):
        return {k: _typed(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_typed(x) for x in v]
    if isinstance(v, float):
        return ("float", np.float64(v).view(np.int64).item())
    return (type(v).__name__, v)


def test_32_bit_columns_are_said_to_load_as_64_bit(tmp_path):
    from rplik.exceptions import DataFormatWarning

    df = pd.DataFrame(
        {"q1_rad": np.array([0.1, 0.2], dtype=np.float32)}, index=pd.Index([0.0, 1.0], name="t_s")
    )
    with pytest.warns(DataFormatWarning, match=r"'q1_rad' \(float32, written as float64\)"):
        save_encoder_log(df, tmp_path / "a.csv")
    back = load_encoder_log(tmp_path / "a.csv")
    assert back["q1_rad"].dtype == np.float64
    assert back["q1_rad"].tolist() == df["q1_rad"].astype(np.float64).tolist()


@pytest.mark.parametrize("key", [1, 2.5, None, True, ("a",)])
def test_non_string_metadata_keys_are_refused_at_write_time(tmp_path, key):
    from rplik.exceptions import ParameterError

    df = pd.DataFrame({"q1_rad": [0.0]}, index=pd.Index([0.0], name="t_s"))
    for attrs in ({key: 1}, {"nested": {key: 1}}):
        df.attrs = attrs
        with pytest.raises(ParameterError, match="keys must be strings"):
            save_encoder_log(df, tmp_path / "x.csv")
        assert not (tmp_path / "x.csv").exists()


def test_derived_position_that_was_edited_is_written(tmp_path):
    df = pd.DataFrame(
        {"enc1_counts": np.array([0, 10], dtype=np.int64)}, index=pd.Index([0.0, 0.1], name="t_s")
    )
    df.attrs = {"joints": {1: {"counts_per_rev": 100, "gear_ratio": 1}}}
    p = save_encoder_log(df, tmp_path / "a.csv")
    loaded = load_encoder_log(p)
    assert loaded["q1_rad"].iloc[1] == pytest.approx(2 * np.pi / 10)
    loaded["q1_rad"] = [0.0, 1.0]
    p2 = save_encoder_log(loaded, tmp_path / "b.csv")
    with pytest.warns(UserWarning, match="kept the file's 'q1_rad'"):
        again = load_encoder_log(p2)
    assert again["q1_rad"].tolist() == [0.0, 1.0]


@pytest.mark.parametrize(
    ("frame", "match"),
    [
        (pd.DataFrame({"q1_rad": [0.0]}, index=pd.Index([0.0], name="time")), "index must be"),
        (pd.DataFrame({"q1_deg": [0.0]}, index=pd.Index([0.0], name="t_s")), "unknown unit"),
        (pd.DataFrame({"q1_rad": [np.nan]}, index=pd.Index([0.0], name="t_s")), "NaN"),
        (
            pd.DataFrame({"q1_rad": [0.0, 1.0]}, index=pd.Index([1.0, 0.0], name="t_s")),
            "increase strictly",
        ),
        (pd.DataFrame({"enc1_counts": [0.5]}, index=pd.Index([0.0], name="t_s")), "integer dtype"),
    ],
)
def test_save_rejects_invalid_frames(tmp_path, frame, match):
    from rplik.exceptions import DataFormatError

    with pytest.raises(DataFormatError, match=match):
        save_encoder_log(frame, tmp_path / "x.csv")
    assert not (tmp_path / "x.csv").exists()


def test_save_rejects_unwritable_metadata(tmp_path):
    from rplik.exceptions import ParameterError

    df = pd.DataFrame({"q1_rad": [0.0]}, index=pd.Index([0.0], name="t_s"))
    df.attrs = {"arr": np.zeros(2)}
    with pytest.raises(ParameterError, match="only None, bool"):
        save_encoder_log(df, tmp_path / "x.csv")
    with pytest.raises(ParameterError, match="'metadata' parameter"):
        save_encoder_log(df, tmp_path / "x.csv", metadata="xml")
