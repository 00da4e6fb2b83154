"""SerialManipulator against CylindricalManipulator and Pinocchio; builders and bad input."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from rplik import CylindricalManipulator
from rplik.exceptions import DataFormatError, ParameterError, ShapeError
from rplik.robots import SerialManipulator
from rplik.robots.tables import KR300_BASE, kr300_dh, panda_dh, rpp_dh
from tests.manipulator.conftest import random_arm
from tests.manipulator.conftest import random_states as rpp_states
from tests.robots.conftest import random_states


def rebuilt(arm: CylindricalManipulator) -> SerialManipulator:
    rows, links = rpp_dh(arm)
    return SerialManipulator.from_dh(
        rows,
        "standard",
        links=links,
        g=arm.g,
        friction="viscous+coulomb",
        drive_parameters=np.r_[arm.viscous_friction, arm.coulomb_friction],
    )


def close(a: np.ndarray, b: np.ndarray, tol: float = 1e-12) -> None:
    np.testing.assert_allclose(a, b, rtol=0, atol=tol * max(1.0, np.abs(b).max()))


@pytest.mark.parametrize("geometry", ["paper", "table2"])
@pytest.mark.parametrize("seed", range(3))
def test_rpp_rebuilt_from_dh_matches_cylindrical(geometry: str, seed: int) -> None:
    rng = np.random.default_rng(seed)
    arm = random_arm(rng, geometry, friction=True)
    robot = rebuilt(arm)
    q, qd, qdd = rpp_states(rng, 25)
    close(robot.fkine(q), arm.fkine(q))
    close(robot.jacobian(q), arm.jacobian(q))
    close(robot.geometric_jacobian(q), arm.geometric_jacobian(q))
    close(robot.inertia(q), arm.inertia(q))
    close(robot.coriolis(q, qd), arm.coriolis(q, qd))
    close(robot.gravity(q), arm.gravity(q))
    close(robot.friction(qd), arm.friction(qd))
    close(robot.inverse_dynamics(q, qd, qdd), arm.inverse_dynamics(q, qd, qdd))
    close(robot.regressor(q, qd, qdd) @ robot.dynamic_parameters, arm.inverse_dynamics(q, qd, qdd))
    tau = arm.inverse_dynamics(q, qd, qdd)
    close(robot.forward_dynamics(q, qd, tau), qdd, 1e-10)
    close(robot.joint_limits, arm.joint_limits)
    # One configuration gives the same as a trajectory of one.
    close(robot.inverse_dynamics(q[0], qd[0], qdd[0]), arm.inverse_dynamics(q[0], qd[0], qdd[0]))


def test_rpp_numerical_base_parameters_are_the_closed_form_eleven() -> None:
    arm = CylindricalManipulator(viscous_friction=[1, 2, 3], coulomb_friction=[0.5, 0.6, 0.7])
    robot = rebuilt(arm)
    assert len(robot.base) == len(arm.base_parameter_names) == 11
    # Same span: the closed-form base regressor is a linear image of the numerical one.
    rng = np.random.default_rng(3)
    q, qd, qdd = rpp_states(rng, 60)
    yb = robot.base_regressor(q, qd, qdd).reshape(-1, 11)
    yc = arm.base_regressor(q, qd, qdd).reshape(-1, 11)
    coef, *_ = np.linalg.lstsq(yb, yc, rcond=None)
    close(yb @ coef, yc, 1e-10)
    assert np.linalg.matrix_rank(coef) == 11
    close(yb @ robot.base_parameters, arm.inverse_dynamics(q, qd, qdd).ravel(), 1e-11)


def test_panda_dh_matches_its_urdf_kinematics(panda: SerialManipulator) -> None:
    dh = SerialManipulator.from_dh(panda_dh(), "modified")
    rng = np.random.default_rng(1)
    q, _, _ = random_states(rng, 20, 7)
    # The URDF's panda_link8 is the DH flange frame.
    urdf = SerialManipulator.from_urdf(
        "panda", locked_joints={"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}
    )
    fid = urdf.model.getFrameId("panda_link8")
    ref = []
    for qk in q:
        pin.framesForwardKinematics(urdf.model, urdf.data, qk)
        ref.append(urdf.data.oMf[fid].translation.copy())
    close(dh.fkine(q), np.array(ref), 1e-9)


def test_panda_base_parameter_count_is_64(panda: SerialManipulator) -> None:
    base = panda.base
    assert len(base) == 64
    names = [base.parameter_names[c] for c in base.columns]
    assert sum(n.startswith(("FV", "FC", "FO")) for n in names) == 21
    assert base.tolerance == 1e-9 and base.singular_ratio > base.tolerance
    assert (
        base.names[0] == "ZZ1R"
        and str(base).startswith("ZZ1R")
        and base.to_dict()["expressions"][0] == base.expressions[0]
    )


def test_kr300_from_dh() -> None:
    rows, links = kr300_dh()
    robot = SerialManipulator.from_dh(rows, links=links, base=KR300_BASE)
    assert robot.joint_names == ("A1", "A2", "A3", "A4", "A5", "A6")
    assert np.isclose(
        robot.link_parameters[9::10].sum(), 395.40 + 339.12 + 105.21 + 35.8 + 31.46 + 217.78
    )
    q = np.zeros(6)
    # Gravity torque of axis 1 (vertical) vanishes; inertia matrix symmetric positive definite.
    assert abs(robot.gravity(q)[0]) < 1e-9
    m = robot.inertia(q + 0.3)
    close(m, m.T)
    assert np.all(np.linalg.eigvalsh(m) > 0)


def test_bad_input_is_named(tmp_path) -> None:  # type: ignore[no-untyped-def]
    bad = tmp_path / "broken.urdf"
    bad.write_text("<robot name='x'><link name='a'></robot>")
    with pytest.raises(DataFormatError, match=r"broken\.urdf"):
        SerialManipulator.from_urdf(bad)
    with pytest.raises(DataFormatError, match=r"missing\.urdf"):
        SerialManipulator.from_urdf(tmp_path / "missing.urdf")
    with pytest.raises(ParameterError, match="example-robot-data"):
        SerialManipulator.from_urdf("no_such_robot")
    wheel = tmp_path / "wheel.urdf"
    wheel.write_text(
        "<robot name='w'><link name='base'/><link name='rim'><inertial><mass value='1'/>"
        "<inertia ixx='1' ixy='0' ixz='0' iyy='1' iyz='0' izz='1'/></inertial></link>"
        "<joint name='spin' type='continuous'><parent link='base'/><child link='rim'/>"
        "<axis xyz='0 0 1'/></joint></robot>"
    )
    with pytest.raises(ParameterError, match=r"'spin'.*locked_joints"):
        SerialManipulator.from_urdf(wheel)
    with pytest.raises(ParameterError, match="'nope' is not a joint"):
        SerialManipulator.from_urdf("panda", locked_joints={"nope": 0.0})
    robot = SerialManipulator.from_dh(panda_dh(), "modified")
    with pytest.raises(ShapeError, match=r"\(n, 7\)"):
        robot.inverse_dynamics(np.zeros(6), np.zeros(6), np.zeros(6))
    with pytest.raises(ParameterError, match="convention"):
        SerialManipulator.from_dh(panda_dh(), "craig")
    with pytest.raises(ParameterError, match="Row 0"):
        SerialManipulator.from_dh([[0, 0, 0, 0, "X"]])
