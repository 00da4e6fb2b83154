"""SquareRootRLS: the RLS answer from a factor of P, positive definite at every P0 and lam."""

from __future__ import annotations

import numpy as np
import pytest
from filters_data import LAYOUTS, make_problem, stacked
from hypothesis import given, settings
from hypothesis import strategies as st

from rplik.exceptions import ConvergenceError, NonFiniteError, ParameterError, ShapeError
from rplik.filters import (
    BatchLeastSquares,
    RecursiveLeastSquares,
    SquareRootRLS,
    make_estimator,
)
from rplik.filters.base import check_finite_or_raise


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


@pytest.mark.parametrize(("dim_z", "shared"), LAYOUTS)
@pytest.mark.parametrize(("lam", "max_trace"), [(1.0, None), (0.97, None), (0.9, 20.0)])
def test_equals_the_explicit_covariance_rls(rng, dim_z, shared, lam, max_trace):
    """Same x, P, K, S, y and lam_k as RecursiveLeastSquares, every sample, every layout."""
    zs, Hs, _ = make_problem(rng, 150, 4, dim_z, shared)
    kw = {"lam": lam, "P0": 50.0, "shared_regressor": shared, "max_trace": max_trace}
    a = SquareRootRLS(4, dim_z, **kw).batch_filter(zs, Hs, store_covariance=True)
    b = RecursiveLeastSquares(4, dim_z, **kw).batch_filter(zs, Hs, store_covariance=True)
    for name in ("x", "P", "K", "S", "y"):
        assert _rel(getattr(a, name), getattr(b, name)) < 1e-10, name


@pytest.mark.parametrize(("dim_z", "shared"), LAYOUTS)
def test_diffuse_start_is_least_squares_on_the_data_so_far(rng, dim_z, shared):
    """From full rank on, x and P are lstsq / (ΦᵀΦ)⁻¹ of the first t samples; NaN before."""
    M = 4
    zs, Hs, _ = make_problem(rng, 40, M, dim_z, shared)
    est = SquareRootRLS(M, dim_z, P0="diffuse", shared_regressor=shared)
    res = est.batch_filter(zs, Hs, store_covariance=True)
    rows = 1 if (dim_z == 1 or shared) else dim_z
    d = -(-M // rows)  # samples to full rank with generic regressors
    assert est.n_diffuse_ == d
    assert np.isnan(res.P[: d - 1]).all() and np.isnan(res.S[:d]).all()
    for t in range(d, 40, 7):
        Phi, Y = stacked(zs[: t + 1], Hs[: t + 1], dim_z, shared)
        x = np.linalg.lstsq(Phi, Y, rcond=None)[0]
        assert _rel(res.x[t].reshape(x.shape), x) < 1e-10
        assert _rel(res.P[t], np.linalg.inv(Phi.T @ Phi)) < 1e-10
    lsq = BatchLeastSquares(M, dim_z, shared_regressor=shared).batch_filter(zs, Hs)
    assert _rel(res.x[d - 1 :], lsq.x[d - 1 :]) < 1e-10  # the SRIF of BatchLeastSquares
    assert _rel(res.S[d:], lsq.S[d:]) < 1e-10


def test_diffuse_start_with_forgetting_is_weighted_least_squares(rng):
    zs, Hs, _ = make_problem(rng, 60, 3, 1, False)
    lam = 0.9
    res = SquareRootRLS(3, lam=lam, P0="diffuse").batch_filter(zs, Hs)
    for t in (2, 10, 59):
        sw = np.sqrt(lam ** np.arange(t, -1, -1.0))
        x = np.linalg.lstsq(Hs[: t + 1] * sw[:, None], zs[: t + 1, 0] * sw, rcond=None)[0]
        assert _rel(res.x[t], x) < 1e-10


@pytest.mark.parametrize("P0", [1e-3, 1.0, 1e4, 1e8, 1e10, 1e12])
def test_every_P0_at_lam_1_stays_positive_definite_and_exact(P0):
    """λ = 1, P0 from 1e-3 to 1e12 on an ill-scaled regressor: PD throughout, exact posterior.

    The exact answer is ridge regression with prior precision I / P0, solved by lstsq on the
    stacked rows [Φ; I/√P0].
    """
    g = np.random.default_rng(7)
    n, M = 3000, 4
    Hs = g.normal(size=(n, M)) * [1.0, 1e-2, 1e2, 1.0] + [0.0, 0.0, 0.0, 50.0]
    zs = Hs @ g.normal(size=M) + 1e-3 * g.normal(size=n)
    res = SquareRootRLS(M, P0=P0).batch_filter(zs, Hs, store_covariance=True)
    np.linalg.cholesky(res.P)  # every P positive definite (raises LinAlgError otherwise)
    assert np.allclose(res.P, np.swapaxes(res.P, 1, 2), rtol=1e-12, atol=0)
    A = np.vstack([Hs, np.eye(M) / np.sqrt(P0)])
    b = np.concatenate([zs, np.zeros(M)])
    x = np.linalg.lstsq(A, b, rcond=None)[0]
    assert _rel(res.x[-1], x) < 1e-9


def _one_direction(n, M, seed):
    """Regressors a_k u along one fixed unit direction u of R^M; z = 2 a_k + noise."""
    u = np.random.default_rng(99).normal(size=M)
    u /= np.linalg.norm(u)
    g = np.random.default_rng(seed)
    a = g.normal(size=n)
    return a[:, None] * u[None, :], a * 2.0 + 0.01 * g.normal(size=n)


@pytest.mark.slow
def test_a_million_steps_of_windup_with_max_trace_stay_positive_definite():
    """λ = 0.98, one excited direction of 20, 10⁶ steps: P PD at every step, x bounded."""
    M, chunk = 20, 20_000
    est = SquareRootRLS(M, lam=0.98, P0=1.0, max_trace=1e4)
    x_max = 0.0
    for c in range(50):
        Hs, zs = _one_direction(chunk, M, seed=c)
        res = est.batch_filter(zs, Hs, store_covariance=True)
        np.linalg.cholesky(res.P)  # all 20,000 positive definite
        x_max = max(x_max, float(np.abs(res.x).max()))
        assert np.trace(res.P, axis1=1, axis2=2).max() <= 1e4 * (1 + 1e-9)
    u = Hs[0] / np.linalg.norm(Hs[0])
    assert x_max < 2.5  # x = 2 u fits the data; the unexcited components stay near 0
    assert abs(abs(u @ est.x) - 2.0) < 1e-3


def test_windup_without_max_trace_is_named_and_leaves_the_state():
    """Excitation along the first axis only (exact zeros elsewhere, so no rounding leaks
    information into the other 19 directions): P grows exactly like λ^-k there, stays
    positive definite and x stays exact until trace(P) reaches 1e300; the run then stops with a
    wind-up error at the sample ln(1e300 / 19) / -ln λ ≈ 34,050, leaving the state as it was.
    """
    M, n = 20, 40_000
    g = np.random.default_rng(3)
    a = g.normal(size=n)
    Hs = np.zeros((n, M))
    Hs[:, 0] = a
    zs = 2.0 * a + 0.01 * g.normal(size=n)
    est = SquareRootRLS(M, lam=0.98, P0=1.0)
    res = est.batch_filter(zs[:30_000], Hs[:30_000], store_covariance=False)
    x_before, P_before = est.x.copy(), est.P.copy()
    np.linalg.cholesky(P_before)  # diagonal here, so float64 can check it
    assert abs(x_before[0] - 2.0) < 1e-3 and np.array_equal(x_before[1:], np.zeros(M - 1))
    with pytest.raises(ConvergenceError, match=r"wind-up.*max_trace") as info:
        est.batch_filter(zs[30_000:], Hs[30_000:])
    k = 30_000 + int(str(info.value).split("sample ")[1].split(":")[0])
    assert abs(k - np.log(1e300 / (M - 1)) / -np.log(0.98)) < 2
    assert np.array_equal(est.x, x_before) and np.array_equal(est.P, P_before)
    assert np.isfinite(res.x).all()


def test_explicit_covariance_failure_message_names_the_cause():
    with pytest.raises(ConvergenceError, match=r"rounding.*SquareRootRLS") as info:
        check_finite_or_raise(3, "RecursiveLeastSquares", 1.0)
    assert "wind-up" not in str(info.value)
    with pytest.raises(ConvergenceError, match=r"wind-up.*max_trace"):
        check_finite_or_raise(3, "RecursiveLeastSquares", 0.98)


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    lam=st.floats(0.8, 1.0),
    log_p0=st.floats(-3.0, 12.0),
    M=st.integers(1, 6),
)
def test_property_P_symmetric_positive_definite(seed, lam, log_p0, M):
    """The factor keeps a positive diagonal, so P = L Lᵀ is positive definite; the explicit P
    formed from it is exactly symmetric and positive definite to the rounding of that product.

    Only to its rounding: with P0 up to 1e12 and regressor columns scaled by 1e-3 to 1e3, the
    first samples give cond(P) beyond 1/ε (4e16 for seed 1, P0 = 10^11.875, M = 6: unexcited
    directions at 7.5e11, excited ones at 1e-4), where no computed product L Lᵀ can pass a
    Cholesky test; its smallest eigenvalue is then within M ε ‖P‖ of zero.
    """
    g = np.random.default_rng(seed)
    n = 200
    Hs = g.normal(size=(n, M)) * 10.0 ** g.uniform(-3, 3, size=M)
    zs = Hs @ g.normal(size=M) + g.normal(size=n)
    kw = dict(lam=lam, P0=10.0**log_p0, max_trace=1e14)
    res = SquareRootRLS(M, **kw).batch_filter(zs, Hs, store_covariance=True)
    assert np.array_equal(res.P, np.swapaxes(res.P, 1, 2))
    est = SquareRootRLS(M, **kw)
    eps = np.finfo(float).eps
    for k in range(n):
        est.update(zs[k], Hs[k])
        assert np.all(np.diag(est._L) > 0.0), k
        w = np.linalg.eigvalsh(res.P[k])
        assert w[0] >= -M * eps * w[-1], (k, w)
        if w[0] > 1e3 * M * eps * w[-1]:  # well inside double precision: a Cholesky test
            np.linalg.cholesky(res.P[k])


def test_update_steps_equal_the_batch_and_return_the_prediction(rng):
    zs, Hs, _ = make_problem(rng, 30, 3, 1, False)
    batch = SquareRootRLS(3, lam=0.95, P0="diffuse").batch_filter(zs, Hs)
    est = SquareRootRLS(3, lam=0.95, P0="diffuse")
    preds = np.array([est.update(zs[k], Hs[k]) for k in range(30)])
    assert _rel(preds, batch.z_pred) < 1e-12
    assert _rel(est.x, batch.x[-1]) < 1e-12
    assert est.log_likelihood == pytest.approx(batch.log_likelihood[-1], rel=1e-12)
    shared = SquareRootRLS(3, 2, shared_regressor=True, P0=2.0)
    res2 = shared.batch_filter(np.column_stack([zs[:, 0], -zs[:, 0]]), Hs)
    assert shared.log_likelihood == pytest.approx(res2.log_likelihood[-1], rel=1e-12)
    est.predict()
    before = est.x_prior.copy()
    est.update(zs[0], Hs[0])
    assert np.array_equal(est.x_prior, before)


def test_enable_adaptation_false_keeps_x_and_P(rng):
    zs, Hs, _ = make_problem(rng, 20, 3, 1, False)
    est = SquareRootRLS(3)
    est.batch_filter(zs[:10], Hs[:10])
    x, P = est.x.copy(), est.P.copy()
    est.enable_adaptation = False
    pred = est.update(zs[10], Hs[10])
    assert np.allclose(pred, Hs[10] @ x) and np.array_equal(est.x, x)
    assert np.array_equal(est.P, P)


def test_missing_sample_applies_forgetting_only():
    est = SquareRootRLS(2, lam=0.5, P0=1.0)
    est.update(1.0, [1.0, 0.0])
    P = est.P.copy()
    est.update(None)
    assert np.allclose(est.P, P / 0.5, rtol=1e-14)


def test_user_set_state_is_used(rng):
    est = SquareRootRLS(2, P0=1.0)
    est.P = 4.0 * np.eye(2)
    est.x = np.array([1.0, -1.0])
    est.update(1.0, [1.0, 0.0])
    ref = RecursiveLeastSquares(2, P0=4.0, x0=[1.0, -1.0])
    ref.update(1.0, [1.0, 0.0])
    assert np.allclose(est.x, ref.x) and np.allclose(est.P, ref.P)


@pytest.mark.parametrize(
    ("kw", "error", "words"),
    [
        ({"lam": 1.2}, ParameterError, "'lam' parameter of SquareRootRLS"),
        ({"lam": "0.9"}, ParameterError, "'lam' parameter"),
        ({"P0": "flat"}, ParameterError, "'P0' parameter .* 'diffuse'"),
        ({"P0": -1.0}, ParameterError, "'P0' parameter"),
        ({"max_trace": 0.0}, ParameterError, "'max_trace' parameter"),
        ({"x0": [1.0]}, ShapeError, "'x0'"),
    ],
)
def test_bad_hyper_parameters_are_refused(kw, error, words):
    with pytest.raises(error, match=words):
        SquareRootRLS(2, **kw)
    est = SquareRootRLS(2, lam=0.9)
    with pytest.raises(error, match=words):
        est.set_params(**kw)
    assert est.lam == 0.9 and est.get_params()["lam"] == 0.9  # untouched on error


def test_hyper_parameters_are_read_only_and_set_params_revalidates():
    est = SquareRootRLS(2, lam=0.9)
    with pytest.raises(AttributeError):
        est.lam = 0.5
    assert est.set_params(lam=0.5) is est and est.lam == 0.5
    assert "lam=0.5" in repr(est)
    with pytest.raises(ParameterError, match="unknown parameter"):
        est.set_params(gamma=1.0)
    assert repr(SquareRootRLS(2, P0="diffuse")).count("P0='diffuse'") == 1


def test_bad_samples_leave_the_state(rng):
    zs, Hs, _ = make_problem(rng, 10, 2, 1, False)
    est = SquareRootRLS(2)
    est.batch_filter(zs, Hs)
    x, P = est.x.copy(), est.P.copy()
    with pytest.raises(NonFiniteError, match="'z' argument"):
        est.update(np.nan, [1.0, 0.0])
    with pytest.raises(NonFiniteError, match="'H' argument"):
        est.update(1.0, [np.inf, 0.0])
    bad = zs.copy()
    bad[4] = np.nan
    with pytest.raises(NonFiniteError, match="zs"):
        est.batch_filter(bad, Hs)
    assert np.array_equal(est.x, x) and np.array_equal(est.P, P)


def test_factory_name():
    est = make_estimator("rls-sqrt", 3, P0="diffuse", lam=0.99)
    assert isinstance(est, SquareRootRLS) and est.P0 == "diffuse" and est.lam == 0.99


@pytest.mark.parametrize("P0", ["diffuse", 5.0])
def test_predict_then_update_is_the_same_step_as_update(rng, P0):
    zs, Hs, _ = make_problem(rng, 25, 3, 1, False)
    a = SquareRootRLS(3, lam=0.9, P0=P0, max_trace=50.0)
    b = SquareRootRLS(3, lam=0.9, P0=P0, max_trace=50.0)
    for k in range(25):
        b.predict()
        if k % 5 == 4:  # a missing sample after predict: no second forgetting
            a.update(None)
            b.update(None)
        else:
            a.update(zs[k], Hs[k])
            b.update(zs[k], Hs[k])
        assert a.lam_k == b.lam_k
    assert _rel(b.x, a.x) < 1e-12
    assert _rel(b.P, a.P) < 1e-12
    b.predict()
    res_b = b.batch_filter(zs, Hs)  # the pending step restarts from before predict
    res_a = a.batch_filter(zs, Hs)
    assert _rel(res_b.x, res_a.x) < 1e-12


def test_process_noise_added_after_predict_is_the_prior(rng):
    """predict(); P += Q; update() — the Kalman filter with F = I — as RecursiveLeastSquares."""
    zs, Hs, _ = make_problem(rng, 20, 2, 1, False)
    Q = 0.01 * np.eye(2)
    a, b = SquareRootRLS(2, P0=1.0), RecursiveLeastSquares(2, P0=1.0)
    for k in range(20):
        for est in (a, b):
            est.predict()
            est.P = est.P + Q
            est.update(zs[k], Hs[k])
    assert _rel(a.x, b.x) < 1e-12 and _rel(a.P, b.P) < 1e-12


@pytest.mark.parametrize("P0", ["diffuse", 10.0])
@pytest.mark.parametrize(("where", "value", "name"), [("z", np.inf, "zs"), ("H", np.nan, "Hs")])
def test_a_bad_value_mid_batch_is_named_and_leaves_the_state(rng, P0, where, value, name):
    zs, Hs, _ = make_problem(rng, 40, 3, 1, False)
    est = SquareRootRLS(3, P0=P0, lam=0.99)
    est.batch_filter(zs[:2], Hs[:2])  # still diffuse with P0="diffuse"
    x, P = est.x.copy(), est.P.copy()
    zs, Hs = zs.copy(), Hs.copy()
    if where == "z":
        zs[20, 0] = value
    else:
        Hs[20, 1] = value
    with pytest.raises(NonFiniteError, match=name):
        est.batch_filter(zs, Hs)
    assert np.array_equal(est.x, x) and np.array_equal(est.P, P, equal_nan=True)


def test_without_a_bound_windup_makes_the_estimate_drift_the_square_root_does_not_cure_it():
    """Generic excited direction of 20, λ = 0.98, 8,000 steps: without max_trace rounding leaks
    information into the unexcited directions of a P grown to ~1e30 and x drifts far from the
    data's u·x = 2 (measured ~1e16 at 8,000 steps); with max_trace = 1e4 it stays at 2u."""
    M = 20
    Hs, zs = _one_direction(8_000, M, seed=3)
    free = SquareRootRLS(M, lam=0.98, P0=1.0).batch_filter(zs, Hs)
    bounded = SquareRootRLS(M, lam=0.98, P0=1.0, max_trace=1e4).batch_filter(zs, Hs)
    assert np.abs(free.x[-1]).max() > 1e3
    assert np.abs(bounded.x).max() < 2.5
