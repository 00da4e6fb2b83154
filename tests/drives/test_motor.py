"""The dq induction machine against the equivalent circuit and physical invariants."""

from __future__ import annotations

import control
import numpy as np
import pytest
from scipy import optimize

from rplik.drives import (
    currents_from_fluxes,
    electrical_power,
    equivalent_circuit,
    induction_motor,
    load_motor,
    magnetic_energy,
)

RATED_RECORDS = ["Imc112M04", "Imc132M04"]


def dq_steady_state(motor, slip):
    """Steady state of the nlsys itself: speed fixed at the slip; fluxes and load torque free.

    Solves ``sys.dynamics(x, u) = 0`` for the four fluxes and the load torque.
    """
    sys = induction_motor(motor)
    w_m = motor.synchronous_speed * (1.0 - slip)
    v = [motor.V_phase_peak, 0.0, motor.omega_s]

    def residual(z):
        x, u = np.r_[z[:4], w_m], np.r_[v, z[4]]
        return sys.dynamics(0.0, x, u)

    psi = motor.V_phase_peak / motor.omega_s  # the stator flux lags the voltage by ~90 deg
    z0 = [0.0, -psi, 0.0, -psi * motor.Lm / motor.Ls, 0.0]
    sol = optimize.root(residual, z0, method="lm", options={"xtol": 1e-14, "ftol": 1e-14})
    assert sol.success
    xeq, ueq = np.r_[sol.x[:4], w_m], np.r_[v, sol.x[4]]
    assert np.max(np.abs(sys.dynamics(0.0, xeq, ueq))) < 1e-8
    return xeq, ueq, sys.output(0.0, xeq, ueq)


@pytest.mark.parametrize("name", RATED_RECORDS)
def test_steady_state_matches_equivalent_circuit_at_rated_slip(name):
    motor = load_motor(name, temperature_C=95.0)
    s = motor.rated_slip
    ec = equivalent_circuit(motor, s)
    _, ueq, y = dq_steady_state(motor, s)
    torque, i_rms = y[1], np.hypot(y[2], y[3]) / np.sqrt(2.0)
    assert torque == pytest.approx(ec["T_e"], rel=1e-2)
    assert i_rms == pytest.approx(ec["I_s_rms"], rel=1e-2)
    # the load torque found by the solver balances the electromagnetic torque
    assert ueq[3] == pytest.approx(torque, rel=1e-9)
    # and in fact they are the same model: agreement to solver precision
    assert torque == pytest.approx(ec["T_e"], rel=1e-7)
    assert i_rms == pytest.approx(ec["I_s_rms"], rel=1e-7)


@pytest.mark.parametrize(
    ("name", "current_dev", "torque_dev"),
    [("Imc112M04", 0.02, 0.01), ("Imc132M04", 0.02, 0.01)],
)
def test_equivalent_circuit_against_catalogue_rated_values(name, current_dev, torque_dev):
    """At 95 degC the circuit reproduces the record's rated current and shaft torque.

    The circuit has no core-loss branch, so the current comes out 1.3-1.6 % low; the shaft
    torque is T_e minus friction and stray-load losses at rated speed.
    """
    motor = load_motor(name, temperature_C=95.0)
    ec = equivalent_circuit(motor, motor.rated_slip)
    rated = motor.rated
    shaft = ec["T_e"] - (rated.P_friction_W + rated.P_stray_W) / ec["omega_m"]
    assert abs(ec["I_s_rms"] / rated.I_A - 1) < current_dev
    assert abs(shaft / rated.T_Nm - 1) < torque_dev
    # with the 20 degC resistances the rated point is far off (the README's warning)
    cold = equivalent_circuit(load_motor(name), motor.rated_slip)
    assert cold["I_s_rms"] / rated.I_A - 1 > 0.15


def test_no_load_start_settles_at_synchronous_speed_and_conserves_energy():
    motor = load_motor("Imc112M04", temperature_C=95.0)
    sys = induction_motor(motor)
    t = np.linspace(0.0, 2.0, 40001)
    u = np.array([motor.V_phase_peak, 0.0, motor.omega_s, 0.0])[:, None] * np.ones(t.size)
    res = control.input_output_response(
        sys,
        t,
        u,
        np.zeros(5),
        solve_ivp_method="LSODA",
        solve_ivp_kwargs={"rtol": 1e-9, "atol": 1e-9},
    )
    w = res.states[4]
    assert w.max() > motor.synchronous_speed  # it overshoots, then settles
    assert abs(w[-1] - motor.synchronous_speed) < 1e-3 * motor.synchronous_speed
    # energy balance: input = copper losses + mechanical output (none) + stored energy change
    psi = res.states[:4].T
    i_s, i_r = currents_from_fluxes(motor, psi)
    p_in = electrical_power(u[:2].T, i_s)
    p_loss = 1.5 * (motor.Rs * np.sum(i_s**2, axis=1) + motor.Rr * np.sum(i_r**2, axis=1))
    stored = magnetic_energy(motor, psi) + 0.5 * motor.J * w**2
    e_in = np.trapezoid(p_in, t)
    e_loss = np.trapezoid(p_loss, t)
    d_stored = stored[-1] - stored[0]
    assert e_in > 0
    assert abs(e_in - e_loss - d_stored) < 1e-2 * e_in


def test_energy_balance_with_load_and_friction():
    motor = load_motor("Imc132M04", temperature_C=95.0)
    motor = type(motor)(**{**motor.__dict__, "B": 0.005})
    sys = induction_motor(motor)
    t = np.linspace(0.0, 1.0, 20001)
    load = 20.0 * (t > 0.5)
    u = np.vstack(
        [np.full(t.size, motor.V_phase_peak), 0 * t, np.full(t.size, motor.omega_s), load]
    )
    res = control.input_output_response(
        sys,
        t,
        u,
        np.zeros(5),
        solve_ivp_method="LSODA",
        solve_ivp_kwargs={"rtol": 1e-9, "atol": 1e-9},
    )
    psi, w = res.states[:4].T, res.states[4]
    i_s, i_r = currents_from_fluxes(motor, psi)
    p_in = electrical_power(u[:2].T, i_s)
    p_out = load * w + motor.B * w**2
    p_loss = 1.5 * (motor.Rs * np.sum(i_s**2, axis=1) + motor.Rr * np.sum(i_r**2, axis=1))
    stored = magnetic_energy(motor, psi) + 0.5 * motor.J * w**2
    residual = np.trapezoid(p_in - p_loss - p_out, t) - (stored[-1] - stored[0])
    assert abs(residual) < 1e-2 * np.trapezoid(p_in, t)


def test_torque_equals_air_gap_power_over_synchronous_speed(rng):
    """Property: at any slip, T_e = P_ag / w_sync (circuit) equals the dq steady state."""
    motor = load_motor("IM_10HP_400V_50Hz")
    for s in rng.uniform(-0.5, 1.0, 5):
        if abs(s) < 1e-3:
            continue
        ec = equivalent_circuit(motor, s)
        _, _, y = dq_steady_state(motor, s)
        assert y[1] == pytest.approx(ec["T_e"], rel=1e-6)


def test_signals_are_named():
    motor = load_motor("Imc112M04")
    sys = induction_motor(motor)
    assert sys.input_labels == ["v_sd", "v_sq", "w_frame", "tau_load"]
    assert sys.output_labels == ["omega_m", "T_e", "i_sd", "i_sq", "psi_rd", "psi_rq"]
    assert sys.state_labels == ["psi_sd", "psi_sq", "psi_rd", "psi_rq", "omega_m"]
    fixed = induction_motor(motor, mechanical=False)
    assert fixed.input_labels[-1] == "omega_m" and fixed.nstates == 4
