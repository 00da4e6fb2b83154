"""The compiled regressor (the default engine) against Pinocchio's, on three robots (hypothesis).

``pinocchio.computeJointTorqueRegressor`` is the independent reference: the Panda (7 R), the
UR5 (6 R, a different geometry) and the RPP arm rebuilt from its DH table (R, P, P: prismatic
joints, the ``(u, 0)`` Plücker axis branch). Each column is held to 1e-10 of its own scale.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rplik import CylindricalManipulator
from rplik.exceptions import ParameterError
from rplik.robots import SerialManipulator
from rplik.robots.regressor import rigid_regressor
from rplik.robots.regressor_kernel import regressor_into
from rplik.robots.tables import rpp_dh
from tests.robots.conftest import PANDA_FINGERS


def _rpp() -> SerialManipulator:
    rows, links = rpp_dh(CylindricalManipulator())
    return SerialManipulator.from_dh(rows, "standard", links=links, friction="viscous+coulomb")


ROBOTS = {
    "panda": SerialManipulator.from_urdf("panda", locked_joints=PANDA_FINGERS),
    "ur5": SerialManipulator.from_urdf(
        "ur5", friction="viscous+coulomb+offset+armature+tanh", tanh_velocity=0.05
    ),
    "rpp": _rpp(),
}
# Pinocchio's per-link order m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz -> rplik's.
OURS_FROM_PIN = np.array([4, 5, 7, 6, 8, 9, 1, 2, 3, 0])


def pinocchio_regressor(robot: SerialManipulator, q, qd, qdd) -> np.ndarray:  # type: ignore[no-untyped-def]
    perm = np.concatenate([10 * j + OURS_FROM_PIN for j in range(robot.n_joints)])
    y = pin.computeJointTorqueRegressor(robot.model, robot.data, q, qd, qdd)
    return np.array(y)[:, perm]


def assert_columns_close(got: np.ndarray, ref: np.ndarray, tol: float = 1e-10) -> None:
    """``|got - ref| <= tol * max(1, max |ref column|)`` column by column."""
    scale = np.maximum(1.0, np.abs(ref).max(axis=-2, keepdims=True))
    err = np.abs(got - ref) / scale
    assert err.max() <= tol, f"worst column error {err.max():.3g} relative to its scale"


@st.composite
def states(draw: st.DrawFn) -> tuple[str, np.ndarray, np.ndarray, np.ndarray]:
    name = draw(st.sampled_from(sorted(ROBOTS)))
    nj = ROBOTS[name].n_joints
    vec = st.lists(st.floats(-4, 4, allow_nan=False), min_size=nj, max_size=nj).map(np.array)
    return name, draw(vec), draw(vec), draw(vec)


@settings(max_examples=120, deadline=None)
@given(state=states())
def test_compiled_regressor_equals_pinocchio(state) -> None:  # type: ignore[no-untyped-def]
    name, q, qd, qdd = state
    robot = ROBOTS[name]
    y = robot.regressor(q, qd, qdd)
    r = 10 * robot.n_joints
    assert_columns_close(y[:, :r], pinocchio_regressor(robot, q, qd, qdd))
    # The drive columns are the numpy engine's, and Y theta is Pinocchio's RNEA + drive terms.
    np.testing.assert_array_equal(y[:, r:], robot.regressor(q, qd, qdd, engine="numpy")[:, r:])
    tau = pin.rnea(robot.model, robot.data, q, qd, qdd)
    tau = tau + robot.drive.torques(robot.dynamic_parameters[r:], qd[None], qdd[None])[0]
    got = y @ robot.dynamic_parameters
    np.testing.assert_allclose(got, tau, rtol=0, atol=1e-10 * max(1.0, np.abs(tau).max()))


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_compiled_batch_equals_samples_and_numpy_engine(name: str) -> None:
    robot = ROBOTS[name]
    rng = np.random.default_rng(11)
    q, qd, qdd = (rng.uniform(-3, 3, size=(40, robot.n_joints)) for _ in range(3))
    y = robot.regressor(q, qd, qdd)
    ref = np.array([pinocchio_regressor(robot, *s) for s in zip(q, qd, qdd, strict=True)])
    assert_columns_close(y[:, :, : 10 * robot.n_joints], ref)
    assert_columns_close(y, robot.regressor(q, qd, qdd, engine="numpy"), tol=1e-12)
    # Non-contiguous inputs (a transposed copy's transpose, a strided slice) give the same.
    qf = np.asfortranarray(q)
    wide = np.repeat(qd, 2, axis=1)[:, ::2]
    np.testing.assert_array_equal(robot.regressor(qf, wide, qdd), y)
    np.testing.assert_array_equal(robot.regressor(q[7], qd[7], qdd[7]), y[7])


def test_compiled_regressor_with_coupled_reduction() -> None:
    red = np.diag([32.0, 32.0, 45.0, -48.0, 45.0, 32.0, 20.0])
    red[5, 4] = 32.0
    robot = SerialManipulator.from_urdf(
        "panda",
        locked_joints=PANDA_FINGERS,
        friction="viscous+coulomb+offset+armature",
        drive_parameters=np.linspace(0.1, 2.0, 28),
        reduction=red,
    )
    rng = np.random.default_rng(3)
    q, qd, qdd = (rng.uniform(-2, 2, size=(25, 7)) for _ in range(3))
    y = robot.regressor(q, qd, qdd)
    np.testing.assert_allclose(y[:, :, 70:], robot.drive.regressor(qd, qdd), rtol=0, atol=0)
    tau = robot.inverse_dynamics(q, qd, qdd)
    np.testing.assert_allclose(
        y @ robot.dynamic_parameters, tau, rtol=0, atol=1e-10 * np.abs(tau).max()
    )


def test_threads_do_not_change_the_result() -> None:
    robot = ROBOTS["panda"]
    rng = np.random.default_rng(8)
    q, qd, qdd = (rng.uniform(-2, 2, size=(301, 7)) for _ in range(3))
    one = robot.regressor(q, qd, qdd, threads=1)
    for threads in (2, 3, 7):
        np.testing.assert_array_equal(robot.regressor(q, qd, qdd, threads=threads), one)


@pytest.mark.parametrize(
    ("key", "value"), [("engine", "fast"), ("threads", 0), ("threads", 1.5), ("threads", None)]
)
def test_bad_engine_or_threads_is_refused_by_name(key: str, value: object) -> None:
    robot = ROBOTS["rpp"]
    with pytest.raises(ParameterError, match=f"'{key}'"):
        robot.regressor(np.zeros(3), np.zeros(3), np.zeros(3), **{key: value})


def test_regressor_into_refuses_a_wrong_out() -> None:
    robot = ROBOTS["rpp"]
    q = np.zeros((4, 3))
    phi = robot.drive.motor_functions(q, q)
    with pytest.raises(ValueError, match="C-contiguous float64 out of shape"):
        regressor_into(robot.chain, q, q, q, phi, robot.drive.reduction, np.empty((4, 3, 30)))
    out = np.empty((4, 3, 36), order="F")
    with pytest.raises(ValueError, match="C-contiguous"):
        regressor_into(robot.chain, q, q, q, phi, robot.drive.reduction, out)


def test_regressor_into_without_drive_terms_equals_numpy() -> None:
    robot = ROBOTS["ur5"]
    rng = np.random.default_rng(4)
    q, qd, qdd = (rng.uniform(-2, 2, size=(9, 6)) for _ in range(3))
    out = regressor_into(
        robot.chain, q, qd, qdd, np.zeros((9, 0, 6)), np.eye(6), np.empty((9, 6, 60))
    )
    assert_columns_close(out, rigid_regressor(robot.chain, q, qd, qdd), tol=1e-12)


def test_regressor_into_writes_every_entry_unless_told_out_is_zeroed() -> None:
    robot = SerialManipulator.from_urdf(
        "panda", locked_joints=PANDA_FINGERS, friction="viscous+coulomb+offset"
    )
    rng = np.random.default_rng(6)
    q, qd, qdd = (rng.uniform(-2, 2, size=(12, 7)) for _ in range(3))
    phi = robot.drive.motor_functions(qd, qdd)
    red = robot.drive.reduction
    full = regressor_into(robot.chain, q, qd, qdd, phi, red, np.full((12, 7, 91), np.nan))
    assert np.isfinite(full).all()
    sparse = regressor_into(robot.chain, q, qd, qdd, phi, red, np.zeros((12, 7, 91)), zeroed=True)
    np.testing.assert_array_equal(sparse, full)
    # zeroed=True leaves the structural zeros alone: garbage there stays garbage.
    junk = regressor_into(robot.chain, q, qd, qdd, phi, red, np.full((12, 7, 91), 7.0), zeroed=True)
    assert (junk[:, 1, :10] == 7.0).all()  # joint 2 does not carry body 1
    np.testing.assert_array_equal(junk[:, 0, :70], full[:, 0, :70])  # joint 1 carries all
