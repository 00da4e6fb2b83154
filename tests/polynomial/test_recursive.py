"""The recursive polynomial models: the estimators' protocol, their methods, their laws."""

from __future__ import annotations

import copy
import warnings

import numpy as np
import pytest
from scipy.signal import lfilter

from rplik.exceptions import NonFiniteError, ParameterError, ShapeError, StabilityWarning
from rplik.filters import FilterResult, make_estimator
from rplik.polynomial import (
    RECURSIVE_METHODS,
    PolynomialModel,
    RecursiveAR,
    RecursiveARMA,
    RecursiveARMAX,
    RecursiveARX,
    RecursiveBJ,
    RecursiveOE,
    arx,
    is_stable,
)
from rplik.polynomial.regressors import lagged_regressor
from tests.polynomial.systems import simulate

MODELS = [
    (RecursiveAR, {"na": 2}, "arx"),
    (RecursiveARX, {"na": 2, "nb": 2, "nk": 1}, "arx"),
    (RecursiveARMA, {"na": 2, "nc": 1}, "armax"),
    (RecursiveARMAX, {"na": 2, "nb": 2, "nc": 1, "nk": 1}, "armax"),
    (RecursiveOE, {"nb": 2, "nf": 2, "nk": 1}, "oe"),
    (RecursiveBJ, {"nb": 2, "nc": 1, "nd": 1, "nf": 2, "nk": 1}, "bj"),
]
IDS = [m[0].__name__ for m in MODELS]


def _data(cls, family, n, seed=0):
    r = simulate(family, seed, n)
    u = None if cls in (RecursiveAR, RecursiveARMA) else r.u
    return r.y, u


def _loop(model, y, u):
    preds = []
    for t in range(len(y)):
        preds.append(model.update(y[t], None if u is None else u[t]))
    return np.array(preds)


@pytest.mark.parametrize(("cls", "orders", "family"), MODELS, ids=IDS)
def test_update_loop_equals_batch_filter(cls, orders, family):
    y, u = _data(cls, family, 300)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", StabilityWarning)
        looped = cls(**orders, P0=10.0)
        preds = _loop(looped, y, u)
        batched = cls(**orders, P0=10.0)
        res = batched.batch_filter(y, u)
    assert isinstance(res, FilterResult)
    d = batched.orders.n_params
    assert res.x.shape == (300, d) and res.K.shape == (300, d, 1) and res.S.shape == (300, 1, 1)
    assert res.meta["parameter_names"] == batched.parameter_names
    if cls in (RecursiveAR, RecursiveARX):  # batch_filter runs the compiled run on the lagged rows
        np.testing.assert_allclose(batched.x, looped.x, rtol=1e-12, atol=1e-13)
        np.testing.assert_allclose(res.z_pred[:, 0], preds, rtol=1e-12, atol=1e-12)
    else:  # the very same step
        np.testing.assert_array_equal(batched.x, looped.x)
        np.testing.assert_allclose(res.z_pred[:, 0], preds, rtol=0, atol=1e-14)  # y - (y - ŷ)
        np.testing.assert_array_equal(batched.registers, looped.registers)
    assert batched.n_seen_ == looped.n_seen_ == 300
    assert batched.noise_variance_ == pytest.approx(looped.noise_variance_, rel=1e-10)
    assert (
        list(res.to_frame(param_names=batched.parameter_names).columns)[:d]
        == batched.parameter_names
    )
    # continuing a run: two halves equal one whole
    halves = cls(**orders, P0=10.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", StabilityWarning)
        halves.batch_filter(y[:150], None if u is None else u[:150])
        halves.batch_filter(y[150:], None if u is None else u[150:])
    np.testing.assert_allclose(halves.x, batched.x, rtol=1e-12, atol=1e-13)


@pytest.mark.parametrize(("cls", "orders", "family"), MODELS, ids=IDS)
def test_update_returns_the_prediction_before_the_sample_and_step_matches(cls, orders, family):
    y, u = _data(cls, family, 60)
    model = cls(**orders, P0=10.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", StabilityWarning)
        for t in range(59):
            ut = None if u is None else u[t]
            before = model.predict_output(ut)
            state = model.state()
            assert model.update(y[t], ut) == before == model.prediction_from(state, ut)
            assert model.y == pytest.approx(y[t] - before) and model.z == y[t]
        x, y_hat = model.step(y[59], None if u is None else u[59])
    np.testing.assert_array_equal(x, model.x)
    assert x is not model.x and isinstance(y_hat, float)


@pytest.mark.parametrize(("cls", "orders", "family"), MODELS, ids=IDS)
def test_fixed_parameters_predict_as_the_batch_model(cls, orders, family):
    """With adaptation off, the recursion is the model's one-step predictor from rest."""
    r = simulate(family, 1, 200)
    y, u = _data(cls, family, 200, seed=1)
    theta = r.theta
    if cls is RecursiveAR:
        theta = r.theta[:2]
    elif cls is RecursiveARMA:
        theta = r.theta[[0, 1, 4]]
    model = cls(**orders, x0=theta)
    model.enable_adaptation = False
    preds = _loop(model, y, u)
    np.testing.assert_array_equal(model.x, theta)
    batch = PolynomialModel(model.orders, theta).predict(y, u)
    np.testing.assert_allclose(preds, batch, rtol=1e-11, atol=1e-11)
    model.enable_adaptation = True
    model.update(y[0], None if u is None else u[0])
    assert not np.array_equal(model.x, theta)


@pytest.mark.parametrize(
    ("cls", "orders", "theta"),
    [
        (
            RecursiveBJ,
            {"nb": 2, "nc": 1, "nd": 2, "nf": 2, "nk": 1},
            [1, 0.5, 0.3, -0.8, 0.1, -1.5, 0.7],
        ),
        (
            RecursiveBJ,
            {"nb": 2, "nc": 2, "nd": 1, "nf": 1, "nk": 0},
            [1, 0.5, 0.3, 0.1, -0.8, -0.6],
        ),
        (RecursiveOE, {"nb": 2, "nf": 2, "nk": 2}, [1, 0.5, -1.5, 0.7]),
    ],
)
def test_rpem_regressor_is_the_gradient_of_the_prediction(cls, orders, theta):
    """ψ(t) of the law = ∂ŷ(t)/∂θ of the batch predictor, by central differences."""
    rng = np.random.default_rng(0)
    y, u = rng.normal(size=(2, 300))
    theta = np.array(theta, dtype=float)
    model = cls(**orders, x0=theta)
    model.enable_adaptation = False
    psis = []
    for t in range(300):
        model.update(y[t], u[t])
        psis.append(model.H.copy())
    o = model.orders
    J = np.empty((300, theta.size))
    for i in range(theta.size):
        step = np.zeros_like(theta)
        step[i] = 1e-6
        J[:, i] = (
            PolynomialModel(o, theta + step).predict(y, u)
            - PolynomialModel(o, theta - step).predict(y, u)
        ) / 2e-6
    np.testing.assert_allclose(np.array(psis), J, atol=1e-7)


@pytest.mark.parametrize("method", RECURSIVE_METHODS)
def test_every_method_is_the_filters_estimator_on_the_lagged_rows(method):
    """RecursiveARX(method=m) is make_estimator(m) run on the ARX regressor: reuse, not a copy."""
    r = simulate("arx", 2, 400)
    options = {"kf": {"Q": 1e-6}, "nlms": {"mu": 0.5}, "gradient": {"mu": 0.05},
               "window": {"window": 60}}.get(method)  # fmt: skip
    kw = {"lam": 0.99} if method in ("rls", "rls-sqrt", "rls-df") else {}
    model = RecursiveARX(2, 2, 1, method=method, options=options, **kw)
    res = model.batch_filter(r.y, r.u)
    est = make_estimator(method, 4, options=options, **kw)
    direct = est.batch_filter(r.y, lagged_regressor(model.orders, r.y, r.u))
    np.testing.assert_array_equal(res.x, direct.x)
    if method not in ("nlms", "gradient"):
        assert model.std_ is not None and np.all(np.isfinite(model.std_))
    else:
        assert model.covariance_ is None


def test_arx_with_an_exact_diffuse_start_is_batch_arx():
    """λ = 1 and P0 = "diffuse": after every sample the least-squares answer of the data so far."""
    r = simulate("arx", 3, 600)
    model = RecursiveARX(2, 2, 1, method="rls-sqrt", P0="diffuse")
    res = model.batch_filter(r.y, r.u, store_covariance=True)
    batch = arx(r.y, r.u, na=2, nb=2, nk=1, initial="zero")
    np.testing.assert_allclose(model.x, batch.parameters, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(model.P, batch.covariance / batch.noise_variance, rtol=1e-9)
    for k in (20, 100, 333):
        part = arx(r.y[: k + 1], r.u[: k + 1], na=2, nb=2, nk=1, initial="zero")
        np.testing.assert_allclose(res.x[k], part.parameters, rtol=1e-9, atol=1e-12)
    assert model.noise_variance_ == pytest.approx(batch.noise_variance, rel=0.02)
    looped = RecursiveARX(2, 2, 1, method="rls-sqrt", P0="diffuse")
    _loop(looped, r.y, r.u)
    np.testing.assert_allclose(looped.x, batch.parameters, rtol=1e-9, atol=1e-12)


def test_stability_projection_names_the_sample_and_keeps_F_stable():
    r = simulate("oe", 0, 400)
    model = RecursiveOE(2, 2, 1, P0=10.0)
    with pytest.warns(
        StabilityWarning,
        match=r"RecursiveOE \(OE\(nb=2, nf=2, nk=1\)\): the estimated F\(q\) became unstable at sample \d+",
    ):
        res = model.batch_filter(r.y, r.u)
    assert model.n_projections_ >= 1 and model.first_projection_ is not None
    assert all(is_stable(np.r_[1.0, row[2:]]) for row in res.x)
    update = RecursiveOE(2, 2, 1, P0=10.0)
    with pytest.warns(StabilityWarning, match=f"at sample {model.first_projection_};"):
        _loop(update, r.y, r.u)
    np.testing.assert_array_equal(update.x, model.x)


def test_forgetting_profile_rises_to_lam():
    r = simulate("oe", 1, 3000)
    model = RecursiveOE(2, 2, 1, lam_profile=(0.95, 0.99))
    lams = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", StabilityWarning)
        for t in range(1500):
            model.update(r.y[t], r.u[t])
            lams.append(model.estimator.lam)
    expected = [0.95]
    for _ in range(1499):
        expected.append(0.99 * expected[-1] + 0.01)
    np.testing.assert_allclose(lams[:1000], expected[:1000], rtol=1e-14)
    assert lams[-1] == 1.0 and model.lam == 1.0
    with pytest.raises(
        ParameterError, match="'lam_profile' parameter of RecursiveOE needs a forgetting method"
    ):
        RecursiveOE(2, 2, 1, method="kf", lam_profile=(0.95, 0.99))
    with pytest.raises(
        ParameterError, match="'lam_profile' parameter of RecursiveOE must be None or a pair"
    ):
        RecursiveOE(2, 2, 1, lam_profile=(1.5, 0.99))


def test_hyper_parameters_read_only_and_set_params_atomic():
    r = simulate("armax", 2, 200)
    model = RecursiveARMAX(2, 2, 1, 1, lam=0.99)
    model.batch_filter(r.y, r.u)
    x, reg, params = model.x.copy(), model.registers, model.get_params()
    with pytest.raises(AttributeError, match="set_params"):
        model.lam = 0.5
    with pytest.raises(ParameterError, match="'lam' parameter"):
        model.set_params(lam=1.5)
    with pytest.raises(ParameterError, match=r"'nc' parameter of PolynomialOrders\('armax'\)"):
        model.set_params(nc=0)
    assert model.get_params() == params
    np.testing.assert_array_equal(model.x, x)
    np.testing.assert_array_equal(model.registers, reg)
    model.set_params(lam=0.995)  # retunes, keeps the estimate
    np.testing.assert_array_equal(model.x, x)
    assert model.estimator.lam == 0.995
    model.set_params(na=1)  # a new structure starts over
    assert model.x.shape == (4,) and np.all(model.x == 0) and model.n_seen_ == 0
    clone = type(model)(**model.get_params())
    assert repr(clone) == repr(model) and "na=1" in repr(model)


def test_missing_samples_keep_theta_and_predict_through_the_gap():
    r = simulate("arx", 4, 300)
    model = RecursiveARX(2, 2, 1)
    model.batch_filter(r.y[:200], r.u[:200])
    x = model.x.copy()
    pred = model.update(None, r.u[200])
    np.testing.assert_array_equal(model.x, x)
    assert np.isnan(model.z) and model.y == 0.0
    assert model.predict_output(r.u[201]) == pytest.approx(
        -x[0] * pred - x[1] * r.y[199] + x[2] * r.u[200] + x[3] * r.u[199]
    )


def test_block_copies_and_reset():
    r = simulate("bj", 5, 100)
    model = RecursiveBJ(2, 1, 1, 2, 1, P0=1.0)
    twin = copy.deepcopy(model)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", StabilityWarning)
        model.batch_filter(r.y, r.u)
    np.testing.assert_array_equal(twin.x, np.zeros(6))  # the copy is independent
    model.reset()
    np.testing.assert_array_equal(model.x, np.zeros(6))
    assert np.all(model.registers == 0) and model.n_seen_ == 0 and model.n_projections_ == 0


@pytest.mark.parametrize(
    ("call", "error", "match"),
    [
        (
            lambda m: m.update("1.0", 0.0),
            ParameterError,
            r"'y' argument of RecursiveARX.update must be one real number",
        ),
        (
            lambda m: m.update(np.nan, 0.0),
            NonFiniteError,
            r"'y' argument of RecursiveARX.update must be finite",
        ),
        (lambda m: m.update(1.0, None), ParameterError, r"needs the input 'u'"),
        (lambda m: m.update(1.0, [1.0, 2.0]), ParameterError, r"'u' argument .* one real number"),
        (
            lambda m: m.batch_filter([1.0, np.inf], [0.0, 0.0]),
            NonFiniteError,
            r"'y' argument .* index \(1,\)",
        ),
        (lambda m: m.batch_filter([1.0, 2.0], [0.0]), ShapeError, r"same length"),
        (
            lambda m: m.set_params(method="qr"),
            ParameterError,
            r"'method' parameter of RecursiveARX must be one of",
        ),
        (
            lambda m: m.set_params(options=3),
            ParameterError,
            r"'options' parameter of RecursiveARX must be a dict",
        ),
        (
            lambda m: m.set_params(method="nlms", lam=0.9),
            ParameterError,
            r"does not use the 'lam' argument",
        ),
        (
            lambda m: m.set_params(dt=-1.0),
            ParameterError,
            r"'dt' parameter of RecursiveARX must be a positive float",
        ),
    ],
)
def test_bad_input_names_the_argument_and_leaves_the_state(call, error, match):
    r = simulate("arx", 6, 50)
    model = RecursiveARX(2, 2, 1)
    model.batch_filter(r.y, r.u)
    x, reg = model.x.copy(), model.registers
    with pytest.raises(error, match=match):
        call(model)
    np.testing.assert_array_equal(model.x, x)
    np.testing.assert_array_equal(model.registers, reg)


def test_a_time_series_model_refuses_an_input():
    with pytest.raises(ParameterError, match="RecursiveAR is a time-series model"):
        RecursiveAR(2).update(1.0, 0.5)


def test_to_model_and_transfer_function_carry_dt():
    r = simulate("arx", 7, 2000)
    model = RecursiveARX(2, 2, 1, dt=0.005)
    model.batch_filter(r.y, r.u)
    g = model.to_tf()
    assert g.dt == 0.005
    pm = model.to_model()
    assert pm.method == "recursive (rls)" and pm.n_samples == 2000
    np.testing.assert_allclose(pm.parameters, r.theta, atol=5 * pm.std.max())
    np.testing.assert_allclose(lfilter(pm.B, pm.A, r.u), pm.simulate(r.u), rtol=0, atol=1e-12)
