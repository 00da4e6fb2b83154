"""CusumDetector: its false-alarm rate (Monte Carlo against Siegmund), its delay on a real
parameter step seen through an estimator's innovations, and its error paths."""

from __future__ import annotations

import numpy as np
import pytest

from rplik.exceptions import NonFiniteError, ParameterError, ShapeError
from rplik.filters import CusumDetector, SquareRootRLS, siegmund_arl


def _run_lengths(h, drift, dim, n_paths, seed, max_len=50_000):
    """Samples to the first alarm of n_paths independent two-sided CUSUMs on N(0, I) noise.

    Every step draws the noise of all n_paths (the same numbers whichever paths are left), but
    only the paths still without an alarm are stepped.
    """
    g = np.random.default_rng(seed)
    gp = np.zeros((n_paths, dim))
    gm = np.zeros((n_paths, dim))
    rl = np.full(n_paths, -1)
    alive = np.arange(n_paths)
    for k in range(max_len):
        u = g.normal(size=(n_paths, dim))[alive]
        gp = np.maximum(0.0, gp + u - drift)
        gm = np.maximum(0.0, gm - u - drift)
        hit = np.maximum(gp, gm).max(axis=1) > h
        rl[alive[hit]] = k + 1
        keep = ~hit
        alive, gp, gm = alive[keep], gp[keep], gm[keep]
        if alive.size == 0:
            break
    return rl


@pytest.mark.parametrize(
    ("arl0", "dim", "drift"), [(200.0, 1, 0.5), (1000.0, 3, 0.5), (500.0, 1, 1.0)]
)
def test_in_control_run_length_is_the_stated_arl0(arl0, dim, drift):
    """Mean samples to a false alarm over 3000 seeded paths within 8 % of the target."""
    det = CusumDetector(drift=drift, arl0=arl0, dim=dim)
    rl = _run_lengths(det.threshold_, drift, dim, 3000, seed=int(arl0) + dim)
    assert (rl > 0).all()
    assert abs(rl.mean() / arl0 - 1.0) < 0.08


def test_update_is_the_recurrence_and_latches_the_first_alarm():
    g = np.random.default_rng(2)
    u = np.r_[g.normal(size=300), 1.5 + g.normal(size=100)]
    det = CusumDetector(drift=0.5, arl0=1e4)
    flags = [det.update(2.0 * v, 4.0) for v in u]  # e = 2 u with variance 4
    gp = gm = 0.0
    first = None
    for k, v in enumerate(u):
        gp, gm = max(0.0, gp + v - 0.5), max(0.0, gm - v - 0.5)
        if first is None and max(gp, gm) > det.threshold_:
            first = k
    assert flags.index(True) == first == det.alarm_index and sum(flags) == 1
    assert det.alarm and det.statistic == pytest.approx(max(gp, gm))
    det.reset()
    assert not det.alarm and det.alarm_index is None and det.statistic == 0.0


def _log(seed, n=3000, step_at=None, step=0.15, sigma=0.05):
    """A seeded log z = H θ + noise, H = [1, sin, cos]; θ0 steps by ``step`` at ``step_at``."""
    g = np.random.default_rng(seed)
    k = np.arange(n)
    Hs = np.column_stack([np.ones(n), np.sin(0.05 * k), np.cos(0.031 * k + g.uniform(0, 6))])
    theta = np.tile([0.5, 1.0, -0.3], (n, 1))
    if step_at is not None:
        theta[step_at:, 0] += step
    return np.einsum("nm,nm->n", Hs, theta) + sigma * g.normal(size=n), Hs, sigma


def _first_alarm(zs, Hs, sigma, arl0=1e6):
    est = SquareRootRLS(3, lam=0.995, P0="diffuse")
    res = est.batch_filter(zs, Hs)
    det = CusumDetector(drift=0.5, arl0=arl0)
    for k in range(len(zs)):
        S = res.S[k, 0, 0]
        if np.isfinite(S) and det.update(res.y[k, 0], sigma**2 * S):
            return k
    return None


def test_a_parameter_step_is_flagged_within_15_samples():
    """A 3 σ step of the offset θ0 at sample 2000 of ten seeded logs (SquareRootRLS, λ = 0.995,
    diffuse start, ARL0 = 1e6): flagged 1 to 15 samples after the step every time (Siegmund's
    zero-start delay for a 3 σ shift is 5.4 samples; measured: 2 to 8, mean 4.8); no alarm
    before it."""
    det = CusumDetector(drift=0.5, arl0=1e6)
    assert det.expected_delay(3.0) < 6.0
    delays = []
    for seed in range(10):
        zs, Hs, sigma = _log(seed, step_at=2000)
        k = _first_alarm(zs, Hs, sigma)
        assert k is not None and k >= 2000
        delays.append(k - 2000)
    assert max(delays) <= 15, delays


def test_no_alarm_on_ten_logs_without_a_change():
    for seed in range(10, 20):
        zs, Hs, sigma = _log(seed)
        assert _first_alarm(zs, Hs, sigma) is None


def test_siegmund_formula_limits():
    """Δ = μ - ν = 0 gives b²; the formula is continuous there."""
    assert siegmund_arl(0.5, 0.5, 4.0) == pytest.approx((4.0 + 1.166) ** 2)
    assert siegmund_arl(0.5 + 1e-6, 0.5, 4.0) == pytest.approx((4.0 + 1.166) ** 2, rel=1e-5)
    assert siegmund_arl(-20.0, 0.5, 100.0) == np.inf


@pytest.mark.parametrize(
    ("kw", "words"),
    [
        ({"drift": 0.0}, "'drift'"),
        ({"arl0": 2.0}, "'arl0'"),
        ({"threshold": -1.0}, "'threshold'"),
        ({"dim": 0}, "'dim'"),
    ],
)
def test_bad_settings(kw, words):
    with pytest.raises(ParameterError, match=words):
        CusumDetector(**kw)


def test_bad_samples_leave_the_detector():
    det = CusumDetector(dim=2)
    det.update([3.0, 0.0], np.eye(2))
    before = det.statistic
    with pytest.raises(ShapeError, match="shapes"):
        det.update(1.0, 1.0)
    with pytest.raises(NonFiniteError, match="finite"):
        det.update([np.nan, 0.0], np.eye(2))
    with pytest.raises(ParameterError, match="positive definite"):
        det.update([1.0, 0.0], -np.eye(2))
    assert det.statistic == before


def test_given_threshold_reports_its_arl0():
    det = CusumDetector(drift=0.5, threshold=4.0)
    assert det.arl0_ == pytest.approx(siegmund_arl(0.0, 0.5, 4.0) / 2)
