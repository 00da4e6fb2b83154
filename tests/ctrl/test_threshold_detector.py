"""ThresholdDetector: the change-detector protocol, its run-length law and its errors."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rplik.ctrl.detect import ThresholdDetector
from rplik.exceptions import ParameterError, ShapeError


def test_protocol_and_reset():
    det = ThresholdDetector(4.0, count=3)
    flags = [det.update([3.0], 1.0) for _ in range(5)]
    assert flags == [False, False, True, False, False]
    assert det.alarm and det.alarm_index == 2 and det.statistic == 9.0 and det.run == 5
    det.reset()
    assert not det.alarm and det.alarm_index is None and np.isnan(det.statistic)
    assert det.get_params() == {"threshold": 4.0, "count": 3}
    assert repr(det) == "ThresholdDetector(threshold=4, count=3)"


@settings(max_examples=50, deadline=None)
@given(
    e=st.lists(st.floats(-1e3, 1e3), min_size=3, max_size=3),
    d=st.lists(st.floats(1e-3, 1e3), min_size=3, max_size=3),
)
def test_statistic_is_the_normalised_innovation_squared(e, d):
    """A diagonal, a vector and the full matrix give the same ν = eᵀ S⁻¹ e."""
    e, d = np.array(e), np.array(d)
    values = []
    for var in (d, np.diag(d)):
        det = ThresholdDetector(1.0)
        det.update(e, var)
        values.append(det.statistic)
    np.testing.assert_allclose(values[0], values[1], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(values[0], np.sum(e**2 / d), rtol=1e-12)


def test_arl0_matches_a_seeded_monte_carlo():
    """The run length to a false alarm on white Gaussian innovations: mean = the closed form."""
    h, m = 2.0, 2  # small ARL0 so the simulation is short
    arl = ThresholdDetector.arl0(h, m, dim=1)
    rng = np.random.default_rng(7)
    lengths = []
    for _ in range(2000):
        det = ThresholdDetector(h, count=m)
        while not det.update(rng.standard_normal(1), 1.0):
            pass
        lengths.append(det.alarm_index + 1)
    mean, se = np.mean(lengths), np.std(lengths) / np.sqrt(len(lengths))
    assert abs(mean - arl) < 4 * se, (mean, arl, se)


@pytest.mark.parametrize(
    ("args", "exc", "match"),
    [
        (([1.0, 2.0], [1.0]), ShapeError, "shape \\(2,\\)"),
        (([1.0, 2.0], np.eye(3)), ShapeError, "shape \\(2, 2\\)"),
        (([1.0], [-1.0]), ParameterError, "positive"),
        (([1.0, 1.0], -np.eye(2) * 0.0), ParameterError, "positive definite"),
        (([np.nan], 1.0), ParameterError, "finite"),
    ],
)
def test_bad_input_leaves_the_detector_untouched(args, exc, match):
    det = ThresholdDetector(1.0)
    det.update([0.1], 1.0)
    with pytest.raises(exc, match=match):
        det.update(*args)
    assert det.statistic == pytest.approx(0.01) and det.run == 0


def test_bad_settings():
    with pytest.raises(ParameterError, match="'threshold'"):
        ThresholdDetector(0.0)
    with pytest.raises(ParameterError, match="'count'"):
        ThresholdDetector(1.0, count=0)


@settings(max_examples=100, deadline=None)
@given(r=st.integers(1, 6), seed=st.integers(0, 2**32 - 1))
def test_the_compiled_statistic_is_e_s_inverse_e(r, seed):
    """The elimination in update() against numpy's solve on well-conditioned covariances."""
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((r, r))
    s = a @ a.T + r * np.eye(r)
    e = rng.standard_normal(r) * 10.0
    det = ThresholdDetector(1e9)
    det.update(e, s)
    np.testing.assert_allclose(det.statistic, e @ np.linalg.solve(s, e), rtol=1e-12)
    # a zero first pivot needs the row exchange: S⁻¹ [1, 2] = [2, 1], so ν = 4
    det.update([1.0, 2.0], [[0.0, 1.0], [1.0, 0.0]])
    assert det.statistic == 4.0
