"""P stays symmetric positive definite: 10^6 steps at λ = 0.98, and for arbitrary data."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from textbook import textbook_rls_run

from rplik.exceptions import ConvergenceError
from rplik.filters import RecursiveLeastSquares

N = 10**6


def _assert_spd(P):
    np.testing.assert_array_equal(P, P.T)
    np.linalg.cholesky(P)
    assert np.all(np.isfinite(P))


def test_spd_over_a_million_steps_with_exciting_data(rng):
    Hs = rng.normal(size=(N, 4))
    zs = Hs @ [1.0, -2.0, 0.5, 3.0] + 0.01 * rng.normal(size=N)
    rls = RecursiveLeastSquares(4, lam=0.98, P0=100.0)
    for chunk in range(0, N, N // 10):
        rls.batch_filter(
            zs[chunk : chunk + N // 10], Hs[chunk : chunk + N // 10], store_covariance=False
        )
        _assert_spd(rls.P)
    np.testing.assert_allclose(rls.x, [1.0, -2.0, 0.5, 3.0], atol=0.01)


@pytest.mark.slow
def test_poor_excitation_textbook_blows_up_guarded_rls_stays_spd(rng):
    """Regressor [1, sin, cos, 1]: direction (1, 0, 0, -1) is never excited."""
    w = 0.01 * np.arange(N)
    Hs = np.column_stack([np.ones(N), np.sin(w), np.cos(w), np.ones(N)])
    zs = Hs @ [0.5, 1.0, 2.0, 0.5] + 0.01 * rng.normal(size=N)
    steps = textbook_rls_run(np.zeros(4), 100.0 * np.eye(4), 0.98, zs, Hs)
    assert steps < N  # the textbook Eq. 25 overflows (~35,000 steps)
    unguarded = RecursiveLeastSquares(4, lam=0.98, P0=100.0)
    with pytest.raises(ConvergenceError, match="max_trace"):
        unguarded.batch_filter(zs, Hs, store_covariance=False)
    np.testing.assert_array_equal(unguarded.P, 100.0 * np.eye(4))  # state untouched
    guarded = RecursiveLeastSquares(4, lam=0.98, P0=100.0, max_trace=1e4)
    for chunk in range(0, N, N // 4):
        guarded.batch_filter(
            zs[chunk : chunk + N // 4], Hs[chunk : chunk + N // 4], store_covariance=False
        )
        _assert_spd(guarded.P)
        assert np.trace(guarded.P) <= 1e4 * (1 + 1e-12)
    pred = Hs[-1000:] @ guarded.x
    np.testing.assert_allclose(pred, zs[-1000:], atol=0.05)


@settings(max_examples=30, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    M=st.sampled_from((1, 3, 6)),  # few shapes: the batch kernel is compiled per (M, r)
    r=st.sampled_from((1, 3)),
    lam=st.floats(0.5, 1.0),
    p0=st.floats(1e-3, 1e3),
    scale=st.floats(1e-3, 1e3),
)
def test_covariance_spd_for_any_data(seed, M, r, lam, p0, scale):
    g = np.random.default_rng(seed)
    n = 50
    Hs = scale * g.normal(size=(n, r, M)) if r > 1 else scale * g.normal(size=(n, M))
    zs = g.normal(size=(n, r))
    res = RecursiveLeastSquares(M, r, lam=lam, P0=p0).batch_filter(zs, Hs, store_covariance=True)
    for P in res.P:
        np.testing.assert_array_equal(P, P.T)
        assert np.linalg.eigvalsh(P).min() > 0
