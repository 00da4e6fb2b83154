"""Dynamics against an independent rigid-body engine: Pinocchio (test-only dependency).

The arm is rebuilt in Pinocchio from nothing but ``arm.links`` (mass, centre of
mass, inertia in each link's standard-DH frame), the DH geometry and ``g``.
"""

from __future__ import annotations

import numpy as np
import pytest

from rplik.manipulator import CylindricalManipulator

from .conftest import random_arm, random_states

pin = pytest.importorskip("pinocchio")


def rx(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def to_pinocchio(arm: CylindricalManipulator):  # type: ignore[no-untyped-def]
    """Build the Pinocchio model of ``arm`` from its DH table and links."""
    model = pin.Model()
    model.gravity = pin.Motion(np.array([0, 0, -arm.g, 0, 0, 0]))

    def inertia(link, placement):  # type: ignore[no-untyped-def]
        return pin.Inertia(link.mass, np.array(link.com), np.array(link.inertia)).se3Action(
            placement
        )

    h, a, b = arm.base_height, arm.a2, arm.d3_offset
    link1, link2, link3 = arm.links
    # Joint 1 rotates about z0; DH frame 1 sits h above the joint frame.
    j1 = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "theta1")
    model.appendBodyToJoint(
        j1, inertia(link1, pin.SE3(np.eye(3), np.array([0, 0, h]))), pin.SE3.Identity()
    )
    # Joint 2 slides along z1; DH frame 2 = joint frame * Tx(a2) Rx(-pi/2).
    j2 = model.addJoint(j1, pin.JointModelPZ(), pin.SE3(np.eye(3), np.array([0, 0, h])), "d2")
    frame2 = pin.SE3(rx(-np.pi / 2), np.array([a, 0, 0]))
    model.appendBodyToJoint(j2, inertia(link2, frame2), pin.SE3.Identity())
    # Joint 3 slides along z2, offset b; its joint frame is DH frame 3.
    j3 = model.addJoint(
        j2, pin.JointModelPZ(), frame2 * pin.SE3(np.eye(3), np.array([0, 0, b])), "d3"
    )
    model.appendBodyToJoint(j3, inertia(link3, pin.SE3.Identity()), pin.SE3.Identity())
    return model, model.createData()


@pytest.mark.parametrize("geometry", ["paper", "table2"])
@pytest.mark.parametrize("seed", range(5))
def test_dynamics_match_pinocchio(geometry: str, seed: int) -> None:
    rng = np.random.default_rng(seed)
    arm = random_arm(rng, geometry)
    model, data = to_pinocchio(arm)
    q, qd, qdd = random_states(rng, 10)
    for k in range(len(q)):
        tau_ref = pin.rnea(model, data, q[k], qd[k], qdd[k]).copy()
        m_ref = pin.crba(model, data, q[k]).copy()
        m_ref = np.triu(m_ref) + np.triu(m_ref, 1).T
        g_ref = pin.computeGeneralizedGravity(model, data, q[k]).copy()
        cqd_ref = pin.rnea(model, data, q[k], qd[k], np.zeros(3)) - g_ref
        scale = max(1.0, np.abs(tau_ref).max())
        np.testing.assert_allclose(
            arm.inverse_dynamics(q[k], qd[k], qdd[k]), tau_ref, rtol=1e-9, atol=1e-9 * scale
        )
        np.testing.assert_allclose(
            arm.inertia(q[k]), m_ref, rtol=1e-9, atol=1e-9 * np.abs(m_ref).max()
        )
        np.testing.assert_allclose(arm.gravity(q[k]), g_ref, rtol=1e-9, atol=1e-9 * scale)
        np.testing.assert_allclose(
            arm.coriolis(q[k], qd[k]) @ qd[k], cqd_ref, rtol=1e-9, atol=1e-9 * scale
        )


def test_default_arm_matches_pinocchio_forward_dynamics(rng: np.random.Generator) -> None:
    arm = CylindricalManipulator()
    model, data = to_pinocchio(arm)
    q, qd, _ = random_states(rng, 10)
    tau = rng.uniform(-50, 400, size=(10, 3))
    qdd = arm.forward_dynamics(q, qd, tau)
    for k in range(len(q)):
        ref = pin.aba(model, data, q[k], qd[k], tau[k])
        np.testing.assert_allclose(qdd[k], ref, rtol=1e-9, atol=1e-9)
