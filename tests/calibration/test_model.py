"""The error model: nominal forward kinematics, exact nonlinear model, analytic Jacobians."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rplik.calibration import CalibrationModel, Measurements, random_configurations, residuals
from rplik.exceptions import ParameterError, ShapeError

ROBOTS = ["ur10", "panda", "rpp", "tiago"]


@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.parametrize("convention", ["auto", "origin"])
def test_nominal_model_is_the_robots_forward_kinematics(request, name, convention) -> None:  # type: ignore[no-untyped-def]
    robot = request.getfixturevalue(name)
    model = CalibrationModel(robot, convention=convention)
    q = random_configurations(robot, 8, seed=1)
    got = model.tool_pose(np.zeros(len(model.names)), q)
    np.testing.assert_allclose(got, robot.pose(q), rtol=0, atol=1e-12)


def test_conventions_and_names(ur10, panda, rpp) -> None:  # type: ignore[no-untyped-def]
    assert CalibrationModel(ur10).convention == "origin"
    assert CalibrationModel(panda).convention == "dh"
    names = CalibrationModel(panda).names
    assert names[:4] == ("q1.alpha", "q1.a", "q1.theta", "q1.d")  # modified DH order
    assert CalibrationModel(rpp).names[:4] == (
        "theta1.theta",
        "theta1.d",
        "theta1.a",
        "theta1.alpha",
    )
    model = CalibrationModel(ur10, markers=2, planes=1)
    assert model.n_markers == 2 and model.n_planes == 1
    assert model.names[-3:] == ("plane1.a", "plane1.b", "plane1.d")
    with pytest.raises(ParameterError, match="convention='dh' needs a robot built from a DH"):
        CalibrationModel(ur10, convention="dh")
    with pytest.raises(ParameterError, match="'nope' is not a parameter"):
        model.index("nope")
    with pytest.raises(ShapeError, match=r"shape \(n, 6\)"):
        model.tool_pose(np.zeros(len(model.names)), np.zeros((2, 5)))


def test_an_error_moves_the_frame_it_names(ur10) -> None:  # type: ignore[no-untyped-def]
    """Closed forms: base.z shifts every pose by its value; an offset turns its joint."""
    model = CalibrationModel(ur10)
    q = random_configurations(ur10, 5, seed=2)
    d = np.zeros(len(model.names))
    d[model.index("base.z")] = 0.25
    shift = model.tool_pose(d, q)[:, :3, 3] - ur10.fkine(q)
    np.testing.assert_allclose(shift, np.tile([0, 0, 0.25], (5, 1)), atol=1e-15)
    d = np.zeros(len(model.names))
    d[model.index("elbow_joint.offset")] = 0.1
    q2 = q.copy()
    q2[:, 2] += 0.1
    np.testing.assert_allclose(model.tool_pose(d, q), ur10.pose(q2), atol=1e-14)


def _fd_check(model: CalibrationModel, meas: Measurements, delta: np.ndarray) -> None:
    res = residuals(model, meas, delta)
    assert res.J is not None
    h = 1e-6
    fd = np.empty_like(res.J)
    for i in range(len(model.names)):
        dp, dm = delta.copy(), delta.copy()
        dp[i] += h
        dm[i] -= h
        fd[:, i] = (
            residuals(model, meas, dp, jacobian=False).r
            - residuals(model, meas, dm, jacobian=False).r
        ) / (2 * h)
    # central differences: O(h^2) truncation, O(eps |r| / h) rounding; J entries reach 1e3
    np.testing.assert_allclose(res.J, fd, rtol=0, atol=1e-5)


@pytest.mark.parametrize("name", ROBOTS)
def test_jacobian_is_the_derivative_of_the_residuals(request, name) -> None:  # type: ignore[no-untyped-def]
    robot = request.getfixturevalue(name)
    markers = np.array([[0.05, 0.0, 0.1], [0.0, -0.04, 0.12]])
    model = CalibrationModel(robot, markers=markers, planes=np.array([[0.1, 0.2, 1.0, 0.4]]))
    rng = np.random.default_rng(3)
    delta = rng.normal(0, 0.01, len(model.names))
    q = random_configurations(robot, 6, seed=4)
    ev = model.evaluate(delta, q, jacobian=False)
    rot = np.array([t[:3, :3] @ pin.exp3(rng.normal(0, 0.05, 3)) for t in ev.tool])
    meas = Measurements(
        q,
        robot.joint_names,
        positions=ev.points + rng.normal(0, 1e-3, ev.points.shape),
        rotations=rot,
        planes=np.array([0, -1, 0, 0, -1, 0]),
    )
    _fd_check(model, meas, delta)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), scale=st.floats(1e-4, 0.3))
def test_jacobian_holds_at_any_error(ur10, seed, scale) -> None:  # type: ignore[no-untyped-def]
    """Each column is one screw of the exact model, at any value of the errors."""
    model = CalibrationModel(ur10, markers=np.array([[0.1, 0.0, 0.05]]))
    rng = np.random.default_rng(seed)
    delta = rng.normal(0, scale, len(model.names))
    q = random_configurations(ur10, 3, seed=seed)
    ev = model.evaluate(delta, q, jacobian=False)
    meas = Measurements(q, ur10.joint_names, positions=ev.points, rotations=ev.tool[:, :3, :3])
    _fd_check(model, meas, delta)


def test_placements_compose_to_the_forward_kinematics(tiago) -> None:  # type: ignore[no-untyped-def]
    """The transforms the URDF export writes reproduce the model (offsets folded in)."""
    model = CalibrationModel(tiago, markers=2)
    rng = np.random.default_rng(5)
    delta = rng.normal(0, 0.02, len(model.names))
    q = random_configurations(tiago, 4, seed=6)
    pl = model.placements(delta)
    for k in range(len(q)):
        t = pl["base"].copy()
        for j, name in enumerate(model.joint_names):
            motion = np.eye(4)
            axis = model.axes[j]
            if model.revolute[j]:
                motion[:3, :3] = pin.exp3(axis * q[k, j])
            else:
                motion[:3, 3] = axis * q[k, j]
            t = t @ pl[name] @ motion
        t = t @ pl["tool"]
        np.testing.assert_allclose(t, model.tool_pose(delta, q[k : k + 1])[0], atol=1e-12)
        pts = t[:3, :3] @ pl["markers"].T + t[:3, 3:4]
        np.testing.assert_allclose(pts.T, model.marker_points(delta, q[k : k + 1])[0], atol=1e-12)
