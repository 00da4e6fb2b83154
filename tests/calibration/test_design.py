"""Experiment design: observability indices in closed form, D-optimal pose selection."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rplik.calibration import (
    CalibrationModel,
    calibrate,
    random_configurations,
    random_errors,
    simulate_measurements,
)
from rplik.calibration.design import observability_indices, pose_blocks, select_poses
from rplik.exceptions import ParameterError
from tests.calibration.conftest import structural

NOISE = {"position": 1e-4, "orientation": 1e-4}


def test_indices_in_closed_form() -> None:
    """sigma = (3, 2, 1) from one pose: O1 = 6^(1/3), O2 = 1/3, O3 = 1, O4 = 1/3, O5 = 6/11."""
    ind = observability_indices([np.diag([3.0, 2.0, 1.0])])
    assert ind["O1"] == pytest.approx(6 ** (1 / 3))
    assert ind["O2"] == pytest.approx(1 / 3)
    assert ind["O3"] == pytest.approx(1.0)
    assert ind["O4"] == pytest.approx(1 / 3)
    assert ind["O5"] == pytest.approx(1 / (1 + 1 / 2 + 1 / 3))
    assert observability_indices([np.array([[1.0, 1.0]])])["O1"] == 0.0  # rank deficient


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), m=st.integers(2, 6), copies=st.integers(2, 4))
def test_repeating_a_pose_set(seed, m, copies) -> None:  # type: ignore[no-untyped-def]
    """Each pose measured ``c`` times: singular values times sqrt(c); O1 (normalised by the
    number of poses) and O2 unchanged, O3 and O5 times sqrt(c), O4 times sqrt(c)."""
    rng = np.random.default_rng(seed)
    blocks = [rng.normal(size=(6, 5)) for _ in range(m)]
    a = observability_indices(blocks)
    b = observability_indices(blocks * copies)
    c = np.sqrt(copies)
    assert b["O1"] == pytest.approx(a["O1"], rel=1e-10)
    assert b["O2"] == pytest.approx(a["O2"], rel=1e-10)
    for key in ("O3", "O4", "O5"):
        assert b[key] == pytest.approx(c * a[key], rel=1e-10)


@pytest.fixture(scope="module")
def candidates(ur10):  # type: ignore[no-untyped-def]
    model = CalibrationModel(ur10)
    ident = structural(model, ur10, "pose")
    q = random_configurations(ur10, 100, seed=21)
    meas = simulate_measurements(model, np.zeros(len(model.names)), q, "pose")
    return model, ident, meas, pose_blocks(model, meas, ident.kept, sigma=NOISE)


def _logdet(blocks, idx):  # type: ignore[no-untyped-def]
    return np.linalg.slogdet(sum(blocks[i].T @ blocks[i] for i in idx))[1]


def test_selections_beat_random_sets(candidates) -> None:  # type: ignore[no-untyped-def]
    _, _, _, blocks = candidates
    rng = np.random.default_rng(0)
    random_best = max(_logdet(blocks, rng.choice(100, 12, replace=False)) for _ in range(50))
    for method in ("greedy", "detmax", "ranking"):
        sel = select_poses(blocks, 12, method=method, seed=1)
        assert len(sel.indices) == 12 == len(set(sel.indices.tolist()))
        assert sel.log_det == pytest.approx(_logdet(blocks, sel.indices))
        assert sel.log_det > random_best, method
        assert sel.indices_O["O1"] > 0
        again = select_poses(blocks, 12, method=method, seed=1)
        assert again.indices.tolist() == sel.indices.tolist()  # seeded
    with pytest.raises(ParameterError, match="select_poses needs 1 <= n <= 100"):
        select_poses(blocks, 101)
    with pytest.raises(ParameterError, match="'method' parameter of select_poses"):
        select_poses(blocks, 5, method="best")


@pytest.mark.slow
def test_twelve_selected_poses_predict_nearly_as_well_as_a_hundred(ur10) -> None:  # type: ignore[no-untyped-def]
    """Held-out position error (against noisy held-out measurements) of the 12 poses chosen
    from 100 candidates, relative to all 100, mean over 5 draws of errors, poses and noise, for
    joint offsets with the base and tool frames (16 parameters, 72 residuals from 12 poses).

    With every joint parameter (30) no 12-pose set comes within 10 %: the excess prediction
    variance of 30 parameters from 72 residuals is about half the noise's even for the best 12
    poses, a ratio near 1.20 (``benchmarks/calibration_design.py`` prints both levels, and the
    ratio the best 12 poses can be expected to give)."""
    model = CalibrationModel(ur10)
    words = ("offsets", "base", "tool")
    ident = structural(model, ur10, "pose", words)
    ratios = []
    for s in range(5):
        truth = random_errors(model, ident.kept, seed=s)
        q = random_configurations(ur10, 100, seed=1000 + s)
        cand = simulate_measurements(model, truth, q, "pose", noise=NOISE, seed=2000 + s)
        qt = random_configurations(ur10, 200, seed=3000 + s)
        test = simulate_measurements(model, truth, qt, "pose", noise=NOISE, seed=4000 + s)
        blocks = pose_blocks(model, cand, ident.kept, sigma=NOISE)

        def held_out(idx, cand=cand, test=test):  # type: ignore[no-untyped-def]
            res = calibrate(
                ur10,
                cand.subset(idx),
                unknowns=words,
                sigma=NOISE,
                register=False,
                identifiability=ident,
            )
            return float(np.nanmean(res.errors(test)[0]))

        full = held_out(np.arange(100))
        ratios.append(
            [
                held_out(select_poses(blocks, 12, method=m, seed=s).indices) / full
                for m in ("greedy", "detmax", "ranking")
            ]
        )
    mean = np.mean(ratios, axis=0)
    print(f"\nheld-out error of 12 poses / of 100 (greedy, detmax, ranking): {mean.round(3)}")
    assert np.all(mean[:2] <= 1.10)  # greedy D-optimal and DETMAX
    assert mean[2] <= 1.12  # the information ranking's backward elimination: 1.105 here
