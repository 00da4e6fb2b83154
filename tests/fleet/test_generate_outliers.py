"""simulate_fleet (seeded spreads and faults) and the robust z-score's laws."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rplik.exceptions import ParameterError
from rplik.fleet import identify_many, robust_z, simulate_fleet


def test_same_seed_same_files_and_faults_as_asked(tmp_path):
    kw = dict(seed=5, duration=2.0, faults={0: "worn-axis", 2: "wrong-payload"})
    a = simulate_fleet(tmp_path / "a", 4, **kw)
    b = simulate_fleet(tmp_path / "b", 4, **kw)
    assert b.equals(a)
    for f in a["file"]:
        assert (tmp_path / "a" / f).read_bytes() == (tmp_path / "b" / f).read_bytes()
    healthy = a[a["fault"] == ""]
    # the worn axis: joint 1 friction about 3x the fleet's (2 % spread)
    assert a.loc[0, "FV1"] / healthy["FV1"].mean() == pytest.approx(3.0, rel=0.1)
    assert a.loc[0, "FC1"] / healthy["FC1"].mean() == pytest.approx(3.0, rel=0.1)
    # the wrong payload: 5 kg on the last link, M3 is that link's mass
    assert a.loc[2, "M3"] - healthy["M3"].mean() == pytest.approx(5.0, abs=1.5)
    c = simulate_fleet(tmp_path / "c", 4, **{**kw, "seed": 6})
    assert not np.allclose(c["M3"], a["M3"])


def test_default_faults_and_refusals(tmp_path):
    m = simulate_fleet(tmp_path / "d", 5, seed=0, duration=1.0)
    assert sorted(m["fault"]) == ["", "", "", "worn-axis", "wrong-payload"]
    with pytest.raises(FileExistsError):
        simulate_fleet(tmp_path / "d", 2, duration=1.0)  # nothing is overwritten
    with pytest.raises(ParameterError, match="faults"):
        simulate_fleet(tmp_path / "e", 2, duration=1.0, faults={5: "worn-axis"})


def test_validation_logs_by_mapping(fleet_dir):
    folder, _ = fleet_dir
    logs = [str(folder / "robot-0000.csv"), str(folder / "robot-0001.csv")]
    # each log validated on itself: the validation errors are the identification errors
    t = identify_many(logs, validate={p: p for p in logs}, progress=False)
    np.testing.assert_allclose(t["val_rel_error_f2_N"], t["rel_error_f2_N"], rtol=1e-12)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.integers(-(10**6), 10**6), min_size=3, max_size=30),  # well-separated values
    st.floats(0.01, 100.0),
    st.floats(-1e3, 1e3),
)
def test_robust_z_is_affine_invariant_and_order_free(x, a, b):
    x = np.asarray(x, dtype=float)
    z = robust_z(x)
    np.testing.assert_allclose(robust_z(a * x + b), z, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(robust_z(-x), -z, rtol=1e-9, atol=1e-9)
    perm = np.random.default_rng(0).permutation(x.size)
    np.testing.assert_array_equal(robust_z(x[perm]), z[perm])
