"""Online rotor resistance inside field orientation while the motor heats."""

from __future__ import annotations

import numpy as np
import pytest

from rplik.commissioning import HeatingLoop, heating_scenario, identify_motor
from rplik.drives import FocTuning, load_motor
from rplik.exceptions import ParameterError


def test_the_hand_wired_loop_is_control_interconnect(rng):
    m = load_motor("Imc112M04")
    loop = HeatingLoop(m, m.at_temperature(20.0), FocTuning())
    ic = loop.interconnected()
    for _ in range(5):
        x = rng.normal(size=loop.nstates)
        x[4] = abs(x[4]) + 0.5  # the flux estimate
        u = np.array([rng.uniform(-20, 20), rng.uniform(0, 150), rng.uniform(20, 95), 1.1])
        np.testing.assert_array_equal(loop.dynamics(0.0, x, u), ic.dynamics(0.0, x, u))
        np.testing.assert_array_equal(loop.signals(0.0, x, u)[0], ic.output(0.0, x, u))


def test_a_short_slow_heating_is_tracked_and_the_torque_kept():
    res = heating_scenario(duration_s=3.0, T_end_C=40.0)
    s = res.summary()
    assert s["Rr_rise"] == pytest.approx(0.08, rel=1e-9)  # 20 -> 40 degC, aluminium
    assert s["Rr_error_max"] < 0.02
    assert abs(s["torque_error_tracked_end"]) < 0.005
    assert abs(s["torque_error_cold_end"]) > 4 * abs(s["torque_error_tracked_end"])
    frame = res.to_frame()
    assert list(frame.columns)[:3] == ["temperature_C", "Rr_true_ohm", "Rr_tracked_ohm"]


def test_the_commissioned_model_drives_the_heating(imc112):
    """The parameters from the commissioning logs in the controller: the same tracking."""
    model = identify_motor(imc112.logs(seed=2)).to_params()
    s = heating_scenario(model=model, duration_s=2.0, T_end_C=30.0).summary()
    assert s["Rr_error_max"] < 0.02


def test_a_motor_without_temperature_data_is_refused():
    with pytest.raises(ParameterError, match="temperature"):
        heating_scenario("IM_5HP_400V_50Hz", duration_s=0.1)


@pytest.mark.slow
@pytest.mark.parametrize("torque", [0.5, 1.0])
def test_twenty_to_ninety_five_degrees_tracked_within_two_percent(torque):
    s = heating_scenario(duration_s=20.0, torque=torque).summary()
    assert s["Rr_rise"] == pytest.approx(0.30, rel=1e-9)
    assert s["Rr_error_max"] < 0.02
    assert abs(s["torque_error_tracked_end"]) < 0.01
    assert abs(s["torque_error_cold_end"]) > 0.05


def test_the_cold_torque_error_is_the_detuning_closed_form():
    """With k = Rr_hat / Rr and tan θ = i_q* / i_d* the commands, indirect field orientation
    makes T / T* = k (1 + tan²θ) / (1 + k² tan²θ) in steady state."""
    res = heating_scenario(duration_s=2.0, T_end_C=60.0)
    m = load_motor("Imc112M04")
    g = FocTuning().gains(m)
    i_d = g["psi_ref"] / m.Lm
    i_q = res.T_ref[-1] / g["k_t"]
    tan2 = (i_q / i_d) ** 2
    k = res.Rr_true[0] / res.Rr_true[-1]
    closed = k * (1 + tan2) / (1 + k * k * tan2)
    # the run's end lags the steady state by the rotor time constant's worth of the ramp
    assert res.T_cold[-1] / res.T_ref[-1] == pytest.approx(closed, abs=3e-3)
