"""A plain threshold alarm on an estimator's innovations, polled by a controller.

:class:`ThresholdDetector` follows the change-detector protocol of rplik's estimators
(``update(innovation, variance) -> bool``, ``alarm``, ``alarm_index``, ``statistic``,
``reset()``), the protocol of the CUSUM detector of :mod:`rplik.filters`, so either can sit in
the adaptive loop of :mod:`rplik.ctrl.adaptive`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike
from scipy.stats import chi2

from rplik._jit import law_kernel
from rplik._validation import check_int, check_positive
from rplik.exceptions import ParameterError, ShapeError

__all__ = ["ThresholdDetector"]


@law_kernel
def _normalised_square(e, s):  # type: ignore[no-untyped-def]
    """``eᵀ S⁻¹ e`` by Gaussian elimination with partial pivoting (LAPACK's ``gesv``); -1 if
    ``S`` is singular (an exact zero pivot, where ``numpy.linalg.solve`` raises). One compiled
    call instead of numpy's solve and its Python overhead, at each sample; NaN in, NaN out."""
    r = e.shape[0]
    a = s.copy()
    b = e.copy()
    for c in range(r):
        p = c
        for i in range(c + 1, r):
            if abs(a[i, c]) > abs(a[p, c]):
                p = i
        if a[p, c] == 0.0:
            return -1.0
        if p != c:
            for j in range(r):
                a[c, j], a[p, j] = a[p, j], a[c, j]
            b[c], b[p] = b[p], b[c]
        for i in range(c + 1, r):
            f = a[i, c] / a[c, c]
            for j in range(c + 1, r):
                a[i, j] -= f * a[c, j]
            b[i] -= f * b[c]
    nu = 0.0
    for c in range(r - 1, -1, -1):
        x = b[c]
        for j in range(c + 1, r):
            x -= a[c, j] * b[j]
        b[c] = x / a[c, c]
        nu += e[c] * b[c]
    return nu


class ThresholdDetector:
    r"""Alarm when the normalised innovation stays above a threshold for ``count`` samples.

    With innovation ``e_k`` (``r`` values) and its predicted covariance ``S_k``, the statistic is
    the normalised innovation squared ``ν_k = e_kᵀ S_k⁻¹ e_k`` (χ² with ``r`` degrees of freedom
    when the innovations are white and Gaussian with covariance ``S_k``). An alarm is raised on
    the ``count``-th consecutive sample with ``ν_k > threshold``.

    Parameters
    ----------
    threshold : float
        Level ``h`` of ``ν`` (dimensionless, > 0).
    count : int, default 1
        Consecutive samples above ``h`` needed for an alarm (>= 1).

    Attributes
    ----------
    alarm : bool
        True from the sample an alarm is raised until :meth:`reset`.
    alarm_index : int or None
        Index (0-based count of :meth:`update` calls since the last reset) of that sample.
    statistic : float
        The last ``ν_k`` (NaN before the first update).
    run : int
        Current number of consecutive samples above the threshold.

    Notes
    -----
    For white Gaussian innovations with the stated covariance, each sample exceeds ``h`` with
    probability ``p = P(χ²_r > h)`` and the mean number of samples to a false alarm (the
    in-control average run length) is ``ARL0 = (1 - p^m) / ((1 - p) p^m)`` with ``m = count``
    (:meth:`arl0`). In a closed loop the innovations of filtered signals are correlated over
    a few filter time constants, so ``count`` should span them; the stated ARL0 is then a bound
    from the white case, and the false-alarm rate of a given loop is what its tests measure.

    Examples
    --------
    >>> det = ThresholdDetector(9.0, count=2)
    >>> [det.update([0.5], 1.0), det.update([4.0], 1.0), det.update([4.0], 1.0)]
    [False, False, True]
    >>> det.alarm, det.alarm_index, det.statistic
    (True, 2, 16.0)
    >>> round(ThresholdDetector.arl0(9.0, 1, dim=1))
    370
    """

    def __init__(self, threshold: float, *, count: int = 1) -> None:
        self._threshold = check_positive(threshold, "threshold", "ThresholdDetector")
        self._count = check_int(count, "count", "ThresholdDetector", minimum=1)
        self.reset()

    @property
    def threshold(self) -> float:
        """The level ``h`` (read-only)."""
        return self._threshold

    @property
    def count(self) -> int:
        """Consecutive samples above ``h`` for an alarm (read-only)."""
        return self._count

    def get_params(self) -> dict[str, float | int]:
        """The constructor parameters by name."""
        return {"threshold": self._threshold, "count": self._count}

    def __repr__(self) -> str:
        return f"ThresholdDetector(threshold={self._threshold:g}, count={self._count})"

    def reset(self) -> None:
        """Clear the alarm and the run; the sample counter restarts at 0."""
        self.alarm = False
        self.alarm_index: int | None = None
        self.statistic = math.nan
        self.run = 0
        self._k = 0

    @staticmethod
    def arl0(threshold: float, count: int, *, dim: int) -> float:
        """In-control average run length (samples) for white Gaussian innovations of ``dim``."""
        p = float(chi2.sf(threshold, dim))
        if p == 0.0:
            return math.inf
        pm = p**count
        return (1.0 - pm) / ((1.0 - p) * pm)

    def update(self, innovation: ArrayLike, variance: ArrayLike) -> bool:
        """Take one innovation; True on the sample an alarm is raised.

        Parameters
        ----------
        innovation : array_like, shape (r,) or scalar
            ``e_k = z_k - H_k x_{k-1}``, in the measurement's units.
        variance : float, array_like (r,) or (r, r)
            Its predicted covariance ``S_k`` (a scalar for all components, a diagonal, or the
            matrix), in the measurement's units squared; positive (definite).

        Returns
        -------
        bool

        Raises
        ------
        ShapeError, ParameterError
            On mismatched shapes or a non-positive variance (the detector is left as it was).
        """
        e = np.atleast_1d(np.asarray(innovation, dtype=float))
        s = np.asarray(variance, dtype=float)
        if e.ndim != 1:
            raise ShapeError(
                "The 'innovation' argument of ThresholdDetector.update must be 1-D. "
                f"Got shape {e.shape} instead."
            )
        if s.ndim == 2:
            if s.shape != (e.size, e.size):
                raise ShapeError(
                    "The 'variance' argument of ThresholdDetector.update must have shape "
                    f"{(e.size, e.size)}. Got shape {s.shape} instead."
                )
            nu = _normalised_square(np.ascontiguousarray(e), np.ascontiguousarray(s))
            if nu < 0.0:  # the flag of a singular S
                raise ParameterError(
                    "The 'variance' argument of ThresholdDetector.update must be positive definite."
                )
        else:
            if s.ndim == 1 and s.shape != e.shape:
                raise ShapeError(
                    "The 'variance' argument of ThresholdDetector.update must have shape "
                    f"{e.shape}. Got shape {s.shape} instead."
                )
            if s.ndim > 2 or np.any(~(s > 0)):
                raise ParameterError(
                    "The 'variance' argument of ThresholdDetector.update must be positive. "
                    f"Got {s.tolist()} instead."
                )
            nu = float(np.sum(e * e / s))
        if not math.isfinite(nu):
            raise ParameterError("ThresholdDetector.update needs finite innovations and variances.")
        self.statistic = nu
        k = self._k
        self._k += 1
        self.run = self.run + 1 if nu > self._threshold else 0
        if not self.alarm and self.run >= self._count:
            self.alarm, self.alarm_index = True, k
            return True
        return False
