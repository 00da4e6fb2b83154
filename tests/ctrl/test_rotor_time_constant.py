"""The rotor time constant regression and its python-control block."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from rplik.commissioning.heating import HeatingLoop, _guess, _steady
from rplik.ctrl import RotorTimeConstantRegressor, rotor_time_constant_block
from rplik.drives import FocTuning, load_motor
from rplik.filters import RecursiveLeastSquares


@pytest.mark.parametrize(("temperature", "torque"), [(20.0, 10.0), (95.0, 10.0), (60.0, -15.0)])
def test_the_regression_is_exact_in_any_detuned_steady_state(temperature, torque):
    """A drive whose Rr is the cold one runs a hot motor: its frame is off the rotor flux, and
    the regression still gives the hot motor's 1/Tr (it needs only Lsigma and LM)."""
    plant = load_motor("Imc112M04")
    model = plant.at_temperature(20.0)
    tuning = FocTuning()
    loop = HeatingLoop(plant, model, tuning)
    u = np.array([torque, 80.0, temperature, model.Rr])
    x = _steady(loop, u, _guess(model, tuning, torque, 80.0))
    y = loop.signals(0.0, x, u)[0]
    reg = RotorTimeConstantRegressor(model)
    z, H = reg(np.array([y[0], y[1], y[2], y[3], y[4], 80.0]))
    hot = plant.at_temperature(temperature)
    assert float(z[0] / H[0, 0]) == pytest.approx(hot.Rr / hot.Lr, rel=1e-9)


def test_the_regression_ignores_the_leakage_split():
    m = load_motor("Imc132M04")
    other = dataclasses.replace(m, Lls=m.Lls * 1.3, Llr=m.Llr * 0.7)
    a, b = RotorTimeConstantRegressor(m), RotorTimeConstantRegressor(other)
    assert (a.Lsigma, a.LM) != (b.Lsigma, b.LM)  # a different machine, not only a new split
    from rplik.commissioning import inverse_gamma, t_circuit

    g = inverse_gamma(m)
    tc = t_circuit(g["Ls"], g["Lsigma"], g["Rr_referred"], 0.5)
    c = RotorTimeConstantRegressor(dataclasses.replace(m, **tc))
    assert c.Lsigma == pytest.approx(a.Lsigma, rel=1e-12)
    assert c.LM == pytest.approx(a.LM, rel=1e-12)


def test_the_block_steps_as_the_rls_offline(rng):
    m = load_motor("Imc112M04")
    blk = rotor_time_constant_block(m, 0.01, lam=0.95)
    reg = RotorTimeConstantRegressor(m)
    us = np.column_stack(
        [
            rng.normal(0, 5, 50),
            rng.uniform(200, 300, 50),
            rng.uniform(5, 7, 50),
            rng.uniform(3, 9, 50),
            rng.uniform(160, 170, 50),
            np.full(50, 80.0),
        ]
    )
    x = blk.x0.copy()
    thetas = []
    for u in us:
        x = blk.dynamics(0.0, x, u)
        thetas.append(x[0])
    rls = RecursiveLeastSquares(1, 1, lam=0.95, P0=10.0, x0=[m.Rr / m.Lr], max_trace=1e4)
    zs, hs = zip(*(reg(u) for u in us), strict=True)
    res = rls.batch_filter(np.vstack(zs), np.stack(hs))
    np.testing.assert_allclose(thetas, res.x[:, 0], rtol=1e-12)
