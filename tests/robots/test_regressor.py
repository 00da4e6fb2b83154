"""The regressor with drive terms against Pinocchio's RNEA and regressor (hypothesis)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.special import expit

from rplik.robots import SerialManipulator
from tests.robots.conftest import PANDA_FINGERS

# Gaz et al.'s sigmoid shape (Panda README), TX40-like coupled reduction.
ALPHA = np.array([5.1181, 9.0657, 10.136, 5.5903, 8.3469, 17.133, 10.336])
SHIFT = np.array([0.039533, 0.025882, -0.04607, 0.036194, 0.026226, -0.021047, 0.0035526])
REDUCTION = np.diag([32.0, 32.0, 45.0, -48.0, 45.0, 32.0, 20.0])
REDUCTION[5, 4] = 32.0
TERMS = ("viscous", "coulomb", "offset", "armature", "tanh", "sigmoid")


def robot_with_drive(seed: int, reduction: np.ndarray | None) -> SerialManipulator:
    rng = np.random.default_rng(seed)
    return SerialManipulator.from_urdf(
        "panda",
        locked_joints=PANDA_FINGERS,
        friction=TERMS,
        drive_parameters=rng.uniform(0.01, 2.0, size=7 * len(TERMS)),
        reduction=reduction,
        tanh_velocity=0.05,
        sigmoid_alpha=ALPHA,
        sigmoid_shift=SHIFT,
    )


ROBOTS = {False: robot_with_drive(1, None), True: robot_with_drive(2, REDUCTION)}


def drive_torques(robot: SerialManipulator, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
    """The drive terms written out by hand, motor side then ``R^T``."""
    fv, fc, fo, ia, ft, fs = robot.dynamic_parameters[70:].reshape(6, 7)
    red = robot.drive.reduction
    vm, am = red @ qd, red @ qdd
    sig = expit(ALPHA * (vm + SHIFT)) - expit(ALPHA * SHIFT)
    motor = fv * vm + fc * np.sign(vm) + fo + ia * am + ft * np.tanh(vm / 0.05) + fs * sig
    return red.T @ motor


vec7 = st.lists(st.floats(-3, 3, allow_nan=False), min_size=7, max_size=7)


@settings(max_examples=40, deadline=None)
@given(q=vec7, qd=vec7, qdd=vec7, coupled=st.booleans())
def test_regressor_times_parameters_is_rnea_plus_drive(q, qd, qdd, coupled) -> None:  # type: ignore[no-untyped-def]
    robot = ROBOTS[coupled]
    q, qd, qdd = (np.array(v) for v in (q, qd, qdd))
    ref = pin.rnea(robot.model, robot.data, q, qd, qdd) + drive_torques(robot, qd, qdd)
    for engine in ("numba", "pinocchio", "numpy"):
        got = robot.regressor(q, qd, qdd, engine=engine) @ robot.dynamic_parameters
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-10 * max(1.0, np.abs(ref).max()))
    np.testing.assert_allclose(
        robot.inverse_dynamics(q, qd, qdd), ref, rtol=0, atol=1e-10 * max(1.0, np.abs(ref).max())
    )


def test_numpy_engine_equals_pinocchio_regressor(panda: SerialManipulator) -> None:
    rng = np.random.default_rng(5)
    q, qd, qdd = (rng.uniform(-2, 2, size=(15, 7)) for _ in range(3))
    y = panda.regressor(q, qd, qdd, engine="numpy")[:, :, :70]
    # Pinocchio's per-link order: m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz.
    ours_from_pin = [4, 5, 7, 6, 8, 9, 1, 2, 3, 0]
    perm = np.concatenate([10 * j + np.array(ours_from_pin) for j in range(7)])
    for k in range(15):
        ref = pin.computeJointTorqueRegressor(panda.model, panda.data, q[k], qd[k], qdd[k])
        np.testing.assert_allclose(y[k], ref[:, perm], rtol=0, atol=1e-11)


def test_armature_enters_inertia_and_forward_dynamics() -> None:
    robot = ROBOTS[True]
    rng = np.random.default_rng(7)
    q, qd = rng.uniform(-1, 1, size=(2, 7))
    tau = rng.uniform(-10, 10, size=7)
    qdd = robot.forward_dynamics(q, qd, tau)
    np.testing.assert_allclose(robot.inverse_dynamics(q, qd, qdd), tau, atol=1e-9)
    m = robot.inertia(q)
    np.testing.assert_allclose(m, m.T, atol=1e-12)
