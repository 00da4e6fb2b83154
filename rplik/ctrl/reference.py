"""A reference trajectory read between its samples: a cubic spline exact at the samples.

The sampled controllers and the continuous loop read the reference (positions, velocities,
accelerations, feedforward torques) at their own instants. A cubic spline evaluated at one of
its knots returns the sample only up to rounding: at the last knot the value comes from the
last piece's polynomial, ``y[n-2] + c1 h + c2 h² + c3 h³``, and at rest (a velocity that is
exactly 0 in the samples) the spline's coefficients carry rounding residues of the tridiagonal
solve, of order ``1e-24`` for a velocity of order 1. The sign of such a residue depends on the
library's arithmetic (it changed between SciPy releases), and the Coulomb friction of the
feedforward, ``sign(q̇_d)``, turns it into a full ``±F_c``: the adaptive loop's last command
moved by 63 % between two installations (issue 24).

:class:`ReferenceSpline` removes both: at a knot (within ``snap`` of the sample time) it returns
the sample itself, and a value between knots whose magnitude is below the spline's rounding
error (:data:`ROUNDING_ULPS` ulps of its column's largest sample) is 0, which it cannot be told
from. Between knots the spline is what it is: after a kink in the samples it rings, with
values well above rounding whose sign no release changes.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline

from rplik._validation import as_finite_array
from rplik.exceptions import ParameterError

__all__ = ["ROUNDING_ULPS", "ReferenceSpline"]

#: The rounding error of a spline value, in ulps of its column's largest sample: a value is a
#: weighted sum of the samples with weights of order one, each product and sum rounded once.
ROUNDING_ULPS = 64.0


class ReferenceSpline:
    """Not-a-knot cubic spline through ``values`` at ``t`` that returns the samples at ``t``.

    Parameters
    ----------
    t : array_like, shape (n,)
        Increasing sample times, s (at least 2).
    values : array_like, shape (n, m)
        Samples, one column per signal (units of the signals).
    snap : float, optional
        A query within ``snap`` seconds of a sample time reads that sample. Default: ``1e-9`` of
        the shortest sample interval.

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> v = np.column_stack([np.sin(t), np.zeros(11)])
    >>> ref = ReferenceSpline(t, v)
    >>> bool(np.all(ref(t) == v))  # the samples themselves, the last one included
    True
    >>> float(ref(0.55)[1])  # between samples of a signal at rest: exactly 0
    0.0
    """

    def __init__(self, t: ArrayLike, values: ArrayLike, snap: float | None = None) -> None:
        owner = "ReferenceSpline"
        tt = as_finite_array(t, "t", (None,), owner)
        if tt.size < 2 or np.any(np.diff(tt) <= 0.0):
            raise ParameterError(
                f"The 't' argument of {owner} must hold at least 2 increasing times."
            )
        vv = as_finite_array(values, "values", (tt.size, None), owner)
        self.t, self.values = tt, vv
        self.snap = 1e-9 * float(np.min(np.diff(tt))) if snap is None else float(snap)
        self._spline = CubicSpline(tt, vv, axis=0)
        self._floor = ROUNDING_ULPS * np.finfo(float).eps * np.max(np.abs(vv), axis=0)

    def __call__(self, t: float | ArrayLike) -> NDArray[np.float64]:
        """The reference at ``t``: ``(m,)`` for a scalar time, ``(k, m)`` for ``k`` times."""
        tq = np.asarray(t, dtype=float)
        out = np.array(self._spline(tq), dtype=float)
        out[np.abs(out) < self._floor] = 0.0
        i = np.clip(np.searchsorted(self.t, tq), 1, self.t.size - 1)
        nearest = np.where(np.abs(self.t[i - 1] - tq) <= np.abs(self.t[i] - tq), i - 1, i)
        hit = np.abs(self.t[nearest] - tq) <= self.snap
        if tq.ndim == 0:
            return self.values[int(nearest)].copy() if hit else out
        out[hit] = self.values[nearest[hit]]
        return out
