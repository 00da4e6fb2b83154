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


@pytest.mark.slow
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


# -- issue 14: the estimators' corners ------------------------------------------------------------
from rplik.exceptions import NonFiniteError, ParameterError, ShapeError  # noqa: E402
from rplik.filters import BatchLeastSquares  # noqa: E402


def test_a_user_set_negative_covariance_is_refused():
    rls = RecursiveLeastSquares(2)
    rls.P = -np.eye(2)
    with pytest.raises(ParameterError, match="'P' parameter of RecursiveLeastSquares must be pos"):
        rls.update(1.0, [1.0, 0.0])
    with pytest.raises(ParameterError, match="positive definite"):
        rls.batch_filter([1.0], [[1.0, 0.0]])
    with pytest.raises(ParameterError, match="positive definite"):
        rls.predict()


def test_a_user_set_nan_state_is_named_not_called_wind_up():
    rls = RecursiveLeastSquares(2)
    rls.x = np.array([np.nan, 0.0])
    with pytest.raises(NonFiniteError, match="'x' argument of RecursiveLeastSquares") as info:
        rls.update(1.0, [1.0, 0.0])
    assert "wind-up" not in str(info.value)


@pytest.mark.parametrize(
    ("z", "H", "error", "words"),
    [
        ("1.0", [1.0, 0.0], ParameterError, "'z' argument .* must hold real numbers. Got strings"),
        (1.0, ["a", "b"], ParameterError, "'H' argument .* Got strings"),
        (1.0 + 2.0j, [1.0, 0.0], ParameterError, "'z' argument .* Got complex numbers"),
        (1.0, np.array([1.0 + 1j, 0.0]), ParameterError, "'H' argument .* complex numbers"),
        (1.0, [[1.0, 0.0], [1.0]], ShapeError, "'H' argument .* ragged sequence"),
    ],
)
@pytest.mark.parametrize("cls", [RecursiveLeastSquares, BatchLeastSquares])
def test_strings_complex_and_ragged_inputs_are_clear_errors(cls, z, H, error, words):
    est = cls(2)
    with pytest.raises(error, match=words):
        est.update(z, H)
    with pytest.raises(error, match=words.replace("'z'", "'zs'").replace("'H'", "'Hs'")):
        est.batch_filter([z, z], [H, H])
    np.testing.assert_array_equal(est.x, np.zeros(2))


@pytest.mark.parametrize("lam", ["0.9", b"0.9", "1"])
def test_lam_as_a_string_is_refused(lam):
    with pytest.raises(ParameterError, match="'lam' parameter of RecursiveLeastSquares"):
        RecursiveLeastSquares(2, lam=lam)
