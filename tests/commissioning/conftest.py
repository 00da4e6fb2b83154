"""Simulated commissioning tests shared by the module's tests (one simulation per motor)."""

from __future__ import annotations

from functools import cache

import pytest

from rplik.commissioning import SimulatedTests, motor_under_test, simulate_tests

#: The representative subset of the fast loop: the smallest and the largest catalogue preset,
#: and a Haumer record (its leakage split is not the convention's).
REPRESENTATIVE = ("IM_5HP_400V_50Hz", "IM_200HP_460V_60Hz", "Imc132M04")


@cache
def simulated(name: str) -> SimulatedTests:
    """The default test sequence of a shipped motor, simulated once per session."""
    return simulate_tests(motor_under_test(name))


@pytest.fixture(scope="session")
def imc112() -> SimulatedTests:
    return simulated("Imc112M04")
