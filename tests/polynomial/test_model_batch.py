"""PolynomialModel against python-control and explicit formulas; batch ARX against numpy and statsmodels."""

from __future__ import annotations

import control
import numpy as np
import pytest
from scipy.signal import lfilter

from rplik.exceptions import ParameterError, StabilityWarning
from rplik.metrics import nrmse_fit
from rplik.polynomial import PolynomialModel, PolynomialOrders, ar, arx, polynomials_of
from tests.polynomial.systems import simulate


def _rows(y, u, na, nb, nk, start):
    """The ARX rows written out sample by sample (independent of lagged_regressor)."""
    rows = []
    for t in range(start, len(y)):
        row = [-(y[t - i] if t - i >= 0 else 0.0) for i in range(1, na + 1)]
        row += [u[t - nk - j] if t - nk - j >= 0 else 0.0 for j in range(nb)]
        rows.append(row)
    return np.array(rows)


def test_to_tf_simulates_as_python_control_does():
    o = PolynomialOrders("bj", nb=2, nc=1, nd=1, nf=2, nk=2)
    m = PolynomialModel(o, [1.0, 0.5, 0.3, -0.8, -1.5, 0.7], dt=0.01)
    u = np.random.default_rng(0).normal(size=300)
    g = m.to_tf()
    assert g.dt == 0.01 and g.input_labels == ["u"] and g.output_labels == ["y"]
    T = 0.01 * np.arange(300)
    sim = control.forced_response(g, T, u).outputs
    np.testing.assert_allclose(sim, m.simulate(u), rtol=0, atol=1e-10 * np.abs(sim).max())
    e = np.random.default_rng(1).normal(size=300)
    noise = control.forced_response(m.noise_tf(), T, e).outputs
    np.testing.assert_allclose(m.simulate(u, e) - m.simulate(u), noise, atol=1e-10)
    # the static gain B(1) / F(1)
    assert np.isclose(np.real(g(1.0)), 1.5 / (1.0 - 1.5 + 0.7))


def test_dt_true_is_an_unspecified_discrete_time():
    m = PolynomialModel(PolynomialOrders("arx", na=1, nb=1), [-0.5, 1.0])
    assert m.to_tf().dt is True
    with pytest.raises(ParameterError, match="no input"):
        PolynomialModel(PolynomialOrders("ar", na=1), [-0.5]).to_tf()


def test_one_step_prediction_of_arx_is_the_regressor_times_theta():
    r = simulate("arx", 0, 200)
    m = PolynomialModel(PolynomialOrders("arx", **r.orders), r.theta)
    expected = _rows(r.y, r.u, 2, 2, 1, 0) @ r.theta
    np.testing.assert_allclose(m.predict(r.y, r.u), expected, rtol=1e-12, atol=1e-12)
    # the true model's one-step errors are the noise itself
    np.testing.assert_allclose(m.prediction_errors(r.y, r.u), r.e, atol=1e-12)


def test_prediction_errors_of_bj_are_the_noise():
    r = simulate("bj", 1, 300)
    m = PolynomialModel(PolynomialOrders("bj", **r.orders), r.theta)
    np.testing.assert_allclose(m.prediction_errors(r.y, r.u), r.e, atol=1e-12)
    fit = m.fit(r.y, r.u, kind="prediction", start=100)
    assert fit == pytest.approx(nrmse_fit(r.y[100:], r.y[100:] - r.e[100:]))


def test_polynomials_carry_the_delay_as_leading_zeros():
    o = PolynomialOrders("armax", na=1, nb=2, nc=1, nk=3)
    p = polynomials_of(o, [0.1, 2.0, 3.0, 0.4])
    assert p["B"].tolist() == [0.0, 0.0, 0.0, 2.0, 3.0]
    assert p["C"].tolist() == [1.0, 0.4] and p["F"].tolist() == [1.0]


def test_arx_equals_least_squares_on_the_written_out_rows():
    r = simulate("arx", 2, 500)
    m = arx(r.y, r.u, na=2, nb=2, nk=1)
    Phi = _rows(r.y, r.u, 2, 2, 1, 2)
    expected = np.linalg.lstsq(Phi, r.y[2:], rcond=None)[0]
    np.testing.assert_allclose(m.parameters, expected, rtol=1e-10)
    zero = arx(r.y, r.u, na=2, nb=2, nk=1, initial="zero")
    Phi0 = _rows(r.y, r.u, 2, 2, 1, 0)
    np.testing.assert_allclose(
        zero.parameters, np.linalg.lstsq(Phi0, r.y, rcond=None)[0], rtol=1e-10
    )
    assert m.n_samples == 498 and zero.n_samples == 500


def test_arx_covariance_is_statsmodels_ols():
    sm = pytest.importorskip("statsmodels.api")
    r = simulate("arx", 3, 400)
    m = arx(r.y, r.u, na=2, nb=2, nk=1)
    ols = sm.OLS(r.y[2:], _rows(r.y, r.u, 2, 2, 1, 2)).fit()
    np.testing.assert_allclose(m.parameters, ols.params, rtol=1e-10)
    np.testing.assert_allclose(m.covariance, ols.cov_params(), rtol=1e-8)
    assert m.noise_variance == pytest.approx(ols.scale, rel=1e-10)
    assert m.aic == pytest.approx(398 * np.log(ols.ssr / 398) + 8)


def test_ar_recovers_a_time_series():
    y = lfilter([1.0], [1.0, -1.2, 0.5], np.random.default_rng(4).normal(size=20000))
    np.testing.assert_allclose(ar(y, na=2).parameters, [-1.2, 0.5], atol=0.02)


def test_orders_the_data_cannot_support():
    r = simulate("arx", 5, 20)
    with pytest.raises(
        ParameterError, match=r"ARX\(na=8, nb=8, nk=1\) have 16 coefficients .* the data hold 20"
    ):
        arx(r.y, r.u, na=8, nb=8)
    # a constant input cannot tell b1 from b2
    with pytest.raises(
        ParameterError, match=r"ARX\(na=1, nb=2, nk=1\) does not have full column rank .* nb=2"
    ):
        arx(r.y, np.ones(20), na=1, nb=2)


def test_an_unstable_estimated_denominator_is_named():
    rng = np.random.default_rng(6)
    u = rng.normal(size=400)
    y = lfilter([0.0, 1.0], [1.0, -1.05], u)  # an unstable system, identified honestly
    with pytest.warns(
        StabilityWarning, match=r"A\(q\) of ARX\(na=1, nb=1, nk=1\) is unstable .* na=1"
    ):
        m = arx(y, u, na=1, nb=1)
    assert m.fit(y, u, kind="prediction") > 99.0
    assert m.denominator_radius()["A"] == pytest.approx(1.05)
