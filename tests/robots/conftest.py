"""Robot models shared by the tests of rplik.robots (Pinocchio is in the test extra)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pinocchio")

from rplik.robots import SerialManipulator

PANDA_FINGERS = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}


@pytest.fixture(scope="session")
def panda() -> SerialManipulator:
    """The Panda of example-robot-data, fingers locked, viscous + Coulomb + offset friction."""
    return SerialManipulator.from_urdf("panda", locked_joints=PANDA_FINGERS)


def random_states(rng: np.random.Generator, n: int, nj: int):  # type: ignore[no-untyped-def]
    return (
        rng.uniform(-2.5, 2.5, size=(n, nj)),
        rng.uniform(-2, 2, size=(n, nj)),
        rng.uniform(-5, 5, size=(n, nj)),
    )
