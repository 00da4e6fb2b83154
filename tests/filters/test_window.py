"""SlidingWindowLS equals a batch least squares over the last L samples at every sample."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rplik.exceptions import ParameterError
from rplik.filters import SlidingWindowLS


def window_lstsq(zs, Hs, L, k):
    a = max(0, k - L + 1)
    return np.linalg.lstsq(Hs[a : k + 1], zs[a : k + 1], rcond=None)[0]


def max_rel_error(res, zs, Hs, L, start):
    worst = 0.0
    for k in range(start, len(zs)):
        ref = window_lstsq(zs, Hs, L, k)
        worst = max(worst, np.abs(res.x[k] - ref).max() / max(1.0, np.abs(ref).max()))
    return worst


def regressors(rng, n, M, cond):
    """Correlated regressors with column scales spread over ``cond`` (1: well conditioned)."""
    mix = np.eye(M) + 0.5 * rng.normal(size=(M, M)) * (cond > 1)
    scales = np.logspace(0.0, np.log10(cond), M)
    return (rng.normal(size=(n, M)) @ mix) * scales


@pytest.mark.parametrize(("cond", "L"), [(1.0, 25), (1e3, 60), (1e5, 40)])
def test_every_step_over_a_long_run(rng, cond, L):
    M, n = 5, 12_000
    Hs = regressors(rng, n, M, cond)
    theta = rng.normal(size=M) / np.logspace(0.0, np.log10(cond), M)
    zs = Hs @ theta + 0.01 * rng.normal(size=n)
    win = SlidingWindowLS(M, window=L)
    res = win.batch_filter(zs, Hs, store_covariance=True)
    assert max_rel_error(res, zs, Hs, L, M) < 1e-9
    # P is the inverse information of the window, and K its weight on the newest sample
    A = Hs[-L:]
    P = np.linalg.inv(A.T @ A)
    np.testing.assert_allclose(win.P, P, rtol=1e-8 * cond, atol=0)
    np.testing.assert_allclose(res.K[-1, :, 0], P @ Hs[-1], rtol=1e-8 * cond, atol=1e-14)


@settings(max_examples=80, deadline=None)
@given(
    M=st.integers(1, 5),
    extra=st.integers(0, 30),
    n=st.integers(1, 200),
    q=st.integers(1, 2),
    spread=st.sampled_from([0.0, 2.0]),
    seed=st.integers(0, 2**32 - 1),
)
def test_equals_batch_ls_for_any_size(M, extra, n, q, spread, seed):
    rng = np.random.default_rng(seed)
    L = M + extra
    # spread > 0: each sample scaled by 10^U(-spread, spread), so single samples dominate
    Hs = rng.normal(size=(n, M)) * 10.0 ** rng.uniform(-spread, spread, size=(n, 1))
    zs = Hs @ rng.normal(size=(M, q)) + 0.1 * rng.normal(size=(n, q))
    win = SlidingWindowLS(M, q, window=L, shared_regressor=q > 1)
    res = win.batch_filter(zs if q > 1 else zs[:, 0], Hs)
    xs = res.x if q > 1 else res.x[:, :, None]
    for k in range(n):
        if min(k + 1, L) >= M:  # random rows: full rank once there are M of them
            ref = window_lstsq(zs, Hs, L, k)
            # 1e-9 while the window's condition number is moderate (< ~1e4); beyond, both this
            # and lstsq carry errors of order cond·eps, so the bound grows with it
            cond = np.linalg.cond(Hs[max(0, k - L + 1) : k + 1])
            tol = max(1e-9, 1e3 * np.finfo(float).eps * cond)
            np.testing.assert_allclose(xs[k], ref, rtol=0, atol=tol * max(1.0, abs(ref).max()))
        else:
            np.testing.assert_array_equal(xs[k], 0.0)  # x0 held until full rank


def test_loop_of_updates_equals_batch_and_splits(rng):
    M, n, L = 3, 500, 17
    Hs = rng.normal(size=(n, M))
    zs = Hs @ rng.normal(size=M) + 0.1 * rng.normal(size=n)
    a = SlidingWindowLS(M, window=L)
    a.batch_filter(zs, Hs)
    b = SlidingWindowLS(M, window=L)
    b.batch_filter(zs[:123], Hs[:123])
    for k in range(123, n):
        b.update(zs[k], Hs[k])
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.P, b.P)
    assert b.n_in_window == L and b.full_rank


def test_rank_deficient_window_holds_the_estimate_and_p_is_infinite():
    M, L = 2, 10
    est = SlidingWindowLS(M, window=L, x0=[5.0, 6.0])
    est.update(1.0, [1.0, 0.0])
    np.testing.assert_array_equal(est.x, [5.0, 6.0])
    assert not est.full_rank and np.isinf(est.P).all()
    est.update(2.0, [0.0, 1.0])
    np.testing.assert_allclose(est.x, [1.0, 2.0])
    assert est.full_rank
    for _ in range(L):  # excitation stops: the window empties of information
        est.update(0.0, [0.0, 0.0])
    assert not est.full_rank
    np.testing.assert_allclose(est.x, [1.0, 2.0])  # last unique estimate held


def test_a_parameter_step_is_fully_tracked_after_one_window(rng):
    M, L = 3, 30
    Hs = rng.normal(size=(200, M))
    theta = np.where(np.arange(200)[:, None] < 100, [1.0, 2.0, 3.0], [1.5, 2.0, 2.0])
    zs = np.einsum("nm,nm->n", Hs, theta)
    res = SlidingWindowLS(M, window=L).batch_filter(zs, Hs)
    np.testing.assert_allclose(res.x[99], [1.0, 2.0, 3.0], atol=1e-12)
    assert np.abs(res.x[100 + L - 2] - [1.5, 2.0, 2.0]).max() > 1e-3  # one old sample left
    np.testing.assert_allclose(res.x[100 + L - 1 :], np.tile([1.5, 2.0, 2.0], (100 - L + 1, 1)))


@pytest.mark.parametrize(
    ("kw", "msg"),
    [
        ({"window": 2}, "'window' parameter of SlidingWindowLS"),
        ({"window": 10.0}, "'window'"),
        ({"window": 10, "x0": [1.0]}, "'x0'"),
    ],
)
def test_bad_parameters(kw, msg):
    with pytest.raises((ParameterError, ValueError), match=msg):
        SlidingWindowLS(3, **kw)


def test_set_params_window_restarts(rng):
    est = SlidingWindowLS(2, window=5)
    est.batch_filter(rng.normal(size=20), rng.normal(size=(20, 2)))
    est.set_params(window=8)
    assert est.window == 8 and est.n_in_window == 0


def test_assigning_x_is_refused_not_ignored(rng):
    est = SlidingWindowLS(2, window=5)
    est.batch_filter(rng.normal(size=20), rng.normal(size=(20, 2)))
    x = est.x.copy()
    est.x = np.array([9.0, 9.0])
    with pytest.raises(ParameterError, match="cannot be assigned"):
        est.update(1.0, [1.0, 1.0])
    np.testing.assert_array_equal(est.x, x)


def test_ill_posed_downdate_falls_back_to_an_exact_rebuild(rng):
    # every 9th sample carries almost all the information along x0; when it leaves, the
    # hyperbolic downdate is ill-posed (|h_0| ≈ R_00) and the factor is rebuilt from the buffer
    M, L, n = 2, 8, 400
    Hs = np.column_stack([1e-4 * rng.normal(size=n), rng.normal(size=n)])
    Hs[::9, 0] = 1e3
    zs = Hs @ [0.5, -1.5] + 1e-3 * rng.normal(size=n)
    res = SlidingWindowLS(M, window=L).batch_filter(zs, Hs)
    assert max_rel_error(res, zs, Hs, L, M) < 1e-9


def rotated_regressors(rng, n, M, cond):
    """Regressors whose ill-conditioning lies along random directions, not along the axes."""
    Q1, _ = np.linalg.qr(rng.normal(size=(M, M)))
    Q2, _ = np.linalg.qr(rng.normal(size=(M, M)))
    return rng.normal(size=(n, M)) @ (Q1 @ np.diag(np.logspace(0.0, -np.log10(cond), M)) @ Q2)


def max_error_over_bound(res, zs, Hs, L, start):
    """Largest ``error / (10³ ε cond)`` over the samples, the docstring's bound."""
    worst = 0.0
    for k in range(start, len(zs)):
        a = max(0, k - L + 1)
        ref = window_lstsq(zs, Hs, L, k)
        err = np.abs(res.x[k] - ref).max() / max(1.0, np.abs(ref).max())
        bound = 1e3 * np.finfo(float).eps * np.linalg.cond(Hs[a : k + 1])
        worst = max(worst, err / bound)
    return worst


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_parameter_step_inside_the_window_keeps_the_stated_bound(seed):
    # the tracking case the window exists for: while a step sits inside the window its
    # residual is large, and a hyperbolic downdate then errs by ~ eps cond² |r| / |H| (4e-8 to
    # 2.5e-7 here, up to 10x the bound, before the residual test made such samples rebuild)
    rng = np.random.default_rng(seed)
    M, L, n = 5, 40, 1500
    Hs = rotated_regressors(rng, n, M, 1e5)
    th1 = rng.normal(size=M)
    theta = np.where(np.arange(n)[:, None] < n // 2, th1, th1 + rng.normal(size=M))
    zs = np.einsum("nm,nm->n", Hs, theta)
    res = SlidingWindowLS(M, window=L).batch_filter(zs, Hs)
    assert max_error_over_bound(res, zs, Hs, L, M) < 1.0


def test_consistent_rotated_data_stay_far_inside_the_bound(rng):
    M, L, n = 5, 40, 1500
    Hs = rotated_regressors(rng, n, M, 1e5)
    zs = Hs @ rng.normal(size=M)
    res = SlidingWindowLS(M, window=L).batch_filter(zs, Hs)
    assert max_error_over_bound(res, zs, Hs, L, M) < 0.05
