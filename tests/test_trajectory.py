"""The helix: inside the workspace, speeds in the paper's range, exact derivatives."""

from __future__ import annotations

import numpy as np
import pytest

from rplik.exceptions import ParameterError, WorkspaceError
from rplik.manipulator import CylindricalManipulator
from rplik.trajectory import HelixSpec, helix


@pytest.fixture(scope="module")
def traj():  # type: ignore[no-untyped-def]
    return helix()


def test_default_helix_samples(traj) -> None:  # type: ignore[no-untyped-def]
    assert len(traj) == 20_001
    np.testing.assert_allclose(np.diff(traj.t), 1e-3, rtol=1e-9)


@pytest.mark.parametrize("geometry", ["paper", "table2"])
def test_helix_stays_inside_the_workspace(geometry: str) -> None:
    arm = CylindricalManipulator(geometry=geometry)
    traj = helix(arm)
    limits = arm.joint_limits
    assert np.all(traj.q >= limits[:, 0]) and np.all(traj.q <= limits[:, 1])
    np.testing.assert_allclose(arm.fkine(traj.q), traj.p, atol=1e-12)


def test_speeds_in_the_paper_range(traj) -> None:  # type: ignore[no-untyped-def]
    """Section 6: 0.1-1 m/s linear, 5-50 deg/s angular, outside the start/stop ramps."""
    cruise = (traj.t > 1.0) & (traj.t < 19.0)
    linear = np.linalg.norm(traj.pd[cruise], axis=1)
    assert 0.1 <= linear.min() and linear.max() <= 1.0
    angular = np.degrees(np.abs(traj.qd[:, 0]))
    assert 5.0 <= angular.max() <= 50.0
    # starts and ends at rest
    np.testing.assert_allclose(traj.pd[[0, -1]], 0, atol=1e-15)
    np.testing.assert_allclose(traj.qd[[0, -1]], 0, atol=1e-12)


@pytest.mark.parametrize("ramp", [0.0, 1.0, 3.0])
def test_analytic_derivatives_match_finite_differences(ramp: float) -> None:
    traj = helix(duration=12.0, rate_hz=2000.0, ramp=ramp)
    dt = traj.t[1] - traj.t[0]
    for x, xd, xdd in ((traj.p, traj.pd, traj.pdd), (traj.q, traj.qd, traj.qdd)):
        fd = (x[2:] - x[:-2]) / (2 * dt)
        np.testing.assert_allclose(xd[1:-1], fd, atol=2e-6)
        fdd = (xd[2:] - xd[:-2]) / (2 * dt)
        np.testing.assert_allclose(xdd[1:-1], fdd, atol=5e-5 if ramp else 2e-6)


def test_helix_geometry(traj) -> None:  # type: ignore[no-untyped-def]
    spec = HelixSpec()
    horizontal = np.hypot(traj.p[:, 0] - spec.centre[0], traj.p[:, 1] - spec.centre[1])
    np.testing.assert_allclose(horizontal, spec.radius, rtol=1e-12)
    assert traj.p[-1, 2] - traj.p[0, 2] == pytest.approx(spec.pitch * spec.turns)


def test_to_frame_uses_the_log_schema(traj) -> None:  # type: ignore[no-untyped-def]
    frame = traj.to_frame()
    assert frame.index.name == "t_s"
    assert {"px_m", "q1_rad", "q2_m", "q3_m", "qd1_rad_s", "qdd3_m_s2"} <= set(frame.columns)
    np.testing.assert_array_equal(frame["q1_rad"].to_numpy(), traj.q[:, 0])


def test_helix_outside_the_workspace_is_refused() -> None:
    with pytest.raises(WorkspaceError, match="outside the workspace"):
        helix(radius=0.8)


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"radius": -0.1}, "'radius'"),
        ({"duration": 0.0}, "'duration'"),
        ({"ramp": 15.0}, "'ramp'"),
        ({"centre": (0.0, 0.8)}, "'centre'"),
        ({"rate_hz": 0.1, "duration": 10.0}, "at least 10 samples"),
    ],
)
def test_bad_helix_parameters(kwargs: dict, fragment: str) -> None:
    with pytest.raises(ValueError, match=fragment):
        HelixSpec(**kwargs)
    with pytest.raises(ParameterError):
        helix(spec=HelixSpec(), radius=0.1)
