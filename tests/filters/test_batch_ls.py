"""BatchLeastSquares: Eq. 21 against numpy's lstsq, and equal to RLS at λ = 1."""

from __future__ import annotations

import numpy as np
import pytest
from filters_data import LAYOUTS, make_problem, stacked

from rplik.exceptions import NonFiniteError, ParameterError
from rplik.filters import BatchLeastSquares, RecursiveLeastSquares


@pytest.mark.parametrize(("dim_z", "shared"), LAYOUTS)
def test_same_prior_gives_rls_answer_at_every_step(rng, dim_z, shared):
    zs, Hs, _ = make_problem(rng, 300, 4, dim_z, shared)
    P0 = [3.0, 1.0, 0.2, 8.0]
    a = RecursiveLeastSquares(4, dim_z, P0=P0, shared_regressor=shared).batch_filter(
        zs, Hs, store_covariance=True
    )
    b = BatchLeastSquares(4, dim_z, P0=P0, shared_regressor=shared).batch_filter(
        zs, Hs, store_covariance=True
    )
    for name in ("x", "x_prior", "P", "K", "S", "y", "z_pred", "log_likelihood"):
        np.testing.assert_allclose(
            getattr(b, name), getattr(a, name), rtol=1e-8, atol=1e-11, err_msg=name
        )


@pytest.mark.parametrize(("dim_z", "shared"), LAYOUTS)
def test_fit_equals_lstsq_and_prefix_solution(rng, dim_z, shared):
    zs, Hs, _ = make_problem(rng, 200, 5, dim_z, shared)
    Phi, Y = stacked(zs, Hs, dim_z, shared)
    ref = np.linalg.lstsq(Phi, Y, rcond=None)[0]
    est = BatchLeastSquares(5, dim_z, shared_regressor=shared).fit(zs, Hs)
    np.testing.assert_allclose(est.x.reshape(5, -1), ref, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(est.P, np.linalg.inv(Phi.T @ Phi), rtol=1e-9)
    res = BatchLeastSquares(5, dim_z, shared_regressor=shared).batch_filter(
        zs, Hs, store_covariance=True
    )
    np.testing.assert_allclose(res.x[-1].reshape(5, -1), ref, rtol=1e-8, atol=1e-10)


def test_weights_equal_row_scaling(rng):
    zs, Hs, _ = make_problem(rng, 100, 3, 1, False)
    w = rng.uniform(0.1, 5.0, size=100)
    est = BatchLeastSquares(3).fit(zs, Hs, weights=w)
    ref = np.linalg.lstsq(Hs * np.sqrt(w)[:, None], zs[:, 0] * np.sqrt(w), rcond=None)[0]
    np.testing.assert_allclose(est.x, ref, rtol=1e-10)
    seq = BatchLeastSquares(3)
    for k in range(100):
        seq.update(zs[k], Hs[k], weight=w[k])
    np.testing.assert_allclose(seq.x, ref, rtol=1e-8)


def test_without_prior_covariance_undefined_until_full_rank(rng):
    zs, Hs, _ = make_problem(rng, 10, 3, 1, False)
    res = BatchLeastSquares(3).batch_filter(zs, Hs, store_covariance=True)
    assert np.all(np.isnan(res.P[:2]))
    assert np.all(np.isfinite(res.P[2:]))
    # one sample: the minimum-norm solution
    np.testing.assert_allclose(res.x[0], np.linalg.pinv(Hs[:1]) @ zs[0], rtol=1e-10)


def test_bad_input_leaves_state():
    est = BatchLeastSquares(2)
    est.update(1.0, [1.0, 0.0])
    x = est.x.copy()
    with pytest.raises(NonFiniteError, match="'z'"):
        est.update(np.nan, [1.0, 0.0])
    with pytest.raises(ParameterError, match="'weights'"):
        est.update(1.0, [1.0, 0.0], weight=-1.0)
    with pytest.raises(ParameterError, match="'P0'"):
        BatchLeastSquares(2, P0=-1.0)
    np.testing.assert_array_equal(est.x, x)
    assert est.n_samples_ == 1


# -- issue 14: orthogonal updates, the estimator corners ------------------------------------------
def _prefix_lstsq(zs, Hs, k):
    return np.linalg.lstsq(Hs[:k], zs[:k], rcond=None)[0]


@pytest.mark.parametrize(("dim_z", "shared"), LAYOUTS)
def test_every_step_equals_lstsq_on_the_prefix(rng, dim_z, shared):
    zs, Hs, _ = make_problem(rng, 60, 4, dim_z, shared)
    res = BatchLeastSquares(4, dim_z, shared_regressor=shared).batch_filter(zs, Hs)
    r = 1 if (dim_z == 1 or shared) else dim_z
    for k in range(-(-4 // r), 61):  # from the first full-rank prefix
        Phi, Y = stacked(zs[:k], Hs[:k], dim_z, shared)
        ref = np.linalg.lstsq(Phi, Y, rcond=None)[0]
        np.testing.assert_allclose(
            res.x[k - 1].reshape(4, -1), ref, rtol=1e-10, atol=1e-12, err_msg=f"step {k}"
        )


def _normal_equations(zs, Hs, k):
    """The former implementation's arithmetic: solve (ΦᵀΦ) x = Φᵀz (squares the condition)."""
    A, b = Hs[:k], zs[:k]
    evals, evecs = np.linalg.eigh(A.T @ A)
    return evecs @ ((evecs.T @ (A.T @ b)) / evals)


def test_ill_conditioned_early_steps_are_accurate():
    """Issue 13's case: the QR factor keeps the accuracy a backward-stable solver guarantees.

    Each prefix's estimate is compared with the exact parameters at the bound of a backward
    stable least-squares solver on a consistent system, ``cond(H_k) eps`` relative
    (docs/explanations/tolerances.md); the normal equations square the condition and break it.
    The reference is ``theta`` itself, not LAPACK's ``lstsq``, whose own error (up to
    ``0.3 cond eps`` here) moves with the LAPACK build.
    """
    t = np.linspace(0.0, 1.0, 40)
    Hs = np.vander(t, 6, increasing=True)  # cond 4e6 on the first 8 samples, 3.5e3 on all 40
    theta = np.array([1.0, -2.0, 3.0, -1.0, 0.5, 0.25])
    zs = Hs @ theta
    res = BatchLeastSquares(6).batch_filter(zs, Hs)
    eps = np.finfo(float).eps
    worst_qr = worst_ne = 0.0  # relative errors in units of cond(H_k) eps
    for k in range(8, 41):
        bound = np.linalg.cond(Hs[:k]) * eps
        scale = np.linalg.norm(theta)
        worst_qr = max(worst_qr, np.linalg.norm(res.x[k - 1] - theta) / scale / bound)
        worst_ne = max(
            worst_ne, np.linalg.norm(_normal_equations(zs, Hs, k) - theta) / scale / bound
        )
    assert worst_qr < 1.0
    assert worst_ne > 100.0  # the test can tell the two apart


@pytest.mark.parametrize("scale", [1e300, 1e-300, 1e150, 1e-150])
def test_batch_filter_at_extreme_scales_equals_fit(rng, scale):
    zs, Hs, _ = make_problem(rng, 50, 3, 1, False)
    fit = BatchLeastSquares(3).fit(zs * scale, Hs * scale)
    res = BatchLeastSquares(3).batch_filter(zs * scale, Hs * scale)
    ref = _prefix_lstsq(zs, Hs, 50).ravel()
    np.testing.assert_allclose(fit.x, ref, rtol=1e-10)
    np.testing.assert_allclose(res.x[-1], ref, rtol=1e-10)
    assert np.all(np.isfinite(res.S[3:])) and np.all(np.isfinite(res.K[3:]))


def test_fit_in_chunks_equals_one_shot(rng, monkeypatch):
    import rplik.filters.batch as batch

    zs, Hs, _ = make_problem(rng, 1000, 5, 2, False)
    one = BatchLeastSquares(5, 2).fit(zs, Hs)
    monkeypatch.setattr(batch, "FIT_CHUNK_ROWS", 7)
    many = BatchLeastSquares(5, 2).fit(zs, Hs)
    np.testing.assert_allclose(many.x, one.x, rtol=1e-12)
    np.testing.assert_allclose(many.P, one.P, rtol=1e-10)


def test_update_with_nan_leaves_x_prior_and_p_prior():
    est = BatchLeastSquares(2)
    est.update(1.0, [1.0, 0.0])
    est.update(2.0, [0.0, 1.0])
    before = {k: np.copy(getattr(est, k)) for k in ("x", "P", "x_prior", "P_prior", "K", "S")}
    with pytest.raises(NonFiniteError):
        est.update(np.nan, [1.0, 1.0])
    for k, v in before.items():
        np.testing.assert_array_equal(getattr(est, k), v, err_msg=k)


def test_no_covariance_history_unless_asked(rng):
    zs, Hs, _ = make_problem(rng, 30, 3, 1, False)
    assert BatchLeastSquares(3).batch_filter(zs, Hs).P is None
    assert BatchLeastSquares(3).batch_filter(zs, Hs, store_covariance=True).P.shape == (30, 3, 3)
