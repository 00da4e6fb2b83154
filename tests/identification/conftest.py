"""A "true" arm with every base parameter non-zero, an excitation, and simulated log files."""

from __future__ import annotations

import numpy as np
import pytest

from rplik.identification import design_excitation
from rplik.manipulator import CylindricalManipulator

#: True base parameters: ZZR, MX3R, MZ3, M2, M3, FV1-3, FC1-3 (all non-zero, physical).
TRUE_BETA = np.array([9.0, 0.4, -8.0, 12.0, 20.0, 1.5, 8.0, 6.0, 0.8, 5.0, 4.0])
TRUE_OFFSETS = np.array([0.3, -4.0, 1.5])


@pytest.fixture(scope="session")
def true_arm() -> CylindricalManipulator:
    """The paper's arm with the base parameters of :data:`TRUE_BETA`."""
    return CylindricalManipulator().with_base_parameters(TRUE_BETA)


@pytest.fixture(scope="session")
def excitation(true_arm):  # type: ignore[no-untyped-def]
    """An optimised excitation of the true arm (seeded)."""
    return design_excitation(true_arm, seed=3, maxiter=60)
