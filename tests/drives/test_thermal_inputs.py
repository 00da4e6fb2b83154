"""The motor's temperature input and the controller's rotor-resistance input."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rplik.drives import foc_controller, induction_motor, load_motor, resistances_at
from rplik.exceptions import ParameterError

M = load_motor("Imc112M04")


@settings(max_examples=40, deadline=None)
@given(st.floats(-20.0, 150.0), st.lists(st.floats(-2.0, 2.0), min_size=5, max_size=5))
def test_the_temperature_input_is_the_record_at_that_temperature(temp, x):
    x = np.array(x)
    u = np.array([300.0, 20.0, 314.0, 1.5])
    heated = induction_motor(M, temperature_input=True)
    fixed = induction_motor(M.at_temperature(temp))
    np.testing.assert_allclose(
        heated.dynamics(0.0, x, np.r_[u, temp]), fixed.dynamics(0.0, x, u), rtol=1e-13, atol=1e-12
    )
    assert resistances_at(M, temp) == (M.at_temperature(temp).Rs, M.at_temperature(temp).Rr)


def test_a_record_without_temperature_data_gets_no_temperature_input():
    with pytest.raises(ParameterError, match="temperature"):
        induction_motor(load_motor("IM_5HP_400V_50Hz"), temperature_input=True)


@pytest.mark.parametrize("mode", ["torque", "speed"])
def test_the_rotor_resistance_input_replaces_the_records(mode, rng):
    plain = foc_controller(M, mode=mode)
    adaptive = foc_controller(M, mode=mode, rotor_resistance_input=True)
    assert adaptive.input_labels == [*plain.input_labels, "Rr_hat"]
    for _ in range(5):
        x = rng.normal(size=plain.nstates)
        x[0] = abs(x[0]) + 0.5
        u = np.array([rng.uniform(-10, 10), 5.0, rng.uniform(-8, 8), rng.uniform(0, 150)])
        assert np.array_equal(adaptive.dynamics(0.0, x, np.r_[u, M.Rr]), plain.dynamics(0.0, x, u))
        assert np.array_equal(adaptive.output(0.0, x, np.r_[u, M.Rr]), plain.output(0.0, x, u))
        # another Rr: the controller of that record, its current PI's integral terms aside
        other = foc_controller(dataclasses.replace(M, Rr=1.3 * M.Rr), mode=mode)
        x[1:3] = 0.0
        np.testing.assert_allclose(
            adaptive.output(0.0, x, np.r_[u, 1.3 * M.Rr]), other.output(0.0, x, u), rtol=1e-12
        )
