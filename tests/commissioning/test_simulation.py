"""The simulated tests against the physics they must obey (closed forms, the circuit)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from rplik.commissioning import (
    LOG_COLUMNS,
    DcInjection,
    DriveSensors,
    NoLoad,
    SpeedSteps,
    check_log,
    clarke,
    inverse_gamma,
    motor_under_test,
    run_test,
)
from rplik.commissioning.electrical import stator_resistance
from rplik.commissioning.simulation import standstill_system
from rplik.datasets import load_encoder_log, save_encoder_log
from rplik.drives import equivalent_circuit, induction_motor, list_motors, load_motor
from tests.commissioning.conftest import simulated

#: Sensors that measure the true signals (no noise; steps far below anything that matters).
QUIET = DriveSensors(
    current_noise_lsb=0.0, dc_link_noise=0.0, adc_bits=44, pwm_bits=44, counts_per_rev=2**44
)


def quiet_logs(name: str) -> dict:
    sim = simulated(name)
    return dataclasses.replace(sim, sensors=QUIET).logs(seed=0)


@pytest.mark.parametrize("name", ["Imc112M04", "IM_200HP_400V_50Hz"])
def test_the_standstill_model_is_the_nlsys_at_rest(name, rng):
    m = load_motor(name)
    ss = standstill_system(m)
    nl = induction_motor(m, mechanical=False)
    for _ in range(5):
        x, v = rng.normal(size=4), rng.normal(size=2) * 10.0
        exact = nl.dynamics(0.0, x, np.r_[v, 0.0, 0.0])
        np.testing.assert_allclose(ss.A @ x + ss.B @ v, exact, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(ss.C @ x, nl.output(0.0, x, np.zeros(4))[2:4], rtol=1e-12)


def test_the_dc_relaxation_is_the_rotor_time_constant():
    """v = Rs i + R'r ΔI e^{-t/Tr}: the fit's Rs is the record's, its time constant the rotor's
    (to 1 %: the regulator's current approaches its level with a small slow tail of its own,
    so the rotor flux is not driven by a perfect step; Rs takes the measured current)."""
    m = motor_under_test("Imc112M04")
    log = check_log(quiet_logs("Imc112M04")["dc_injection"])
    rs = stator_resistance(log)
    assert rs.Rs == pytest.approx(m.Rs, rel=2e-6)
    assert rs.tau == pytest.approx(inverse_gamma(m)["Tr"], rel=0.01)
    assert np.all(log.signals["qm1_rad"] == 0.0)  # one axis only: no torque, the rotor rests


@pytest.mark.parametrize("name", ["IM_5HP_460V_60Hz", "IM_150HP_400V_50Hz", "Imc132M04"])
def test_no_load_is_the_circuits_steady_state(name):
    """Current and speed of the simulated no-load run against the equivalent circuit at the
    slip where its torque meets the friction (solved here independently)."""
    m = motor_under_test(name)
    log = run_test(NoLoad(), m, sensors=QUIET, seed=0)
    w_sync = m.synchronous_speed
    s = brentq(
        lambda s: equivalent_circuit(m, s)["T_e"] - m.B * w_sync * (1 - s),
        1e-9,
        0.05,
        xtol=1e-16,
        rtol=1e-15,
    )
    ec = equivalent_circuit(m, s)
    alpha, beta = clarke(log["ia1_A"], log["ib1_A"], log["ic1_A"])
    np.testing.assert_allclose(np.hypot(alpha, beta), math.sqrt(2) * ec["I_s_rms"], rtol=1e-7)
    speed = (log["qm1_rad"].iloc[-1] - log["qm1_rad"].iloc[0]) / log.index[-1]
    assert speed == pytest.approx(ec["omega_m"], rel=1e-9)


def test_the_speed_steps_settle_where_torque_meets_friction():
    m = motor_under_test("IM_10HP_460V_60Hz")
    log = check_log(run_test(SpeedSteps(speeds=(0.6, 1.0)), m, sensors=QUIET, seed=0))
    from rplik.commissioning.mechanical import friction

    fr = friction(log, m.Rs)
    assert fr.B == pytest.approx(m.B, rel=1e-6)
    np.testing.assert_allclose(fr.speeds, [s["speed_rad_s"] for s in log.segments], rtol=1e-6)


def test_the_coast_is_the_closed_form_retardation():
    """ω(t) ∝ e^{-t/τ}, τ = J/B, once the current loop has taken i_sq to zero (the speed is the
    encoder's difference quotient: the mean over each sample, which shifts no slope of ln ω)."""
    m = motor_under_test("Imc112M04")
    log = quiet_logs("Imc112M04")["coast_down"]
    seg = log.attrs["segments"][0]
    t = log.index.to_numpy()
    sel = t >= seg["start_s"] + 0.02
    w = log["w1_rad_s"].to_numpy()[sel]
    slope = np.polyfit(t[sel], np.log(w), 1)[0]
    assert -1.0 / slope == pytest.approx(m.J / m.B, rel=1e-6)
    before = log["w1_rad_s"].to_numpy()[(t > 0.0) & (t < seg["start_s"])]
    np.testing.assert_allclose(before, seg["speed_rad_s"], rtol=1e-9)


def test_logs_follow_the_schema_and_round_trip(tmp_path, imc112):
    logs = imc112.logs(seed=4)
    df = logs["standstill_ac"]
    assert list(df.columns) == list(LOG_COLUMNS) and df.index.name == "t_s"
    path = save_encoder_log(df, tmp_path / "standstill_ac.csv")
    back = load_encoder_log(path)
    np.testing.assert_array_equal(back.to_numpy(), df.to_numpy())
    assert back.attrs["segments"] == df.attrs["segments"]
    assert back.attrs["nameplate"] == df.attrs["nameplate"]
    again = imc112.logs(seed=4)["standstill_ac"]
    np.testing.assert_array_equal(again.to_numpy(), df.to_numpy())
    other = imc112.logs(seed=5)["standstill_ac"]
    assert not np.array_equal(other.to_numpy(), df.to_numpy())


def test_run_test_draws_the_same_log_for_the_same_seed():
    m = motor_under_test("IM_5HP_400V_50Hz")
    a = run_test(DcInjection(hold_s=0.3), m, seed=9)
    b = run_test(DcInjection(hold_s=0.3), m, seed=9)
    np.testing.assert_array_equal(a.to_numpy(), b.to_numpy())
    assert a.attrs["seed"] == b.attrs["seed"]


def test_every_shipped_set_has_a_nameplate_and_friction():
    for name in list_motors():
        m = motor_under_test(name)
        assert m.B > 0.0
