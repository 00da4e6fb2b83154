"""Savitzky-Golay by FFT convolution: against scipy's direct filter and against exact fits.

``savgol_derivatives`` computes what ``scipy.signal.savgol_filter(..., mode="interp")``
computes, by another route (its own least-squares coefficients on a scaled window, one FFT
convolution per derivative, the end windows' polynomials evaluated directly). Three
independent checks: scipy's numbers, to the accuracy scipy's own coefficients have (its
unscaled fit loses about 1e-11 of the largest coefficient at a 501-sample window, see the
exact-coefficient test); exact rational coefficients; and a polynomial of the filter's degree,
which every Savitzky-Golay filter reproduces exactly, derivatives included, ends included.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.signal import savgol_coeffs, savgol_filter

from rplik.preprocess import savgol_derivatives


@pytest.mark.parametrize(
    ("n", "window", "polyorder", "columns"),
    [(20001, 501, 3, 3), (2000, 51, 4, 1), (50, 11, 3, 2), (13, 13, 2, 1), (101, 5, 2, 1)],
)
def test_the_numbers_of_scipys_savgol_filter(n, window, polyorder, columns):
    rng = np.random.default_rng(n)
    dt = 1e-3
    t = np.arange(n) * dt
    q = np.sin(3.0 * t)[:, None] * np.arange(1, columns + 1) + 0.01 * rng.normal(size=(n, columns))
    if columns == 1:
        q = q[:, 0]
    ours = savgol_derivatives(q, dt, window, polyorder)
    for d in range(3):
        ref = savgol_filter(q, window, polyorder, deriv=d, delta=dt, axis=0, mode="interp")
        assert ours[d].shape == ref.shape
        np.testing.assert_allclose(ours[d], ref, rtol=0, atol=1e-10 * np.max(np.abs(ref)))


def _exact_smoothing_coefficients(window: int, polyorder: int) -> np.ndarray:
    """The weights of the centre value of the least-squares polynomial, in exact arithmetic."""
    half = window // 2
    ks = range(-half, half + 1)
    size = polyorder + 1
    gram = [[sum(Fraction(k) ** (i + j) for k in ks) for j in range(size)] for i in range(size)]
    aug = [row + [Fraction(int(i == j)) for j in range(size)] for i, row in enumerate(gram)]
    for c in range(size):  # Gauss-Jordan on the (exact, positive definite) Gram matrix
        aug[c] = [v / aug[c][c] for v in aug[c]]
        for r in range(size):
            if r != c:
                aug[r] = [a - aug[r][c] * b for a, b in zip(aug[r], aug[c], strict=True)]
    first_row = aug[0][size:]
    return np.array([float(sum(first_row[j] * Fraction(k) ** j for j in range(size))) for k in ks])


def test_the_weights_are_the_exact_least_squares_weights():
    window, polyorder = 501, 3
    exact = _exact_smoothing_coefficients(window, polyorder)
    impulse = np.zeros(3 * window)
    impulse[window + window // 2] = 1.0  # the filter's response at the centre: its weights
    smoothed = savgol_derivatives(impulse, 1.0, window, polyorder)[0]
    weights = smoothed[window : 2 * window][::-1]
    assert np.max(np.abs(weights - exact)) < 1e-15 * window
    # scipy's own weights are further from the exact ones: the reason for the tolerance above
    assert np.max(np.abs(savgol_coeffs(window, polyorder, use="dot") - exact)) > 1e-15


@settings(max_examples=60, deadline=None)
@given(
    coef=st.lists(st.floats(-5, 5), min_size=4, max_size=4),
    half=st.integers(2, 60),
    extra=st.integers(0, 200),
    dt=st.floats(1e-4, 1e-1),
)
def test_a_cubic_is_reproduced_exactly_with_its_derivatives(coef, half, extra, dt):
    window = 2 * half + 1
    n = window + extra
    t = np.arange(n) * dt
    c0, c1, c2, c3 = coef
    q = c0 + c1 * t + c2 * t**2 + c3 * t**3
    qd = c1 + 2 * c2 * t + 3 * c3 * t**2
    qdd = 2 * c2 + 6 * c3 * t
    got = savgol_derivatives(q, dt, window, polyorder=3)
    scale = max(1.0, *(abs(c) for c in coef)) * max(1.0, t[-1]) ** 3
    for value, truth, order in ((got[0], q, 0), (got[1], qd, 1), (got[2], qdd, 2)):
        # rounding of the data amplified by the derivative's 1 / (half dt)^order
        tol = 1e-11 * scale * math.factorial(order) / (half * dt) ** order * window
        np.testing.assert_allclose(value, truth, rtol=0, atol=tol)
