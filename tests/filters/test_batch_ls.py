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
