"""Kinematics: FK/IK identities, Jacobians against finite differences, workspace errors."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from rplik.exceptions import NonFiniteError, ShapeError, WorkspaceError
from rplik.manipulator import CylindricalManipulator

GEOMETRIES = ("paper", "table2")
ARMS = {name: CylindricalManipulator(geometry=name) for name in GEOMETRIES}

theta = st.floats(-np.pi + 1e-9, np.pi - 1e-9)
d2 = st.floats(0.0, 0.79)
d3 = st.floats(0.0, 0.90)


@pytest.mark.parametrize("geometry", GEOMETRIES)
@settings(max_examples=200, deadline=None)
@given(t=theta, b=d2, c=d3)
@example(t=3.141592652589793, b=0.0, c=1e-9)  # the IK's joint 1 comes back as -pi
def test_ik_of_fk_is_identity(geometry: str, t: float, b: float, c: float) -> None:
    arm = ARMS[geometry]
    q = np.array([t, b, c])
    # For Table 2, d3 = sqrt(px² + py² - a2²) is ill-conditioned at d3 -> 0: a rounding
    # error e in the radius becomes sqrt(2 a2 e) ~ 1e-9 m there (a property of the geometry).
    atol = 1e-7 if geometry == "table2" and c < 1e-3 else 1e-12
    got = arm.ikine(arm.fkine(q))
    # joint 1 is an angle: within atol of pi, its error may carry it to the other side, -pi
    # (hypothesis found theta = pi - 1e-9 with d3 = 1e-9 on Table 2); compare it modulo 2 pi
    turn = np.angle(np.exp(1j * (got[0] - q[0])))
    assert abs(turn) <= atol
    np.testing.assert_allclose(got[1:], q[1:], rtol=0, atol=atol)


@pytest.mark.parametrize("geometry", GEOMETRIES)
@settings(max_examples=200, deadline=None)
@given(
    angle=st.floats(-np.pi, np.pi),
    radius_fraction=st.floats(0.0, 1.0),
    height_fraction=st.floats(0.0, 1.0),
)
def test_fk_of_ik_is_identity(
    geometry: str, angle: float, radius_fraction: float, height_fraction: float
) -> None:
    arm = ARMS[geometry]
    # Sample the workspace itself: the horizontal radius of the tip spans
    # sqrt((d3 + b)² + a2²) for d3 in the joint-3 limits.
    low = np.hypot(arm.joint_limits[2, 0] + arm.d3_offset, arm.a2)
    high = np.hypot(arm.joint_limits[2, 1] + arm.d3_offset, arm.a2)
    rho = low + radius_fraction * (high - low)
    z = arm.base_height + height_fraction * 0.79
    p = np.array([rho * np.cos(angle), rho * np.sin(angle), z])
    np.testing.assert_allclose(arm.fkine(arm.ikine(p)), p, rtol=0, atol=1e-12)


def test_paper_geometry_matches_eq5_and_corrected_eq6() -> None:
    arm = ARMS["paper"]
    t, b, c = 0.7, 0.3, 0.2
    expected = [-np.sin(t) * (c + 0.35), np.cos(t) * (c + 0.35), 0.245 + b]
    np.testing.assert_allclose(arm.fkine([t, b, c]), expected, atol=1e-15)
    px, py, _ = expected
    # The paper's Eq. 6 read as atan2(y=px, x=py) gives -theta1; rplik's is atan2(-px, py).
    assert np.isclose(np.arctan2(px, py), -t)
    assert np.isclose(arm.ikine(expected)[0], t)


def test_table2_geometry_matches_errata() -> None:
    arm = ARMS["table2"]
    t, b, c = -1.1, 0.5, 0.6
    expected = [0.11 * np.cos(t) - c * np.sin(t), 0.11 * np.sin(t) + c * np.cos(t), 0.245 + b]
    np.testing.assert_allclose(arm.fkine([t, b, c]), expected, atol=1e-15)


@pytest.mark.parametrize("geometry", GEOMETRIES)
def test_jacobian_matches_finite_differences(geometry: str, rng: np.random.Generator) -> None:
    arm = ARMS[geometry]
    qs = rng.uniform([-3, 0, 0], [3, 0.79, 0.9], size=(20, 3))
    jac = arm.jacobian(qs)
    h = 1e-6
    for k in range(3):
        step = np.zeros(3)
        step[k] = h
        numeric = (arm.fkine(qs + step) - arm.fkine(qs - step)) / (2 * h)
        np.testing.assert_allclose(jac[:, :, k], numeric, rtol=0, atol=1e-8)


def test_paper_geometry_jacobian_matches_errata() -> None:
    t, d3 = 0.4, 0.25
    c, s = np.cos(t), np.sin(t)
    expected = [[-(d3 + 0.35) * c, 0, -s], [-(d3 + 0.35) * s, 0, c], [0, 1, 0]]
    np.testing.assert_allclose(ARMS["paper"].jacobian([t, 0.1, d3]), expected, atol=1e-15)


@pytest.mark.parametrize("geometry", GEOMETRIES)
def test_geometric_jacobian_angular_part(geometry: str, rng: np.random.Generator) -> None:
    arm = ARMS[geometry]
    qs = rng.uniform([-3, 0, 0], [3, 0.79, 0.9], size=(5, 3))
    jac = arm.geometric_jacobian(qs)
    assert jac.shape == (5, 6, 3)
    np.testing.assert_array_equal(jac[:, :3], arm.jacobian(qs))
    np.testing.assert_array_equal(
        jac[:, 3:], np.broadcast_to([[0, 0, 0], [0, 0, 0], [1, 0, 0]], (5, 3, 3))
    )


def test_trajectories_vectorise_like_single_configurations(rng: np.random.Generator) -> None:
    arm = ARMS["paper"]
    qs = rng.uniform([-3, 0, 0], [3, 0.79, 0.9], size=(7, 3))
    for method in (arm.fkine, arm.jacobian, arm.geometric_jacobian):
        batch = method(qs)
        for i in range(len(qs)):
            np.testing.assert_array_equal(batch[i], method(qs[i]))


@pytest.mark.parametrize(
    ("target", "fragment"),
    [
        ([0.0, 0.5, 0.1], "joint-2 limits"),  # pz below the base: d2 < 0
        ([0.0, 0.5, 1.2], "pz = 1.2"),  # too high
        ([0.0, 1.5, 0.5], "joint-3 limits"),  # too far out
        ([0.0, 0.2, 0.5], "d3 from the radius"),  # inside the 0.35 m dead zone
    ],
)
def test_unreachable_targets_raise_workspace_error(target: list[float], fragment: str) -> None:
    with pytest.raises(WorkspaceError, match="outside") as info:
        ARMS["paper"].ikine(target)
    assert fragment in str(info.value)


def test_workspace_error_names_the_row() -> None:
    arm = ARMS["paper"]
    targets = arm.fkine([[0, 0.1, 0.1], [0.5, 0.2, 0.3]])
    targets = np.vstack([targets, [[0.0, 0.5, 5.0]]])
    with pytest.raises(WorkspaceError, match="Target row 2"):
        arm.ikine(targets)


def test_table2_target_inside_the_a2_circle_is_refused() -> None:
    with pytest.raises(WorkspaceError, match="below a2"):
        ARMS["table2"].ikine([0.05, 0.0, 0.5])


def test_joint_limits_restrict_theta1() -> None:
    arm = CylindricalManipulator(joint_limits=[[-1, 1], [0, 0.79], [0, 0.9]])
    with pytest.raises(WorkspaceError, match="joint-1 limits"):
        arm.ikine(arm.replace(joint_limits=[[-4, 4], [0, 0.79], [0, 0.9]]).fkine([2.0, 0.1, 0.1]))


@pytest.mark.parametrize(
    ("args", "error", "fragment"),
    [
        (([1.0, 2.0],), ShapeError, r"shape \(3,\)"),
        (([[1.0, 2.0, 3.0, 4.0]],), ShapeError, r"shape \(n, 3\)"),
        (([0.0, np.nan, 0.3],), NonFiniteError, "must be finite"),
        ((["a", "b", "c"],), ShapeError, "array of numbers"),
    ],
)
def test_bad_joint_input_is_refused(args: tuple, error: type, fragment: str) -> None:
    with pytest.raises(error, match=fragment):
        ARMS["paper"].fkine(*args)
    with pytest.raises(error, match="'p'"):
        ARMS["paper"].ikine(*args)


@pytest.mark.parametrize("geometry", GEOMETRIES)
def test_ikine_motion_matches_differentiated_fkine(geometry: str) -> None:
    arm = ARMS[geometry]
    t = np.linspace(0, 2, 2001)
    q_true = np.column_stack(
        [0.5 * np.sin(1.3 * t), 0.4 + 0.2 * np.sin(t), 0.5 + 0.3 * np.cos(2 * t)]
    )
    qd_true = np.column_stack([0.65 * np.cos(1.3 * t), 0.2 * np.cos(t), -0.6 * np.sin(2 * t)])
    qdd_true = np.column_stack([-0.845 * np.sin(1.3 * t), -0.2 * np.sin(t), -1.2 * np.cos(2 * t)])
    p = arm.fkine(q_true)
    pd = np.einsum("nij,nj->ni", arm.jacobian(q_true), qd_true)
    h = 1e-5
    pdd = (
        np.einsum("nij,nj->ni", arm.jacobian(q_true + h * qd_true), qd_true)
        - np.einsum("nij,nj->ni", arm.jacobian(q_true - h * qd_true), qd_true)
    ) / (2 * h) + np.einsum("nij,nj->ni", arm.jacobian(q_true), qdd_true)
    q, qd, qdd = arm.ikine_motion(p, pd, pdd)
    np.testing.assert_allclose(q, q_true, atol=1e-12)
    np.testing.assert_allclose(qd, qd_true, atol=1e-10)
    np.testing.assert_allclose(qdd, qdd_true, atol=1e-7)
