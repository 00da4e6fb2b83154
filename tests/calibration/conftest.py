"""Robots and simulated data shared by the tests of rplik.calibration (Pinocchio needed)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pinocchio")

from rplik import CylindricalManipulator
from rplik.calibration import (
    CalibrationModel,
    identifiable_parameters,
    random_configurations,
    simulate_measurements,
)
from rplik.robots import SerialManipulator
from rplik.robots.tables import panda_dh, rpp_dh

TIAGO_LOCKS = {
    "head_1_joint": 0.0,
    "head_2_joint": 0.0,
    "wheel_left_joint": 0.0,
    "wheel_right_joint": 0.0,
}


@pytest.fixture(scope="session")
def ur10() -> SerialManipulator:
    """The UR10 of example-robot-data (a URDF: the "origin" convention)."""
    return SerialManipulator.from_urdf("ur10")


@pytest.fixture(scope="session")
def panda() -> SerialManipulator:
    """The Panda from its modified DH table (the "dh" convention)."""
    return SerialManipulator.from_dh(panda_dh(), "modified")


@pytest.fixture(scope="session")
def rpp() -> SerialManipulator:
    """The paper's RPP arm from its standard DH table (one revolute, two prismatic joints)."""
    rows, links = rpp_dh(CylindricalManipulator())
    return SerialManipulator.from_dh(rows, links=links)


@pytest.fixture(scope="session")
def tiago() -> SerialManipulator:
    """TIAGo of example-robot-data without its hand: torso (prismatic) and 7 arm joints."""
    # kinematics only: example-robot-data 4.0's TIAGo has an impossible arm_1_link inertia
    return SerialManipulator.from_urdf("tiago_no_hand", locked_joints=TIAGO_LOCKS, inertia="warn")


def structural(model: CalibrationModel, robot: SerialManipulator, measure: str, unknowns=None):  # type: ignore[no-untyped-def]
    """The identifiable parameters of ``measure`` data on ``model``."""
    q = random_configurations(robot, 1, seed=0)
    meas = simulate_measurements(model, np.zeros(len(model.names)), q, measure)
    return identifiable_parameters(model, meas, unknowns)
