"""Physically consistent identification and the URDF export."""

from __future__ import annotations

import numpy as np
import pytest

from rplik.identification.consistent import check_physical, identify_consistent, pseudo_inertia
from rplik.identification.robot import identify_robot
from rplik.robots import SerialManipulator
from rplik.robots.urdf import write_urdf
from tests.robots.test_identify import simulated


@pytest.fixture(scope="module")
def ur5() -> SerialManipulator:
    return SerialManipulator.from_urdf(
        "ur5", friction="viscous+coulomb", drive_parameters=np.r_[np.full(6, 2.0), np.full(6, 1.0)]
    )


def test_pseudo_inertia_of_a_solid_box_and_an_impossible_one() -> None:
    # 2 kg box 0.1 x 0.2 x 0.3 m at the origin: PSD; raise XX beyond YY + ZZ: not.
    m, (a, b, c) = 2.0, (0.1, 0.2, 0.3)
    ixx, iyy, izz = m * (b**2 + c**2) / 12, m * (a**2 + c**2) / 12, m * (a**2 + b**2) / 12
    p = np.array([ixx, 0, 0, iyy, 0, izz, 0, 0, 0, m])
    assert np.linalg.eigvalsh(pseudo_inertia(p)).min() > 0
    np.testing.assert_allclose(np.diag(pseudo_inertia(p))[:3], m * np.array([a, b, c]) ** 2 / 12)
    p[0] = iyy + izz + 0.01
    assert np.linalg.eigvalsh(pseudo_inertia(p)).min() < 0


def test_check_physical_names_the_culprits(ur5: SerialManipulator) -> None:
    theta = ur5.dynamic_parameters.copy()
    assert check_physical(ur5, theta) == []
    theta[9] = -1.0  # M1
    theta[60] = -0.2  # FV1
    problems = check_physical(ur5, theta)
    assert any(p.startswith("M1 = -1 kg") for p in problems)
    assert any("shoulder_pan_joint" in p for p in problems)
    assert "FV1 = -0.2 < 0" in problems


def test_consistent_fit_of_a_physical_robot_keeps_its_base_parameters(
    ur5: SerialManipulator,
) -> None:
    log = simulated(ur5, 4, n=600, noise=0.01)
    res = identify_robot(ur5, log, cutoff_hz=None, decimate=1)
    fit = identify_consistent(res, warn=False)
    assert check_physical(ur5, fit.theta) == []
    assert fit.cost_increase < 0.05
    np.testing.assert_allclose(
        fit.beta, ur5.base_parameters, rtol=0, atol=0.05 * np.abs(ur5.base_parameters).max()
    )


def test_unphysical_plain_estimate_warns_with_the_parameter(ur5: SerialManipulator) -> None:
    # Negative viscous friction in the "true" robot: LS finds it, the consistent fit refuses it.
    bad = ur5.with_parameters(np.r_[ur5.link_parameters, np.r_[-1.0, np.full(5, 2.0)], np.ones(6)])
    log = simulated(bad, 5, n=600)
    with pytest.warns(Warning, match=r"Physically impossible estimate: FV1 = -1 < 0"):
        res = identify_robot(ur5, log, cutoff_hz=None, decimate=1)
    with pytest.warns(Warning, match=r"FV1 = -1 < 0"):
        fit = identify_consistent(res)
    assert fit.theta[60] >= -1e-9 and fit.cost_increase > 0


def test_urdf_export_loads_back_to_the_same_torques(ur5: SerialManipulator, tmp_path) -> None:  # type: ignore[no-untyped-def]
    log = simulated(ur5, 6, n=600, noise=0.05)
    fit = identify_consistent(identify_robot(ur5, log, cutoff_hz=None, decimate=1), warn=False)
    path = write_urdf(fit.robot, tmp_path / "ur5_identified.urdf")
    back = SerialManipulator.from_urdf(
        path, friction="viscous+coulomb", drive_parameters=fit.theta[60:]
    )
    rng = np.random.default_rng(2)
    q, qd, qdd = rng.uniform(-2, 2, size=(3, 25, 6))
    ref = fit.robot.inverse_dynamics(q, qd, qdd)
    np.testing.assert_allclose(
        back.inverse_dynamics(q, qd, qdd), ref, atol=1e-9 * np.abs(ref).max()
    )
    np.testing.assert_allclose(back.fkine(q), fit.robot.fkine(q), atol=1e-12)
    assert "FV1=" in path.read_text()
