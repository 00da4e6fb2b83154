"""Fourier excitation: exact derivatives, limits, seeded determinism, better conditioning."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rplik.exceptions import ParameterError
from rplik.identification import FourierTrajectory, design_excitation, rpp_regressor
from rplik.manipulator import CylindricalManipulator


@settings(max_examples=25, deadline=None)
@given(
    f=st.floats(0.05, 2.0),
    coef=st.lists(st.floats(-1, 1), min_size=6, max_size=6),
    t=st.floats(0, 20),
)
def test_derivatives_match_finite_differences(f, coef, t):  # type: ignore[no-untyped-def]
    traj = FourierTrajectory(f, np.reshape(coef[:3], (3, 1)), np.reshape(coef[3:], (3, 1)), [0.1])
    h = 1e-5
    q, qd, qdd = traj.evaluate([t - h, t, t + h])
    np.testing.assert_allclose((q[2] - q[0]) / (2 * h), qd[1], atol=1e-6)
    np.testing.assert_allclose((qd[2] - qd[0]) / (2 * h), qdd[1], atol=1e-5)
    # periodic
    np.testing.assert_allclose(traj.evaluate([t + traj.period])[0], q[1:2], atol=1e-9)


@pytest.mark.slow
def test_design_respects_limits_is_deterministic_and_improves_conditioning():  # type: ignore[no-untyped-def]
    arm = CylindricalManipulator()
    kw = {
        "seed": 7,
        "maxiter": 30,
        "velocity_limits": (0.8, 0.3, 0.3),
        "acceleration_limits": (1.5, 0.8, 0.8),
    }
    a, b = design_excitation(arm, **kw), design_excitation(arm, **kw)
    np.testing.assert_array_equal(a.trajectory.a, b.trajectory.a)
    assert a.condition_number < a.initial_condition_number
    q, qd, qdd = a.trajectory.evaluate(np.linspace(0, a.trajectory.period, 2001))
    lim = arm.joint_limits
    assert np.all(q >= lim[:, 0]) and np.all(q <= lim[:, 1])
    assert np.all(np.abs(qd) <= np.array([0.8, 0.3, 0.3]) * 1.02)
    assert np.all(np.abs(qdd) <= np.array([1.5, 0.8, 0.8]) * 1.02)
    # the reported number is the condition number of the stacked regressor on the design grid
    t = np.arange(200) / 200 * a.trajectory.period
    W = rpp_regressor(arm, *a.trajectory.evaluate(t)).reshape(-1, 14)
    assert np.isclose(np.linalg.cond(W), a.condition_number, rtol=1e-6)
    c = design_excitation(arm, **{**kw, "seed": 8})
    assert not np.array_equal(c.trajectory.a, a.trajectory.a)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"n_harmonics": 0}, "'n_harmonics'"),
        ({"base_frequency": -1.0}, "'base_frequency'"),
        ({"velocity_limits": (1.0, 0.0, 1.0)}, "limits"),
        ({"margin": 0.7}, "'margin'"),
    ],
)
def test_bad_design_arguments_are_named(kwargs, match):  # type: ignore[no-untyped-def]
    with pytest.raises(ParameterError, match=match):
        design_excitation(**kwargs)
