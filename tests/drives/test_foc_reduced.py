"""Field-oriented drive: orientation, current loop, and the reduced linear model against it."""

from __future__ import annotations

import control
import numpy as np
import pytest

from rplik.drives import (
    FocTuning,
    foc_drive,
    foc_initial_state,
    load_motor,
    reduced_speed_drive,
    reduced_torque_drive,
)
from rplik.exceptions import ParameterError

MOTOR = load_motor("Imc112M04", temperature_C=95.0)
IVP = {"rtol": 1e-9, "atol": 1e-10}


def test_initial_state_is_an_equilibrium():
    for mode in ("torque", "speed"):
        drv = foc_drive(MOTOR, mode=mode)
        x0 = foc_initial_state(drv, MOTOR, omega_m=80.0, T_e=12.0)
        u = [80.0 if mode == "speed" else 12.0, 12.0]
        assert np.max(np.abs(drv.dynamics(0.0, x0, u))) < 1e-9
        y = drv.output(0.0, x0, u)
        assert y[1] == pytest.approx(12.0, rel=1e-12)


@pytest.mark.parametrize("step", [2.0, -3.0])
def test_torque_step_follows_first_order_lag_and_keeps_orientation(step):
    tuning = FocTuning()
    drv = foc_drive(MOTOR, tuning, mode="torque", mechanical=False)
    red = reduced_torque_drive(MOTOR, tuning)
    t0, w = 10.0, 60.0
    x0 = foc_initial_state(drv, MOTOR, tuning, omega_m=w, T_e=t0)
    t = np.linspace(0.0, 0.02, 2001)
    u = np.vstack([np.full(t.size, t0 + step), np.full(t.size, w)])
    res = control.input_output_response(
        drv, t, u, x0, solve_ivp_method="LSODA", solve_ivp_kwargs=IVP
    )
    lin = control.input_output_response(red, t, u[0] - t0, [0.0])
    te = res.outputs[1]
    assert np.max(np.abs(te - t0 - lin.outputs[0])) < 5e-3 * abs(step)  # measured 0.12 %
    assert np.max(np.abs(res.outputs[5])) < 1e-6  # psi_rq stays zero: field oriented


def test_reduced_speed_model_matches_nonlinear_drive_for_small_steps():
    tuning = FocTuning()
    drv = foc_drive(MOTOR, tuning, mode="speed")
    red = reduced_speed_drive(MOTOR, tuning)
    w0, load = 100.0, 10.0
    x0 = foc_initial_state(drv, MOTOR, tuning, omega_m=w0, T_e=load)
    t = np.linspace(0.0, 0.5, 5001)
    d_ref = 2.0 * (t > 0.01)
    d_load = 1.0 * (t > 0.25)
    u = np.vstack([w0 + d_ref, load + d_load])
    res = control.input_output_response(
        drv, t, u, x0, solve_ivp_method="LSODA", solve_ivp_kwargs=IVP
    )
    lin = control.input_output_response(red, t, np.vstack([d_ref, d_load]), np.zeros(3))
    dw = res.outputs[0] - w0
    assert np.max(np.abs(dw - lin.outputs[0])) < 0.01 * np.max(np.abs(dw))
    dt_e = res.outputs[1] - load
    assert np.max(np.abs(dt_e - lin.outputs[1])) < 0.03 * np.max(np.abs(dt_e))
    assert dw[-1] == pytest.approx(2.0, abs=0.05)  # integral action rejects the load step


def test_reduced_models_are_named_state_space():
    red = reduced_torque_drive(MOTOR, mechanical=True)
    assert isinstance(red, control.StateSpace)
    assert red.input_labels == ["T_ref", "tau_load"]
    assert red.output_labels == ["omega_m", "T_e", "i_sq"]
    assert reduced_speed_drive(MOTOR).state_labels == ["T_e", "omega_m", "xi_w"]
    assert np.all(np.real(reduced_speed_drive(MOTOR).poles()) < 0)


def test_bad_mode_and_tuning_are_refused():
    from rplik.exceptions import ParameterError

    with pytest.raises(ParameterError, match="'mode'"):
        foc_drive(MOTOR, mode="position")
    with pytest.raises(ParameterError, match="current_bandwidth"):
        FocTuning(current_bandwidth=-1.0)


def _speed_step(tuning, w_ref=150.0, duration=0.8):  # type: ignore[no-untyped-def]
    drv = foc_drive(MOTOR, tuning, mode="speed")
    x0 = foc_initial_state(drv, MOTOR, tuning)
    t = np.linspace(0.0, duration, 8001)
    u = np.vstack([np.full(t.size, w_ref), np.zeros(t.size)])
    res = control.input_output_response(
        drv, t, u, x0, solve_ivp_method="LSODA", solve_ivp_kwargs={"rtol": 1e-8, "atol": 1e-9}
    )
    y = {name: np.asarray(res.outputs[k]) for k, name in enumerate(drv.output_labels)}
    return y, np.hypot(y["i_sd"], y["i_sq"]), np.hypot(y["v_sd"], y["v_sq"])


@pytest.mark.slow
def test_current_limit_holds_and_back_calculation_prevents_windup():
    """0 -> 150 rad/s with |i_s| <= 8 A (the magnetising current is 6.3 A): the speed PI
    saturates for most of the run-up. Measured: overshoot 0.97 rad/s with anti-windup,
    71 rad/s without; 20.8 rad/s with no limit (the PI's own zero)."""
    with_aw, i_aw, _ = _speed_step(FocTuning(i_max=8.0))
    without, i_no, _ = _speed_step(FocTuning(i_max=8.0, anti_windup=False))
    for i in (i_aw, i_no):
        assert np.max(i) <= 8.0 * (1.0 + 1e-3)
    assert np.max(with_aw["omega_m"]) - 150.0 < 2.0
    assert np.max(without["omega_m"]) - 150.0 > 30.0
    assert with_aw["omega_m"][-1] == pytest.approx(150.0, abs=0.05)
    # T_cmd reports the limited torque: k_t sqrt(i_max^2 - i_d^2) while saturated
    gains = FocTuning().gains(MOTOR)
    i_d = gains["psi_ref"] / MOTOR.Lm
    assert np.max(with_aw["T_cmd"]) == pytest.approx(
        gains["k_t"] * np.sqrt(64.0 - i_d**2), rel=1e-3
    )


@pytest.mark.slow
def test_voltage_limit_holds():
    _, _, v_free = _speed_step(FocTuning())
    limited, _, v_lim = _speed_step(FocTuning(v_max=400.0))
    assert np.max(v_free) > 700.0  # the run-up asks for 777 V without a limit
    assert np.max(v_lim) <= 400.0 * (1.0 + 1e-12)
    assert limited["omega_m"][-1] == pytest.approx(150.0, abs=0.05)


def test_limits_that_never_bind_change_nothing():
    free, _, _ = _speed_step(FocTuning(), duration=0.2)
    loose, _, _ = _speed_step(FocTuning(i_max=1e4, v_max=1e6), duration=0.2)
    for name, value in free.items():
        np.testing.assert_allclose(loose[name], value, rtol=1e-9, atol=1e-9, err_msg=name)


def test_bad_limits_are_refused():
    with pytest.raises(ParameterError, match="magnetising current"):
        foc_drive(MOTOR, FocTuning(i_max=5.0))
    with pytest.raises(ParameterError, match="'v_max'"):
        FocTuning(v_max=-1.0)
    with pytest.raises(ParameterError, match="'anti_windup'"):
        FocTuning(anti_windup="yes")  # type: ignore[arg-type]


def test_params_change_the_drive_like_rebuilding_it():
    """The dq machine reads 'motor' and the FOC controller 'motor' and 'tuning' from params."""
    slow = FocTuning(current_bandwidth=2 * np.pi * 100.0)
    hot = MOTOR.at_temperature(150.0)
    drv = foc_drive(MOTOR, mode="torque", mechanical=False)
    x0 = foc_initial_state(drv, MOTOR, omega_m=60.0, T_e=5.0)
    x = x0 + 0.01 * np.arange(x0.size)  # off the equilibrium, so every state matters
    u = [8.0, 60.0]
    for prm, rebuilt in [
        ({"tuning": slow}, foc_drive(MOTOR, slow, mode="torque", mechanical=False)),
        ({"motor": hot}, foc_drive(hot, mode="torque", mechanical=False)),
    ]:
        np.testing.assert_array_equal(
            drv.dynamics(0.0, x, u, params=prm), rebuilt.dynamics(0.0, x, u)
        )
        np.testing.assert_array_equal(drv.output(0.0, x, u, params=prm), rebuilt.output(0.0, x, u))
        assert not np.allclose(drv.dynamics(0.0, x, u, params=prm), drv.dynamics(0.0, x, u))
    with pytest.raises(ParameterError, match="'tuning'"):
        drv.dynamics(0.0, x, u, params={"tuning": "fast"})
