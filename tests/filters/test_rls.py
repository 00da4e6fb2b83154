"""RecursiveLeastSquares against closed forms, filterpy, statsmodels and its own loop."""

from __future__ import annotations

import numpy as np
import pytest
from filterpy.common import Saver
from filterpy.kalman import KalmanFilter
from filters_data import LAYOUTS, make_problem, stacked

from rplik.exceptions import NonFiniteError, ParameterError, ShapeError
from rplik.filters import RecursiveLeastSquares


@pytest.mark.parametrize(("dim_z", "shared"), LAYOUTS)
@pytest.mark.parametrize("lam", [1.0, 0.95])
def test_closed_form_every_step(rng, dim_z, shared, lam):
    """x_k = (λᵏ P0⁻¹ + Σ λᵏ⁻ⁱ φφᵀ)⁻¹ (λᵏ P0⁻¹ x0 + Σ λᵏ⁻ⁱ φ y) and P_k = (...)⁻¹."""
    M, n = 3, 40
    zs, Hs, _ = make_problem(rng, n, M, dim_z, shared)
    P0 = np.diag([2.0, 0.5, 3.0])
    x0 = rng.normal(size=(M,) if dim_z == 1 or not shared else (M, dim_z))
    rls = RecursiveLeastSquares(M, dim_z, lam=lam, P0=P0, x0=x0, shared_regressor=shared)
    res = rls.batch_filter(zs, Hs, store_covariance=True)
    X0 = x0.reshape(M, -1)
    for k in range(1, n + 1):
        Phi, Y = stacked(zs[:k], Hs[:k], dim_z, shared)
        r = Phi.shape[0] // k
        w = np.repeat(lam ** (k - 1 - np.arange(k)), r)
        info = lam**k * np.linalg.inv(P0) + Phi.T @ (w[:, None] * Phi)
        rhs = lam**k * np.linalg.inv(P0) @ X0 + Phi.T @ (w[:, None] * Y)
        x = np.linalg.solve(info, rhs)
        np.testing.assert_allclose(res.x[k - 1].reshape(M, -1), x, rtol=1e-9, atol=1e-11)
        np.testing.assert_allclose(res.P[k - 1], np.linalg.inv(info), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("dim_z", [1, 3])
@pytest.mark.parametrize("lam", [1.0, 0.9])
def test_equals_filterpy_kalman_filter_step_by_step(rng, dim_z, lam):
    M, n = 4, 60
    zs, Hs, _ = make_problem(rng, n, M, dim_z, shared=False)
    Hs = Hs.reshape(n, dim_z, M)
    rls = RecursiveLeastSquares(M, dim_z, lam=lam, P0=5.0)
    kf = KalmanFilter(dim_x=M, dim_z=dim_z)
    kf.x = np.zeros((M, 1))
    kf.P = 5.0 * np.eye(M)
    kf.F = np.eye(M)
    kf.Q = np.zeros((M, M))
    kf.R = np.eye(dim_z)
    kf.alpha = 1.0 / np.sqrt(lam)
    for k in range(n):
        kf.predict()
        kf.update(zs[k].reshape(dim_z, 1), H=Hs[k])
        rls.update(zs[k], Hs[k] if dim_z > 1 else Hs[k, 0])
        np.testing.assert_allclose(rls.x, kf.x[:, 0], rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(rls.P, kf.P, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(rls.P_prior, kf.P_prior, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(rls.K, kf.K, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(rls.S, kf.S, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(rls.y, kf.y[:, 0], rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(rls.log_likelihood, kf.log_likelihood, rtol=1e-10)


def test_final_estimate_equals_statsmodels_recursive_ls(rng):
    from statsmodels.regression.recursive_ls import RecursiveLS

    n, M = 500, 4
    zs, Hs, _ = make_problem(rng, n, M, 1, False, noise=0.3)
    sm = RecursiveLS(zs[:, 0], Hs).fit()
    rls = RecursiveLeastSquares(M, P0=1e10)
    rls.batch_filter(zs, Hs)
    np.testing.assert_allclose(rls.x, sm.params, rtol=1e-7)
    ols = np.linalg.lstsq(Hs, zs[:, 0], rcond=None)[0]
    np.testing.assert_allclose(rls.x, ols, rtol=1e-7)


@pytest.mark.parametrize(("dim_z", "shared"), LAYOUTS)
def test_batch_filter_equals_update_loop(rng, dim_z, shared):
    M, n = 4, 200
    zs, Hs, _ = make_problem(rng, n, M, dim_z, shared)
    kw = dict(lam=0.97, P0=[1.0, 2.0, 3.0, 4.0], shared_regressor=shared, max_trace=50.0)
    a = RecursiveLeastSquares(M, dim_z, **kw)
    res = a.batch_filter(zs, Hs, store_covariance=True)
    b = RecursiveLeastSquares(M, dim_z, **kw)
    saver = Saver(b)
    for k in range(n):
        if k % 2:
            b.predict()  # predict() + update() is the same step as update()
        b.update(zs[k], Hs[k])
        saver.save()
    saver.to_array()
    np.testing.assert_array_equal(saver.x, res.x)
    np.testing.assert_array_equal(saver.P, res.P)
    np.testing.assert_array_equal(saver.x_prior, res.x_prior)
    np.testing.assert_array_equal(saver.K, res.K)
    np.testing.assert_array_equal(saver.S, res.S)
    np.testing.assert_array_equal(saver.y, res.y)
    # update() evaluates the log-likelihood per step in the kernel; batch_filter derives it
    # afterwards from y and S with numpy's vectorised log: equal to rounding, not bit for bit
    np.testing.assert_allclose(saver.log_likelihood, res.log_likelihood, rtol=1e-14, atol=0)
    np.testing.assert_allclose(res.z_pred + res.y, zs.reshape(n, dim_z), rtol=1e-13, atol=1e-14)
    Xp = res.x_prior.reshape(n, M, -1)
    pred = (
        np.einsum("nm,nmq->nq", Hs, Xp) if Hs.ndim == 2 else np.einsum("nrm,nm->nr", Hs, Xp[..., 0])
    )
    np.testing.assert_allclose(res.z_pred, pred, rtol=1e-12, atol=1e-12)
    for name in ("x", "P", "x_prior", "P_prior", "K", "S", "y", "lam_k", "log_likelihood"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def test_batch_filter_continues_from_state(rng):
    zs, Hs, _ = make_problem(rng, 100, 3, 1, False)
    a = RecursiveLeastSquares(3, lam=0.99)
    a.batch_filter(zs[:40], Hs[:40])
    a.batch_filter(zs[40:], Hs[40:])
    b = RecursiveLeastSquares(3, lam=0.99)
    b.batch_filter(zs, Hs)
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.P, b.P)


def test_missing_sample_applies_only_forgetting(rng):
    rls = RecursiveLeastSquares(2, lam=0.9, P0=1.0)
    rls.update(1.0, [1.0, 0.5])
    x, P = rls.x.copy(), rls.P.copy()
    rls.update(None)
    np.testing.assert_array_equal(rls.x, x)
    np.testing.assert_allclose(rls.P, P / 0.9)
    assert np.all(np.isnan(rls.z))


def test_nonfinite_sample_is_refused_and_state_kept():
    rls = RecursiveLeastSquares(2, P0=1.0)
    rls.update(1.0, [1.0, 0.5])
    before = {k: np.copy(getattr(rls, k)) for k in ("x", "P", "K", "y", "x_prior")}
    with pytest.raises(NonFiniteError, match="'z'"):
        rls.update(np.nan, [1.0, 0.5])
    with pytest.raises(NonFiniteError, match="'H'"):
        rls.update(1.0, [np.inf, 0.5])
    for k, v in before.items():
        np.testing.assert_array_equal(getattr(rls, k), v)
    with pytest.raises(NonFiniteError, match="'zs'"):
        rls.batch_filter([1.0, np.nan], [[1.0, 0.0], [0.0, 1.0]])
    np.testing.assert_array_equal(rls.x, before["x"])


@pytest.mark.parametrize(("dim_z", "shared"), LAYOUTS)
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("where", ["zs", "Hs"])
def test_batch_filter_refuses_any_nonfinite_value_and_names_it(rng, dim_z, shared, bad, where):
    """batch_filter leaves the finiteness check to its kernel: every position must still be
    caught, with the argument and index named and the estimator untouched."""
    M, n = 3, 30
    zs, Hs, _ = make_problem(rng, n, M, dim_z, shared)
    rls = RecursiveLeastSquares(M, dim_z, lam=0.97, P0=10.0, shared_regressor=shared)
    rls.batch_filter(zs[:5], Hs[:5])
    before = {k: np.copy(getattr(rls, k)) for k in ("x", "P", "K", "y", "x_prior", "P_prior")}
    data = {"zs": zs.copy(), "Hs": Hs.copy()}
    for _ in range(8):
        arr = data[where].copy()
        index = tuple(int(rng.integers(0, s)) for s in arr.shape)
        arr[index] = bad
        args = {**data, where: arr}
        with pytest.raises(NonFiniteError, match=rf"'{where}'.*index \({index[0]}, "):
            rls.batch_filter(args["zs"], args["Hs"])
        for k, v in before.items():
            np.testing.assert_array_equal(getattr(rls, k), v)


def test_trace_bound_holds(rng):
    n = 5000
    Hs = np.column_stack([np.ones(n), np.ones(n)])  # one direction never excited
    zs = Hs @ [1.0, 2.0] + 0.01 * rng.normal(size=n)
    rls = RecursiveLeastSquares(2, lam=0.95, P0=1.0, max_trace=100.0)
    res = rls.batch_filter(zs, Hs, store_covariance=True)
    tr = np.trace(res.P, axis1=1, axis2=2)
    assert tr.max() <= 100.0 * (1 + 1e-12)
    assert tr.max() > 50.0  # the guard, not the data, bounds it


@pytest.mark.parametrize(
    ("kwargs", "exc", "match"),
    [
        (dict(dim_x=0), ParameterError, "'dim_x'"),
        (dict(dim_x=2.5), ParameterError, "'dim_x'"),
        (dict(dim_x=2, dim_z=0), ParameterError, "'dim_z'"),
        (dict(dim_x=2, lam=0.0), ParameterError, r"'lam'.*\(0, 1\]"),
        (dict(dim_x=2, lam=1.2), ParameterError, r"'lam'.*Got 1.2"),
        (dict(dim_x=2, lam=float("nan")), ParameterError, "'lam'"),
        (dict(dim_x=2, P0=-1.0), ParameterError, "'P0'"),
        (dict(dim_x=2, P0=float("inf")), ParameterError, "'P0'"),
        (dict(dim_x=2, P0=[1.0, 0.0]), ParameterError, "'P0'"),
        (dict(dim_x=2, P0=[1.0, np.nan]), NonFiniteError, "'P0'"),
        (dict(dim_x=2, P0=[[1.0, 2.0], [2.0, 1.0]]), ParameterError, "positive definite"),
        (dict(dim_x=2, P0=[[1.0, 0.5], [0.0, 1.0]]), ParameterError, "symmetric"),
        (dict(dim_x=2, P0=np.eye(3)), ShapeError, "'P0'"),
        (dict(dim_x=2, x0=[1.0, 2.0, 3.0]), ShapeError, "'x0'"),
        (dict(dim_x=2, max_trace=-1.0), ParameterError, "'max_trace'"),
        (dict(dim_x=2, shared_regressor="yes"), ParameterError, "'shared_regressor'"),
    ],
)
def test_bad_parameters(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        RecursiveLeastSquares(**kwargs)


@pytest.mark.parametrize(
    ("z", "H", "match"),
    [
        ([1.0, 2.0], [1.0, 0.0], "'z'.*shape"),
        (1.0, [1.0, 0.0, 3.0], "'H'.*shape"),
        (1.0, [[1.0, 0.0], [0.0, 1.0]], "'H'.*shape"),
    ],
)
def test_bad_update_shapes(z, H, match):
    rls = RecursiveLeastSquares(2)
    with pytest.raises(ShapeError, match=match):
        rls.update(z, H)


def test_bad_batch_shapes():
    rls = RecursiveLeastSquares(2, 3, shared_regressor=True)
    with pytest.raises(ShapeError, match="'zs'"):
        rls.batch_filter(np.zeros((5, 2)), np.zeros((5, 2)))
    with pytest.raises(ShapeError, match="'Hs'"):
        rls.batch_filter(np.zeros((5, 3)), np.zeros((4, 2)))
    with pytest.raises(ShapeError, match="'Hs'"):
        RecursiveLeastSquares(2, 3).batch_filter(np.zeros((5, 3)), np.zeros((5, 2)))


def test_batch_filter_keeps_covariances_only_when_asked() -> None:
    rng = np.random.default_rng(3)
    Hs = rng.normal(size=(30, 3))
    zs = Hs @ np.array([1.0, 2.0, 3.0])
    plain = RecursiveLeastSquares(3).batch_filter(zs, Hs)
    kept = RecursiveLeastSquares(3).batch_filter(zs, Hs, store_covariance=True)
    assert plain.P is None
    assert kept.P.shape == (30, 3, 3)
    np.testing.assert_array_equal(plain.x, kept.x)


def test_state_set_between_updates_is_used(rng):
    """update() reuses its own last x and P without re-checking them; anything the user
    assigns or writes in place in between must still be what the next update starts from."""
    M, n = 3, 12
    zs, Hs, _ = make_problem(rng, n, M, 1, False)
    a = RecursiveLeastSquares(M, P0=5.0)
    b = RecursiveLeastSquares(M, P0=5.0)
    for k in range(n):
        a.update(zs[k], Hs[k])
        if k == 3:
            a.x = a.x[::-1]  # a reversed view of the same memory
        if k == 6:
            a.x[0] += 1.0  # in place
            a.P = 2.0 * a.P
        if k == 9:
            a.P[1, 1] += 0.5  # in place (stays SPD)
        b.x, b.P = np.array(a.x), np.array(a.P)  # b always starts from a's public state
        if k + 1 < n:
            a.update(zs[k + 1], Hs[k + 1])
            b.update(zs[k + 1], Hs[k + 1])
            np.testing.assert_array_equal(a.x, b.x)
            np.testing.assert_array_equal(a.P, b.P)
