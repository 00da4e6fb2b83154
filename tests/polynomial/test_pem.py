"""Batch ARMA, ARMAX, OE and BJ by prediction-error minimisation: exact on noise-free data,
the analytic Jacobian against finite differences, ARMAX against statsmodels' SARIMAX (ML)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.signal import lfilter

from rplik.exceptions import ParameterError, StabilityWarning
from rplik.polynomial import PolynomialOrders, arma, armax, bj, estimate, oe
from rplik.polynomial.pem import _errors, error_jacobian, prediction_error_fit
from rplik.polynomial.regressors import lagged_regressor
from tests.polynomial.systems import TRUE, simulate


@pytest.mark.parametrize("family", ["oe", "bj"])
def test_noise_free_data_give_the_true_system(family):
    r = simulate(family, 0, 600, sigma=0.0)
    if family == "bj":  # no noise: the noise model is not identifiable, so fit OE's part only
        m = oe(r.y, r.u, nb=2, nf=2, nk=1)
        np.testing.assert_allclose(m.parameters, r.theta[[0, 1, 4, 5]], atol=1e-9)
    else:
        m = estimate(family, r.y, r.u, **r.orders)
        np.testing.assert_allclose(m.parameters, r.theta, atol=1e-9)


@pytest.mark.parametrize("family", ["armax", "oe", "bj"])
def test_noisy_data_give_estimates_within_their_uncertainty(family):
    r = simulate(family, 1, 3000)
    m = estimate(family, r.y, r.u, **r.orders)
    z = (m.parameters - r.theta) / m.std
    assert np.all(np.abs(z) < 4.0), z
    assert m.noise_variance == pytest.approx(0.04, rel=0.1)


def test_arma_time_series():
    y = lfilter([1.0, 0.5], [1.0, -0.8], 0.3 * np.random.default_rng(2).normal(size=5000))
    m = arma(y, na=1, nc=1)
    np.testing.assert_allclose(m.parameters, [-0.8, 0.5], atol=4 * m.std.max())


@pytest.mark.parametrize(
    ("family", "orders", "theta"),
    [
        ("armax", {"na": 2, "nb": 2, "nc": 2, "nk": 0}, [-1.2, 0.5, 1.0, 0.3, 0.4, 0.1]),
        (
            "bj",
            {"nb": 2, "nc": 1, "nd": 2, "nf": 2, "nk": 1},
            [1.0, 0.5, 0.3, -0.8, 0.1, -1.5, 0.7],
        ),
    ],
)
def test_analytic_jacobian_matches_finite_differences(family, orders, theta):
    rng = np.random.default_rng(3)
    y, u = rng.normal(size=(2, 200))
    o = PolynomialOrders(family, **orders)
    theta = np.array(theta)
    J = error_jacobian(o, theta, y, u)
    for i in range(theta.size):
        step = np.zeros_like(theta)
        step[i] = 1e-6
        num = (_errors(o, theta + step, y, u)[0] - _errors(o, theta - step, y, u)[0]) / 2e-6
        np.testing.assert_allclose(J[:, i], num, atol=1e-7)
    # past the start, the cost's errors are the model's prediction errors up to a transient
    from rplik.polynomial.model import PolynomialModel

    eps = PolynomialModel(o, theta).prediction_errors(y, u)
    np.testing.assert_allclose(_errors(o, theta, y, u)[0][150:], eps[150:], atol=1e-6)


@pytest.mark.slow
def test_armax_agrees_with_statsmodels_sarimax():
    """ARMAX = SARIMAX with the lagged y and u as regressors and an MA(nc) error (exact ML)."""
    SARIMAX = pytest.importorskip("statsmodels.tsa.statespace.sarimax").SARIMAX
    r = simulate("armax", 3, 2000)
    m = armax(r.y, r.u, **r.orders)
    X = lagged_regressor(PolynomialOrders("arx", na=2, nb=2, nk=1), r.y, r.u)[2:]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = SARIMAX(r.y[2:], exog=X, order=(0, 0, 1), trend="n").fit(disp=False)
    # the two estimators differ only in how the first samples enter (conditional vs exact)
    assert np.all(np.abs(res.params[:5] - m.parameters) < 0.1 * m.std), (res.params, m.parameters)
    assert res.params[5] == pytest.approx(m.noise_variance, rel=0.01)


def test_an_unstable_final_denominator_is_projected_and_named():
    """Started at the mirror image of F (roots 1/conj(r), unstable), the stabilised predictor
    sees the true system: the search stays there, and the result is projected back."""
    r = simulate("oe", 4, 500, sigma=0.0)
    o = PolynomialOrders("oe", nb=2, nf=2, nk=1)
    mirror = np.real(np.poly(1.0 / np.conj(np.roots([1.0, -1.5, 0.7]))))
    start = np.r_[r.theta[:2] / 0.7, mirror[1:]]
    with pytest.warns(StabilityWarning, match=r"F\(q\) of OE\(nb=2, nf=2, nk=1\) was unstable"):
        m = prediction_error_fit(o, r.y, r.u, initial_parameters=start)
    assert m.meta["projected"] == ["F(q)"]
    np.testing.assert_allclose(m.F, [1.0, -1.5, 0.7], atol=1e-9)  # reflected back: the truth


def test_orders_the_data_cannot_support():
    r = simulate("bj", 5, 8)
    with pytest.raises(
        ParameterError,
        match=r"BJ\(nb=2, nc=1, nd=1, nf=2, nk=1\) have 6 coefficients .* the data hold 8",
    ):
        bj(r.y, r.u, **TRUE["bj"]["orders"])
    with pytest.raises(ParameterError, match="need the input 'u'"):
        armax(r.y, None, na=1, nb=1, nc=1)
