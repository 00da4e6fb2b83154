"""Both robot models satisfy rplik.model_protocol.RobotModel, and its laws hold for both.

The same protocol-level checks run on the closed-form RPP arm and on Pinocchio-backed serial
robots (the Panda from its URDF, the RPP arm rebuilt from its DH table); the serial ones are
also held against Pinocchio's own algorithms on the raw model.
"""

from __future__ import annotations

import numpy as np
import pytest

from rplik import CylindricalManipulator
from rplik.model_protocol import JOINT_KINDS, RobotModel

pin = pytest.importorskip("pinocchio")

from rplik.robots import SerialManipulator  # noqa: E402
from rplik.robots.tables import rpp_dh  # noqa: E402

PANDA_FINGERS = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}


def _rpp() -> CylindricalManipulator:
    return CylindricalManipulator(
        viscous_friction=[1.0, 2.0, 3.0], coulomb_friction=[0.5, 0.6, 0.7]
    )


def _rpp_serial() -> SerialManipulator:
    arm = _rpp()
    rows, links = rpp_dh(arm)
    return SerialManipulator.from_dh(
        rows,
        "standard",
        links=links,
        g=arm.g,
        friction="viscous+coulomb",
        drive_parameters=np.r_[arm.viscous_friction, arm.coulomb_friction],
    )


def _panda() -> SerialManipulator:
    robot = SerialManipulator.from_urdf(
        "panda", locked_joints=PANDA_FINGERS, friction="viscous+coulomb+offset+armature"
    )
    rng = np.random.default_rng(7)
    drive = rng.uniform(0.1, 1.0, size=len(robot.drive_parameter_names))
    return robot.with_parameters(np.r_[robot.link_parameters, drive])


MODELS = {"rpp": _rpp, "rpp-dh": _rpp_serial, "panda": _panda}


@pytest.fixture(scope="module", params=sorted(MODELS))
def model(request: pytest.FixtureRequest) -> RobotModel:
    return MODELS[request.param]()


def _states(model: RobotModel, seed: int, n: int = 12):  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(seed)
    lim = model.joint_limits
    lo, hi = np.maximum(lim[:, 0], -2.5), np.minimum(lim[:, 1], 2.5)
    q = lo + (hi - lo) * rng.uniform(0.05, 0.95, size=(n, model.n_joints))
    qd = rng.uniform(-1.5, 1.5, size=(n, model.n_joints))
    qdd = rng.uniform(-4.0, 4.0, size=(n, model.n_joints))
    return q, qd, qdd


def _close(a: np.ndarray, b: np.ndarray, tol: float = 1e-10) -> None:
    np.testing.assert_allclose(a, b, rtol=0, atol=tol * max(1.0, float(np.abs(b).max())))


def test_both_models_are_robot_models(model: RobotModel) -> None:
    assert isinstance(model, RobotModel)
    nj = model.n_joints
    assert len(model.joint_names) == len(model.joint_kinds) == nj
    assert set(model.joint_kinds) <= set(JOINT_KINDS)
    assert model.joint_limits.shape == (nj, 2)
    names = model.parameter_names
    assert names == model.link_parameter_names + model.drive_parameter_names
    assert len(model.link_parameter_names) == 10 * nj
    assert model.dynamic_parameters.shape == (len(names),)
    assert model.base_map.shape == (len(model.base_parameter_names), len(names))


def test_an_object_missing_members_is_not_a_robot_model() -> None:
    class Half:
        n_joints = 3

        def inertia(self, q):  # type: ignore[no-untyped-def]
            return np.eye(3)

    assert not isinstance(Half(), RobotModel)


@pytest.mark.parametrize("seed", range(3))
def test_mass_matrix_is_symmetric_positive_definite(model: RobotModel, seed: int) -> None:
    q, _, _ = _states(model, seed)
    m = model.inertia(q)
    _close(m, np.swapaxes(m, 1, 2), 1e-13)
    assert np.all(np.linalg.eigvalsh(m) > 0)


@pytest.mark.parametrize("seed", range(3))
def test_forward_dynamics_inverts_inverse_dynamics(model: RobotModel, seed: int) -> None:
    q, qd, qdd = _states(model, seed)
    tau = model.inverse_dynamics(q, qd, qdd)
    _close(model.forward_dynamics(q, qd, tau), qdd, 1e-9)
    _close(model.inverse_dynamics(q, qd, model.forward_dynamics(q, qd, tau)), tau, 1e-9)


@pytest.mark.parametrize("seed", range(3))
def test_regressors_reproduce_the_inverse_dynamics(model: RobotModel, seed: int) -> None:
    q, qd, qdd = _states(model, seed)
    tau = model.inverse_dynamics(q, qd, qdd)
    _close(model.regressor(q, qd, qdd) @ model.dynamic_parameters, tau)
    _close(model.base_regressor(q, qd, qdd) @ model.base_parameters, tau)
    _close(model.base_map @ model.dynamic_parameters, model.base_parameters, 1e-12)


@pytest.mark.parametrize("seed", range(3))
def test_the_terms_add_up(model: RobotModel, seed: int) -> None:
    q, qd, qdd = _states(model, seed)
    m, h = model.inertia_and_bias(q, qd)
    _close(m, model.inertia(q), 1e-13)
    _close(h, model.bias_torques(q, qd))
    _close(h, model.inverse_dynamics(q, qd, np.zeros_like(q)))
    c = model.coriolis(q, qd)
    summed = np.einsum("nij,nj->ni", c, qd) + model.gravity(q) + model.friction(qd)
    _close(summed, h)
    # one configuration gives the same as a trajectory of one
    _close(model.inverse_dynamics(q[0], qd[0], qdd[0]), model.inverse_dynamics(q, qd, qdd)[0])


@pytest.mark.parametrize("seed", range(3))
def test_passivity_dM_dt_minus_2C_is_skew(model: RobotModel, seed: int) -> None:
    q, qd, _ = _states(model, seed, n=6)
    h = 1e-6
    dm = (model.inertia(q + h * qd) - model.inertia(q - h * qd)) / (2.0 * h)
    n = dm - 2.0 * model.coriolis(q, qd)
    _close(n, -np.swapaxes(n, 1, 2), 1e-7)
    # and so the power balance: d/dt(qd' M qd / 2) = qd' (tau - G - F) for any motion
    qdd = np.random.default_rng(seed).uniform(-3, 3, size=q.shape)
    tau = model.inverse_dynamics(q, qd, qdd)
    kinetic_rate = np.einsum("ni,nij,nj->n", qd, model.inertia(q), qdd) + 0.5 * np.einsum(
        "ni,nij,nj->n", qd, dm, qd
    )
    supplied = np.einsum("ni,ni->n", qd, tau - model.gravity(q) - model.friction(qd))
    _close(kinetic_rate, supplied, 1e-7)


@pytest.mark.parametrize("name", ["rpp-dh", "panda"])
def test_serial_models_agree_with_pinocchio_on_the_raw_model(name: str) -> None:
    robot = MODELS[name]()
    q, qd, qdd = _states(robot, 11)
    model, data = robot.model, robot.model.createData()
    ia = robot.drive.armature_matrix(robot.dynamic_parameters[10 * robot.n_joints :])
    for k in range(q.shape[0]):
        rnea = pin.rnea(model, data, q[k], qd[k], qdd[k])
        tau = rnea + ia @ qdd[k] + robot.friction(qd[k])
        _close(robot.inverse_dynamics(q[k], qd[k], qdd[k]), tau)
        _close(robot.forward_dynamics(q[k], qd[k], tau), qdd[k], 1e-9)
        m = pin.crba(model, data, q[k])
        _close(robot.inertia(q[k]), np.triu(m) + np.triu(m, 1).T + ia, 1e-13)


def test_the_rpp_closed_form_agrees_with_pinocchio_through_the_protocol() -> None:
    arm, robot = _rpp(), _rpp_serial()
    q, qd, qdd = _states(arm, 5)
    for name in ("inertia", "gravity"):
        _close(getattr(robot, name)(q), getattr(arm, name)(q), 1e-12)
    for name in ("coriolis", "bias_torques"):
        _close(getattr(robot, name)(q, qd), getattr(arm, name)(q, qd), 1e-12)
    _close(robot.inverse_dynamics(q, qd, qdd), arm.inverse_dynamics(q, qd, qdd), 1e-12)
    ma, ha = arm.inertia_and_bias(q, qd)
    mr, hr = robot.inertia_and_bias(q, qd)
    _close(mr, ma, 1e-12)
    _close(hr, ha, 1e-12)
