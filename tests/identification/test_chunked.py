"""The chunked LS identification equals the whole-log one (issue 14: bounded memory).

The reference is the whole-log path (``W`` ``(n, r, p)`` at once, ``joint_weights`` with
``numpy.linalg.lstsq``, :class:`rplik.filters.BatchLeastSquares`), which the recursive methods
still use; the chunked path folds chunks of samples into QR factors. Chunks far smaller than the
logs make every fold, the padding and the per-chunk masks count.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import rplik.identification._chunked as chunked
from rplik.datasets import load_encoder_log
from rplik.exceptions import NonFiniteError
from rplik.identification import IdentifiabilityError, identify_axis, identify_rpp, rpp_signals
from rplik.identification._common import _fit_whole
from rplik.identification._linear import friction_mask, relative_errors
from rplik.identification.rigid import finite_regressor, rpp_regressor
from rplik.manipulator import CylindricalManipulator

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = ["helix", "helix_closed_loop", "excitation_closed_loop"]
RTOL = 1e-10


def _close(a, b, what):  # type: ignore[no-untyped-def]
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = np.max(np.abs(b)) if b.size else 1.0
    np.testing.assert_allclose(a, b, rtol=RTOL, atol=RTOL * scale, err_msg=what)


def _reference(arm, q, qd, qdd, tau, threshold, weighting, offsets=True):  # type: ignore[no-untyped-def]
    names = tuple(arm.base_parameter_names) + (("OFF1", "OFF2", "OFF3") if offsets else ())
    reg = finite_regressor("ref")(lambda a, b, c: rpp_regressor(arm, a, b, c, offsets=offsets))
    mask = friction_mask(qd, np.broadcast_to(threshold, (3,)))
    fit, extra = _fit_whole(reg, q, qd, qdd, tau, mask, names, "ls", 1.0, 1e8, None, 0, weighting)
    beta = fit.estimate if offsets else np.concatenate([fit.estimate, np.zeros(3)])
    pred = rpp_regressor(arm, q, qd, qdd, offsets=True) @ beta
    return fit, extra, pred, relative_errors(tau, pred, mask)


def _compare(res, ref):  # type: ignore[no-untyped-def]
    fit, extra, pred, rel = ref
    _close(res.estimate, fit.estimate, "estimate")
    _close(res.std, fit.std, "std")
    _close(res.covariance, fit.covariance, "covariance")
    _close(res.sigma2, fit.sigma2, "sigma2")
    _close(res.condition_number, fit.condition_number, "condition number")
    _close(res.condition_number_scaled, fit.condition_number_scaled, "scaled condition number")
    assert res.n_rows == fit.n_rows
    _close(res.identification.rel_error, rel, "relative errors")
    _close(res.identification.tau_pred, pred, "predictions")
    for key in ("noise_std", "row_weights"):
        if key in extra:
            _close(res.settings[key], extra[key], key)
        else:
            assert key not in res.settings


@pytest.fixture
def small_chunks(monkeypatch):  # type: ignore[no-untyped-def]
    monkeypatch.setattr(chunked, "CHUNK_SAMPLES", 997)  # a prime: chunks cut anywhere


@pytest.mark.parametrize("name", SHIPPED)
@pytest.mark.parametrize("weighting", ["joint", "none"])
def test_shipped_logs_equal_the_whole_log_path(name, weighting, small_chunks):  # type: ignore[no-untyped-def]
    df = load_encoder_log(ROOT / "datasets" / name / f"{name}.csv")
    _, q, qd, qdd, tau, _ = rpp_signals(df)
    arm = CylindricalManipulator()
    try:
        ref = _reference(arm, q, qd, qdd, tau, 0.01, weighting)
    except IdentifiabilityError as exc:
        with pytest.raises(IdentifiabilityError) as caught:
            identify_rpp(q, qd, qdd, tau, weighting=weighting)
        assert str(caught.value) == str(exc)
        return
    res = identify_rpp(q, qd, qdd, tau, weighting=weighting)
    _compare(res, ref)


def _random_log(seed, n):  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(seed)
    q = np.column_stack([rng.uniform(-3, 3, n), rng.uniform(0.1, 0.5, n), rng.uniform(0.1, 0.5, n)])
    qd = rng.standard_normal((n, 3)) * [1.0, 0.1, 0.1]
    qdd = rng.standard_normal((n, 3)) * [2.0, 0.3, 0.3]
    beta = rng.uniform(0.5, 2.0, 14)
    arm = CylindricalManipulator()
    tau = rpp_regressor(arm, q, qd, qdd) @ beta
    tau += rng.standard_normal((n, 3)) * [0.1, 1.0, 0.3]
    return arm, q, qd, qdd, tau


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("weighting", ["joint", "none"])
@pytest.mark.parametrize("threshold", [0.0, 0.05, [0.2, 0.01, 0.05]])
def test_random_logs_with_excluded_rows(seed, weighting, threshold, small_chunks):  # type: ignore[no-untyped-def]
    arm, q, qd, qdd, tau = _random_log(seed, 5000)
    ref = _reference(arm, q, qd, qdd, tau, np.asarray(threshold, dtype=float), weighting)
    res = identify_rpp(q, qd, qdd, tau, velocity_threshold=threshold, weighting=weighting)
    if np.any(np.asarray(threshold) > 0):
        assert res.n_rows < 3 * len(q)  # rows were excluded
    _compare(res, ref)


def test_without_offsets_and_a_log_shorter_than_one_chunk():  # type: ignore[no-untyped-def]
    arm, q, qd, qdd, tau = _random_log(3, 400)
    ref = _reference(arm, q, qd, qdd, tau, np.full(3, 0.01), "joint", offsets=False)
    _compare(identify_rpp(q, qd, qdd, tau, offsets=False), ref)


def test_chunk_size_does_not_change_the_result(monkeypatch):  # type: ignore[no-untyped-def]
    _, q, qd, qdd, tau = _random_log(4, 3000)
    one = identify_rpp(q, qd, qdd, tau)
    monkeypatch.setattr(chunked, "CHUNK_SAMPLES", 64)
    many = identify_rpp(q, qd, qdd, tau)
    _close(many.estimate, one.estimate, "estimate")
    _close(many.covariance, one.covariance, "covariance")


def test_single_axis_matches_too(small_chunks):  # type: ignore[no-untyped-def]
    t = np.arange(0, 30, 0.005)
    q, qd, qdd = np.sin(t), np.cos(t), -np.sin(t)
    rng = np.random.default_rng(5)
    tau = 3.0 * qdd + 2.0 * qd + 0.5 * np.sign(qd) + 0.1 + 0.01 * rng.standard_normal(t.size)
    res = identify_axis(q, qd, qdd, tau, kind="revolute")
    W = np.column_stack([qdd, qd, np.sign(qd), np.ones_like(t)])
    used = np.abs(qd) >= 0.01
    beta = np.linalg.lstsq(W[used], tau[used], rcond=None)[0]
    _close(res.estimate, beta, "estimate")


def test_a_bad_sample_in_a_later_chunk_is_named_by_its_log_index(small_chunks):  # type: ignore[no-untyped-def]
    _, q, qd, qdd, tau = _random_log(6, 3000)
    qd[2500, 0] = 1e200  # its regressor entries overflow the magnitude check
    with pytest.raises(NonFiniteError, match="sample 2500"):
        identify_rpp(q, qd, qdd, tau)


def test_recursive_methods_still_run_on_the_whole_log():  # type: ignore[no-untyped-def]
    _, q, qd, qdd, tau = _random_log(7, 600)
    res = identify_rpp(q, qd, qdd, tau, method="rls", weighting="none")
    assert res.history is not None and res.history.shape == (600, 14)
    ls = identify_rpp(q, qd, qdd, tau, weighting="none")
    np.testing.assert_allclose(res.estimate, ls.estimate, rtol=1e-4, atol=1e-6)
