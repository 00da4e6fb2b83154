"""Closed-loop simulation: tracking, equivalence of the fast path, encoder log."""

from __future__ import annotations

import warnings

import control
import numpy as np
import pytest

from rplik.ctrl import design_gains
from rplik.ctrl.integrate import ReducedLoop
from rplik.ctrl.loop import initial_state
from rplik.ctrl.plant import PlantModel
from rplik.datasets import load_encoder_log
from rplik.drives import FocTuning
from rplik.exceptions import NonFiniteError, ParameterError, ShapeError
from rplik.manipulator import CylindricalManipulator
from rplik.simulate import (
    SensorNoise,
    closed_loop,
    default_drives,
    demo_helix,
    simulate,
)
from rplik.trajectory import helix

ARM = CylindricalManipulator()
DRIVES = default_drives()


@pytest.fixture(scope="module")
def helix_ref():
    traj = helix(rate_hz=200.0)
    return traj.t, traj.q, traj.qd, traj.qdd


@pytest.fixture(scope="module")
def helix_runs(helix_ref):
    return {c: simulate(*helix_ref, controller=c, seed=0) for c in ("ff+pd", "pd")}


def test_computed_torque_cuts_helix_tracking_error_fivefold(helix_runs):
    ff, pd_only = helix_runs["ff+pd"].rms_error(), helix_runs["pd"].rms_error()
    # measured: FF+PD ~[1.2e-6 rad, 2.5e-7 m, 1.0e-6 m], PD ~[1.5e-3 rad, 1.6e-2 m, 1.1e-3 m]
    assert np.all(ff * 5 < pd_only)
    assert np.all(pd_only > 0)


def test_logged_torques_are_the_arm_inverse_dynamics(helix_runs):
    res = helix_runs["ff+pd"]
    tau = ARM.inverse_dynamics(res.q, res.qd, res.qdd)
    assert np.allclose(tau, res.tau, rtol=1e-9, atol=1e-9)
    # joint 2 carries m2 + m3 against gravity
    m23 = ARM.masses[1] + ARM.masses[2]
    assert np.allclose(res.tau[:, 1], m23 * (res.qdd[:, 1] + ARM.g), rtol=1e-6)


@pytest.mark.parametrize("controller", ["ff+pd", "ff+pid", "pd", "pid"])
def test_fused_rhs_equals_the_interconnect(controller, rng):
    tuning = FocTuning()
    gains = design_gains(ARM, DRIVES, integral=controller.endswith("pid"))
    use_ff = controller.startswith("ff")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sys = closed_loop(ARM, DRIVES, gains, feedforward=use_ff)
    t, q, qd, qdd = demo_helix(2.0, 50.0)
    from rplik.ctrl import feedforward_torque

    t_ff = feedforward_torque(ARM, DRIVES, q, qd, qdd) if use_ff else np.zeros_like(q)
    loop = ReducedLoop(PlantModel(ARM, DRIVES), gains, tuning.current_bandwidth, t, q, qd, t_ff)
    for k in rng.integers(0, t.size, 5):
        x = rng.normal(size=sys.nstates) * 0.3
        x[list(sys.state_labels).index("arm_q[1]")] = 0.4
        u = np.r_[q[k], qd[k]] if not use_ff else np.r_[q[k], qd[k], qdd[k]]
        dx = sys.dynamics(t[k], x, u)
        ref = np.r_[q[k], qd[k], t_ff[k]]
        dx_fast = loop.rhs_at(loop.from_interconnect_state(x, sys.state_labels), ref)
        assert np.allclose(
            loop.from_interconnect_state(dx, sys.state_labels), dx_fast, rtol=1e-10, atol=1e-10
        )


@pytest.mark.slow
def test_fast_path_equals_input_output_response_of_the_interconnect():
    """The fused right-hand side integrates to the same motion as python-control's own run.

    The two interpolate the reference differently between samples (cubic spline vs linear),
    which leaves differences of order dt² (measured 6e-4 of the error at 200 Hz).
    """
    t, q, qd, qdd = demo_helix(0.2, 200.0, turns=0.05, rise=0.05)
    res = simulate(t, q, qd, qdd, controller="pd", rtol=1e-9, atol=1e-11)
    gains = design_gains(ARM, DRIVES)
    sys = closed_loop(ARM, DRIVES, gains, feedforward=False)
    t_hold = res.T_e[0]
    x0 = initial_state(sys, DRIVES, FocTuning(), "reduced", q[0], qd[0], t_hold)
    ref = control.input_output_response(
        sys,
        t,
        np.hstack([q, qd]).T,
        x0,
        solve_ivp_method="Radau",
        solve_ivp_kwargs={"rtol": 1e-8, "atol": 1e-10},
    )
    diff = np.abs(ref.outputs[0:3].T - res.q).max(axis=0)
    assert np.all(diff < 2e-3 * np.abs(res.error).max(axis=0))


def test_encoder_quantisation_and_seeded_noise():
    t, q, qd, qdd = demo_helix(1.0, 100.0, turns=0.1, rise=0.1)
    clean = simulate(t, q, qd, qdd, counts_per_rev=1024)
    step = np.array([2 * np.pi / (1024 * 50), 0.05 / 1024, 0.05 / 1024])
    assert np.all(np.abs(clean.q_meas - clean.q) <= step / 2 + 1e-15)
    noise = SensorNoise(position=1e-4, velocity=1e-3, torque=0.5, current=0.02)
    a = simulate(t, q, qd, qdd, noise=noise, seed=7)
    b = simulate(t, q, qd, qdd, noise=noise, seed=7)
    c = simulate(t, q, qd, qdd, noise=noise, seed=8)
    assert np.array_equal(a.counts, b.counts) and np.array_equal(a.i_meas, b.i_meas)
    assert not np.array_equal(a.counts, c.counts)
    assert np.std(a.tau_meas - a.tau) == pytest.approx(0.5, rel=0.2)
    assert np.array_equal(a.q, c.q)  # noise never enters the dynamics


def test_log_round_trips_through_the_datasets_loader(tmp_path):
    t, q, qd, qdd = demo_helix(0.5, 100.0, turns=0.05, rise=0.05)
    res = simulate(t, q, qd, qdd, noise=SensorNoise(current=0.01), seed=3)
    path = res.write_csv(tmp_path / "log.csv")
    df = load_encoder_log(path)
    assert np.array_equal(df.index.to_numpy(), t)
    assert np.array_equal(df["enc2_counts"].to_numpy(), res.counts[:, 1])
    assert np.array_equal(df["q2_m"].to_numpy(), res.q_meas[:, 1])
    assert np.array_equal(df["i3_A"].to_numpy(), res.i_meas[:, 2])
    assert np.array_equal(df["q1_ref_rad"].to_numpy(), q[:, 0])
    assert df.attrs["seed"] == 3
    assert df.attrs["joints"][2]["lead_m"] == 0.05


@pytest.mark.slow
def test_full_foc_drives_agree_with_reduced_drives():
    t, q, qd, qdd = demo_helix(0.15, 1000.0, turns=0.02, rise=0.02)
    red = simulate(t, q, qd, qdd, controller="ff+pd")
    full = simulate(t, q, qd, qdd, controller="ff+pd", drive="foc", rtol=1e-6, atol=1e-8)
    assert np.allclose(full.q, red.q, atol=1e-5)
    assert np.allclose(full.T_e, red.T_e, atol=0.02 * np.abs(red.T_e).max())


@pytest.mark.parametrize(
    ("kwargs", "exc", "match"),
    [
        ({"controller": "lqr"}, ParameterError, "'controller'"),
        ({"drive": "dc"}, ParameterError, "'drive'"),
        ({"counts_per_rev": 0}, ParameterError, "counts_per_rev"),
        ({"counts_per_rev": 10.5}, ParameterError, "counts_per_rev"),
    ],
)
def test_bad_options_are_refused(kwargs, exc, match):
    t, q, qd, qdd = demo_helix(0.1, 100.0)
    with pytest.raises(exc, match=match):
        simulate(t, q, qd, qdd, **kwargs)


def test_bad_reference_arrays_are_refused():
    t, q, qd, qdd = demo_helix(0.1, 100.0)
    with pytest.raises(ShapeError, match="'q_ref'"):
        simulate(t, q[:, :2], qd, qdd)
    with pytest.raises(ParameterError, match="increasing"):
        simulate(t[::-1], q, qd, qdd)
    bad = qdd.copy()
    bad[3, 1] = np.nan
    with pytest.raises(NonFiniteError, match="'qdd_ref'"):
        simulate(t, q, qd, bad)


def test_coulomb_friction_simulates_smoothly_and_feedforward_still_wins():
    """Coulomb friction used to stall or wreck the integration (sign(qd) is discontinuous).

    A quarter of the default helix at its speeds (5 s, 0.75 turns): every joint starts and stops
    at rest, and joints 1 and 3 reverse once on the way; the default 20 s helix (six reversals)
    simulated four times as long to show the same.
    """
    from rplik.ctrl.plant import COULOMB_SMOOTHING, bias_forces

    traj = helix(rate_hz=200.0, duration=5.0, turns=0.75)
    arm = CylindricalManipulator(coulomb_friction=[1.5, 8.0, 5.0], viscous_friction=[0.5, 5, 5])
    pd_only = np.asarray(
        simulate(traj.t, traj.q, traj.qd, traj.qdd, arm=arm, controller="pd").rms_error()
    )
    with_ff = np.asarray(
        simulate(traj.t, traj.q, traj.qd, traj.qdd, arm=arm, controller="ff+pd").rms_error()
    )
    assert np.all(pd_only < [0.01, 0.05, 0.01])  # bounded, not blown up
    assert np.all(with_ff * 5 < pd_only)
    # away from zero velocity the smoothed friction is the model's
    q, qd = np.array([0.1, 0.3, 0.4]), np.array([0.2, -0.1, 0.05])
    assert np.all(np.abs(qd) > 20 * COULOMB_SMOOTHING)
    np.testing.assert_allclose(
        bias_forces(arm, q, qd), arm.inverse_dynamics(q, qd, np.zeros(3)), rtol=1e-12
    )


def test_sampled_controller_matches_an_independent_integration():
    """ff+PID at 500 Hz, log at 1 kHz: the held commands re-computed here and the closed loop
    integrated with scipy's DOP853 over each hold interval, on rplik.ctrl.joint_accelerations
    (not the simulator's own right-hand side), give the same motion. The tolerances are the
    simulator's Runge-Kutta error at its 0.5 / w_c steps; holding the commands itself moves
    the positions by about 2e-4."""
    from scipy.integrate import solve_ivp

    from rplik.ctrl import feedforward_torque, joint_accelerations

    t, q_ref, qd_ref, qdd_ref = demo_helix(0.2, 1000.0, turns=0.1, rise=0.05)
    gains = design_gains(ARM, DRIVES, bandwidth=2 * np.pi * 2.0, integral=True)
    res = simulate(t, q_ref, qd_ref, qdd_ref, controller="ff+pid", controller_rate_hz=500.0)
    wc = FocTuning().current_bandwidth
    ff = feedforward_torque(ARM, DRIVES, q_ref, qd_ref, qdd_ref)

    def rhs(_t, x, u):  # type: ignore[no-untyped-def]
        qdd, _ = joint_accelerations(ARM, DRIVES, x[0:3], x[3:6], x[6:9])
        return np.concatenate([x[3:6], qdd, wc * (u - x[6:9])])

    x = np.concatenate([q_ref[0], qd_ref[0], ff[0]])  # at rest on the reference, holding
    xi = np.zeros(3)
    q_check = [x[0:3]]
    for k in range(0, t.size - 1, 2):  # controller instants: every other log sample
        e = q_ref[k] - x[0:3]
        if k > 0:
            xi = xi + e / 500.0
        u = gains.kp * e + gains.kd * (qd_ref[k] - x[3:6]) + gains.ki * xi + ff[k]
        np.testing.assert_allclose(res.T_cmd[k], u, rtol=0, atol=5e-4)  # N·m, of 1-20
        sol = solve_ivp(
            rhs,
            (t[k], t[k + 2]),
            x,
            method="DOP853",
            t_eval=t[k + 1 : k + 3],
            args=(u,),
            rtol=1e-11,
            atol=1e-13,
        )
        q_check += [sol.y[0:3, 0], sol.y[0:3, 1]]
        x = sol.y[:, -1]
    np.testing.assert_allclose(res.q, np.array(q_check), rtol=0, atol=2e-7)


def test_sampled_controller_holds_its_commands_and_converges_to_the_continuous_one():
    t, q_ref, qd_ref, qdd_ref = demo_helix(1.0, 1000.0, turns=0.25, rise=0.1)
    cont = simulate(t, q_ref, qd_ref, qdd_ref)
    slow = simulate(t, q_ref, qd_ref, qdd_ref, controller_rate_hz=250.0)
    fast = simulate(t, q_ref, qd_ref, qdd_ref, controller_rate_hz=1000.0)
    groups = slow.T_cmd[:-1].reshape(-1, 4, 3)  # four log samples per hold interval
    np.testing.assert_array_equal(groups, np.repeat(groups[:, :1], 4, axis=1))
    assert np.all(np.diff(fast.T_cmd, axis=0) != 0.0)
    d_slow, d_fast = (np.max(np.abs(r.q - cont.q)) for r in (slow, fast))
    assert 0.15 < d_fast / d_slow < 0.4  # the hold's error is first order in the period
    assert slow.metadata["controller_rate_Hz"] == 250.0


def test_sampled_controller_is_refused_with_the_full_drives():
    t, q, qd, qdd = demo_helix(0.1, 100.0)
    with pytest.raises(ParameterError, match=r"controller_rate_hz.*drive='reduced'"):
        simulate(t, q, qd, qdd, drive="foc", controller_rate_hz=1000.0)
    with pytest.raises(ParameterError, match="'controller_rate_hz'"):
        simulate(t, q, qd, qdd, controller_rate_hz=-5.0)
