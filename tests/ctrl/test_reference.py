"""ReferenceSpline: the samples at their times, no rounding residue at rest (issue 24).

The defect it fixes: the adaptive loop's last command moved by 63 % between two SciPy releases
because a plain CubicSpline returned a velocity of -2.5e-24 instead of 0 at the last knot, and
the feedforward's Coulomb friction took its sign (docs/explanations/tolerances.md).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.interpolate import CubicSpline

from rplik.ctrl import ReferenceSpline
from rplik.ctrl.reference import ROUNDING_ULPS
from rplik.exceptions import NonFiniteError, ParameterError, ShapeError
from rplik.trajectory import helix

VALUES = arrays(np.float64, st.tuples(st.integers(4, 30), st.integers(1, 3)),
                elements=st.floats(-1e3, 1e3))  # fmt: skip


@given(VALUES, st.floats(1e-4, 10.0))
@settings(max_examples=100, deadline=None)
def test_the_samples_come_back_exactly_at_their_times(values, dt):
    t = dt * np.arange(values.shape[0])
    ref = ReferenceSpline(t, values)
    np.testing.assert_array_equal(ref(t), values)
    np.testing.assert_array_equal(ref(t[-1]), values[-1])  # a scalar time: one row
    between = 0.5 * (t[1:] + t[:-1])
    plain = CubicSpline(t, values, axis=0)(between)
    floor = ROUNDING_ULPS * np.finfo(float).eps * np.abs(values).max(axis=0)
    got = ref(between)
    np.testing.assert_array_equal(got, np.where(np.abs(plain) < floor, 0.0, plain))


def test_a_plain_spline_leaves_a_residue_at_the_end_of_a_helix_and_this_one_does_not():
    """Between knots a spline's value is its interpolation, not a residue: only rounding is cut."""
    tr = helix(duration=3.0, rate_hz=1000.0)
    samples = np.hstack([tr.q, tr.qd, tr.qdd])
    assert np.all(samples[-1, 3:] == 0.0)  # the helix ends at rest
    plain = CubicSpline(tr.t, samples, axis=0)(tr.t[-1])
    assert np.any(plain[3:] != 0.0)  # the defect: the test can tell
    np.testing.assert_array_equal(ReferenceSpline(tr.t, samples)(tr.t[-1]), samples[-1])


def test_snapping_to_a_knot():
    t = np.linspace(0.0, 1.0, 5)
    v = np.column_stack([t**2])
    ref = ReferenceSpline(t, v, snap=1e-6)
    assert float(ref(0.5 + 5e-7)[0]) == 0.25
    assert float(ref(0.5 + 5e-6)[0]) != 0.25


def test_bad_arguments_are_named():
    with pytest.raises(ParameterError, match="'t'"):
        ReferenceSpline([0.0, 0.0, 1.0], np.zeros((3, 1)))
    with pytest.raises(ShapeError, match="'values'"):
        ReferenceSpline([0.0, 1.0, 2.0], np.zeros((2, 1)))
    with pytest.raises(NonFiniteError, match="'values'"):
        ReferenceSpline([0.0, 1.0], [[np.nan], [1.0]])
