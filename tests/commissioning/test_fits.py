"""The fits against closed forms and an independent least-squares solver."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import curve_fit

from rplik.commissioning.fits import (
    exponential_fit,
    linear_fit,
    phasor,
    rotation_frequency,
    sequence_phasor,
    slope,
)
from rplik.exceptions import ParameterError


def test_linear_fit_equals_lstsq_with_the_textbook_covariance(rng):
    H = rng.normal(size=(500, 3))
    z = H @ [1.0, -2.0, 0.5] + 0.1 * rng.normal(size=500)
    fit = linear_fit(z, H)
    x, res, *_ = np.linalg.lstsq(H, z, rcond=None)
    np.testing.assert_allclose(fit.x, x, rtol=1e-12)
    sigma2 = float(res[0]) / (500 - 3)
    assert fit.sigma2 == pytest.approx(sigma2, rel=1e-12)
    np.testing.assert_allclose(fit.cov, sigma2 * np.linalg.inv(H.T @ H), rtol=1e-10)
    with pytest.raises(ParameterError, match="more measured values"):
        linear_fit(z[:3], H[:3])


def test_phasors_of_known_signals():
    t = np.arange(4000) * 2e-4
    w = 2 * math.pi * 25.0
    X, _, _ = phasor(t, 3.0 * np.cos(w * t + 0.7) + 0.2, w)
    assert abs(X - 3.0 * np.exp(0.7j)) < 1e-12
    s = 5.0 * np.exp(1j * (w * t - 0.3)) + 0.4 * np.exp(-1j * (w * t + 1.1))
    P, N, _, _ = sequence_phasor(t, s.real, s.imag, w)
    assert abs(P - 5.0 * np.exp(-0.3j)) < 1e-12
    assert abs(N - 0.4 * np.exp(-1.1j)) < 1e-12


def test_phasor_std_is_the_scatter_over_noise_draws(rng):
    """The covariance the impedances are weighted by predicts the spread of the estimates."""
    t = np.arange(2000) * 2e-4
    w = 2 * math.pi * 12.5
    draws, stds = [], []
    for _ in range(300):
        X, cov, _ = phasor(t, 2.0 * np.sin(w * t) + 0.05 * rng.normal(size=t.size), w)
        draws.append([X.real, X.imag])
        stds.append(np.sqrt(np.diag(cov)))
    spread = np.std(draws, axis=0)
    np.testing.assert_allclose(spread, np.mean(stds, axis=0), rtol=0.15)


def test_rotation_frequency_and_slope():
    t = np.arange(3000) * 2e-4
    w, _ = rotation_frequency(t, np.cos(377.0 * t), np.sin(377.0 * t))
    assert w == pytest.approx(377.0, rel=1e-12)
    step = 2 * math.pi / 8192
    a, _ = slope(t, np.floor(150.0 * t / step) * step)
    assert a == pytest.approx(150.0, rel=1e-6)


def test_exponential_fit_against_curve_fit(rng):
    """Variable projection finds what a general nonlinear least squares finds."""
    t = np.linspace(0.0, 3.0, 3001)
    i = np.where(t < 1.5, 2.0, 4.0)
    windows = [(0.0, 1.49), (1.5, 3.0)]
    t = t[(t <= 1.49) | (t >= 1.5)]
    i = np.where(t < 1.5, 2.0, 4.0)
    tail = np.where(t < 1.5, 0.8 * np.exp(-t / 0.35), 1.1 * np.exp(-(t - 1.5) / 0.35))
    y = 0.9 * i + tail + 1e-3 * rng.normal(size=t.size)
    fit = exponential_fit(t, y, i[:, None], windows)

    def model(tt, r, c1, c2, tau):
        first = tt < 1.5
        return r * np.where(first, 2.0, 4.0) + np.where(
            first, c1 * np.exp(-tt / tau), c2 * np.exp(-(tt - 1.5) / tau)
        )

    p, cov = curve_fit(model, t, y, p0=[1.0, 1.0, 1.0, 0.3])
    np.testing.assert_allclose([fit.theta[0], *fit.amplitudes, fit.tau], p, rtol=1e-7)
    np.testing.assert_allclose(fit.std, np.sqrt(np.diag(cov)), rtol=1e-3)
