"""ctrl and simulate for any robot model: the RPP arm, its Pinocchio twin and the Panda.

Independent checks: the numpy hold (any model) against the compiled RPP plant; the RPP arm
rebuilt on Pinocchio from its DH table through the whole simulation against the closed-form
arm; the Panda's closed loop identified back to its base parameters; the encoder feedback
quantised and the disturbance rejected by the feedback.
"""

from __future__ import annotations

import numpy as np
import pytest

from rplik import CylindricalManipulator
from rplik.ctrl import PidGains, closed_loop, default_drives, design_gains, feedforward_torque
from rplik.ctrl.integrate import ReducedLoop, SampledPid, integrate_sampled
from rplik.ctrl.plant import PlantModel
from rplik.drives.foc import FocTuning
from rplik.exceptions import ParameterError
from rplik.simulate import simulate

pin = pytest.importorskip("pinocchio")

from rplik.identification.robot import identify_robot  # noqa: E402
from rplik.identification.robot_log import RobotLog  # noqa: E402
from rplik.robots import SerialManipulator  # noqa: E402
from rplik.robots.tables import rpp_dh  # noqa: E402

PANDA_FINGERS = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}


def _rpp_reference(t: np.ndarray):  # type: ignore[no-untyped-def]
    w = 2 * np.pi * 0.5
    q = np.column_stack([0.3 * np.sin(w * t), 0.35 + 0.05 * np.sin(w * t), 0.4 + 0 * t])
    qd = np.column_stack([0.3 * w * np.cos(w * t), 0.05 * w * np.cos(w * t), 0 * t])
    qdd = np.column_stack([-0.3 * w**2 * np.sin(w * t), -0.05 * w**2 * np.sin(w * t), 0 * t])
    return q, qd, qdd


def _fourier(t: np.ndarray, q0: np.ndarray, seed: int, harmonics: int = 4, f0: float = 0.5):  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(seed)
    nj = q0.size
    k = np.arange(1, harmonics + 1)
    w = 2 * np.pi * f0 * k
    a = rng.uniform(-0.25, 0.25, size=(harmonics, nj)) / k[:, None]
    b = rng.uniform(-0.25, 0.25, size=(harmonics, nj)) / k[:, None]
    ph = np.outer(t, w)
    q = q0 + np.sin(ph) @ a + np.cos(ph) @ b
    qd = (np.cos(ph) * w) @ a - (np.sin(ph) * w) @ b
    qdd = -(np.sin(ph) * w**2) @ a - (np.cos(ph) * w**2) @ b
    return q, qd, qdd


def _rpp_serial(arm: CylindricalManipulator) -> SerialManipulator:
    rows, links = rpp_dh(arm)
    return SerialManipulator.from_dh(
        rows,
        "standard",
        links=links,
        g=arm.g,
        friction="viscous",
        drive_parameters=arm.viscous_friction,
        name="rpp-dh",
    )


@pytest.fixture(scope="module")
def panda() -> SerialManipulator:
    rng = np.random.default_rng(3)
    robot = SerialManipulator.from_urdf(
        "panda", locked_joints=PANDA_FINGERS, friction="viscous+coulomb+offset"
    )
    nj = robot.n_joints
    drive = np.r_[rng.uniform(0.5, 2.0, nj), rng.uniform(0.2, 1.0, nj), rng.normal(0, 0.5, nj)]
    return robot.with_parameters(np.r_[robot.link_parameters, drive])


@pytest.mark.parametrize("terms", ["viscous+coulomb+offset+armature", "viscous+tanh"])
def test_the_one_state_aba_path_is_the_plant_law(terms: str) -> None:
    robot = SerialManipulator.from_urdf("panda", locked_joints=PANDA_FINGERS, friction=terms)
    rng = np.random.default_rng(8)
    robot = robot.with_parameters(
        np.r_[robot.link_parameters, rng.uniform(0.1, 1.0, len(robot.drive_parameter_names))]
    )
    plant = PlantModel(robot, default_drives(joint_kinds=robot.joint_kinds))
    assert plant.fast is not None
    for _ in range(5):
        q, qd = rng.uniform(-1.5, 1.5, 7), rng.uniform(-2, 2, 7)
        te = rng.uniform(-5, 5, 7)
        one = plant.accelerations(q, qd, te)  # Pinocchio's ABA with the rotors as armature
        batch = plant.accelerations(q[None], qd[None], te[None])[0]  # crba and a solve
        np.testing.assert_allclose(one, batch, rtol=0, atol=1e-10 * np.abs(batch).max())
        # the efforts it implies are the model's inverse dynamics
        tau = plant.joint_efforts(qd, one, te)
        np.testing.assert_allclose(
            robot.inverse_dynamics(q, qd, one), tau, rtol=0, atol=1e-9 * np.abs(tau).max()
        )


def test_numpy_hold_agrees_with_the_compiled_rpp_plant() -> None:
    arm = CylindricalManipulator(viscous_friction=[0.5, 3.0, 2.0])
    drives = default_drives()
    t = np.arange(0.0, 0.5, 1e-3)
    q, qd, qdd = _rpp_reference(t)
    gains = design_gains(arm, drives, bandwidth=2 * np.pi * 5)
    t_ff = feedforward_torque(arm, drives, q, qd, qdd)
    runs = []
    for compiled in (True, False):
        plant = PlantModel(arm, drives)
        if not compiled:
            plant.packed = None  # what a model other than the RPP arm runs
        loop = ReducedLoop(plant, gains, FocTuning().current_bandwidth, t, q, qd, t_ff)
        x0 = np.r_[q[0], qd[0], t_ff[0]]
        runs.append(integrate_sampled(loop, SampledPid(loop, 1e3), t, x0, 1e3))
    (xc, uc), (xn, un) = runs
    scale = np.abs(xc).max(axis=0) + 1e-300
    assert np.all(np.abs(xc - xn) <= 1e-9 * np.maximum(scale, 1.0))
    np.testing.assert_allclose(un, uc, rtol=0, atol=1e-9 * np.abs(uc).max())


def test_the_rpp_arm_on_pinocchio_simulates_as_the_closed_form_arm() -> None:
    arm = CylindricalManipulator(viscous_friction=[0.5, 3.0, 2.0])
    robot = _rpp_serial(arm)
    t = np.arange(0.0, 0.4, 1e-3)
    q, qd, qdd = _rpp_reference(t)
    kw = {"controller_rate_hz": 1000.0, "seed": 4}
    closed = simulate(t, q, qd, qdd, arm=arm, **kw)
    serial = simulate(t, q, qd, qdd, arm=robot, **kw)
    for name in ("q", "qd", "qdd", "tau", "T_e", "T_cmd"):
        a, b = getattr(serial, name), getattr(closed, name)
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-8 * max(1.0, np.abs(b).max()))
    np.testing.assert_array_equal(serial.counts, closed.counts)
    assert serial.metadata["robot"] == "rpp-dh (3 joints, RPP)"


def test_gains_and_loops_follow_the_joint_count(panda: SerialManipulator) -> None:
    drives = default_drives(joint_kinds=panda.joint_kinds)
    gains = design_gains(panda, drives, bandwidth=2 * np.pi * 5)
    assert gains.n_joints == 7 and gains.is_pd
    sys = closed_loop(panda, drives, gains)
    assert (sys.ninputs, sys.noutputs) == (21, 28)
    with pytest.raises(ParameterError, match="one drive train per joint"):
        closed_loop(panda, default_drives(), PidGains(np.ones(7), np.ones(7)))
    with pytest.raises(ParameterError, match="7 gains"):
        closed_loop(panda, drives, PidGains(1.0, 1.0))
    with pytest.raises(ParameterError, match="lead screw on each prismatic"):
        default_drives(joint_kinds=("R",) * 7).check_joints(("R",) * 6 + ("P",), "demo")


@pytest.mark.slow  # about 18 s on the 2-core machine: 3 simulated seconds of 7 joints
def test_panda_closed_loop_log_identifies_back_its_base_parameters(
    panda: SerialManipulator,
) -> None:
    t = np.arange(0.0, 3.0, 1e-3)
    q0 = panda.joint_limits.mean(axis=1)
    q, qd, qdd = _fourier(t, q0, seed=1)
    res = simulate(t, q, qd, qdd, arm=panda, controller_rate_hz=1000.0, bandwidth=2 * np.pi * 5)
    assert res.q.shape == (t.size, 7)
    assert np.all(res.rms_error() < 2e-3)  # computed torque + PD at 1 kHz tracks
    frame = res.to_frame()
    assert list(frame.columns[:2]) == ["enc1_counts", "enc2_counts"]
    assert "tau7_Nm" in frame.columns
    # the closed loop's own motion and efforts: the base parameters to 1e-8
    log = RobotLog(res.t, res.q, res.tau, res.qd, res.qdd, source="panda loop")
    fit = identify_robot(panda, log, cutoff_hz=None, decimate=1, weighting="none")
    true = panda.base_parameters
    np.testing.assert_allclose(fit.estimate, true, rtol=0, atol=1e-8 * max(1.0, np.abs(true).max()))


def test_encoder_feedback_is_quantised_and_a_disturbance_is_rejected() -> None:
    arm = CylindricalManipulator()
    t = np.arange(0.0, 2.0, 1e-3)
    q, qd, qdd = _rpp_reference(t)
    kw = {"controller_rate_hz": 1000.0, "seed": 2, "counts_per_rev": 1024}
    exact = simulate(t, q, qd, qdd, arm=arm, **kw)
    enc = simulate(t, q, qd, qdd, arm=arm, feedback="encoder", **kw)
    read = np.array(enc.metadata["feedback"]["q"])
    res = np.array([j["gear_ratio"] for j in enc.metadata["joints"].values()])
    step = np.array([2 * np.pi / 1024 / res[0], 0.05 / 1024, 0.05 / 1024])
    assert np.allclose(read / step, np.rint(read / step), atol=1e-6)  # whole counts
    assert not np.allclose(enc.q, exact.q, atol=1e-9)  # the quantisation acts in the loop
    assert np.all(enc.rms_error() < 10 * exact.rms_error() + 5 * step)
    # a step of 2 N·m on joint 2's motor at 0.5 s: the PD settles at the offset -d / Kp that
    # cancels it (joint 2's inertia and gravity do not depend on the configuration)
    d = 2.0
    dist = simulate(
        t, q, qd, qdd, arm=arm, disturbance=lambda tk: [0.0, d * (tk >= 0.5), 0.0], **kw
    )
    shift = dist.error[:, 1] - exact.error[:, 1]
    assert np.abs(shift[t < 0.5]).max() < 1e-12
    kp = exact.metadata["joints"][2]["kp"]
    np.testing.assert_allclose(shift[-1], -d / kp, rtol=0.02)
    with pytest.raises(ParameterError, match="controller_rate_hz"):
        simulate(t, q, qd, qdd, arm=arm, feedback="encoder")
