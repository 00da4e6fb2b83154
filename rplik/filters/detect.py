"""Online change detection on an estimator's innovations: a two-sided CUSUM a controller polls.

Under no change, an estimator's innovation ``e_k = z_k - H_k x_{k-1}`` divided by the square
root of its predicted variance ``S_k = σ² (1 + H_k P H_kᵀ)`` is ``N(0, 1)`` and independent
from sample to sample. A parameter step adds a mean ``H_k Δθ`` to it. Page's two-sided CUSUM
of the standardised innovations ``u_k``::

    g⁺_k = max(0, g⁺_{k-1} + u_k - ν)      g⁻_k = max(0, g⁻_{k-1} - u_k - ν)
    alarm when max(g⁺_k, g⁻_k) > h

is tuned by the drift ``ν`` (half the shift, in standard deviations, it is quickest for) and the
threshold ``h``, chosen here for a stated in-control average run length ``ARL0`` (mean number of
samples to a false alarm) with Siegmund's approximation (Siegmund, 1985, *Sequential Analysis*,
eq. 2.56) of the one-sided ARL for a mean ``μ`` of ``u``::

    ARL(μ) ≈ (exp(-2 Δ b) + 2 Δ b - 1) / (2 Δ²),   Δ = μ - ν,  b = h + 1.166  (b² at Δ = 0)

and ``1 / ARL₂ = 1 / ARL⁺(μ) + 1 / ARL⁻(μ)`` for the two sides (each of ``dim`` whitened
components adds its own two sides).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from rplik._validation import check_int, check_positive
from rplik.exceptions import NonFiniteError, ParameterError, ShapeError

__all__ = ["CusumDetector", "siegmund_arl"]

_RHO = 1.166  # Siegmund's overshoot correction for normal increments: 2 × 0.583


def siegmund_arl(shift: float, drift: float, threshold: float) -> float:
    """Siegmund's approximation of the one-sided CUSUM's average run length (samples).

    Parameters
    ----------
    shift : float
        Mean ``μ`` of the standardised increments (0: no change), in standard deviations.
    drift : float
        Reference value ``ν`` subtracted each sample.
    threshold : float
        Alarm threshold ``h``.

    Returns
    -------
    float
        Expected number of samples to an alarm.

    Examples
    --------
    >>> round(siegmund_arl(0.0, 0.5, 4.0))  # Montgomery's table: 336 (Markov chain, exact)
    338
    >>> round(siegmund_arl(1.0, 0.5, 4.0), 1)  # exact: 8.4
    8.3
    """
    delta = shift - drift
    b = threshold + _RHO
    if abs(delta) < 1e-9:
        return b * b
    x = 2.0 * delta * b
    if x < -700.0:  # exp overflows; the formula is exp(-x) / (2 Δ²) to double precision
        return math.inf
    return (math.exp(-x) + x - 1.0) / (2.0 * delta * delta)


class CusumDetector:
    """Two-sided CUSUM alarm on standardised innovations, tuned for a stated ``ARL0``.

    Parameters
    ----------
    drift : float, default 0.5
        Reference value ``ν`` in standard deviations of the innovation: the detector is
        quickest for mean shifts of ``2 ν``.
    arl0 : float, default 1e5
        In-control average run length in samples, in [10, 1e12] (mean number of samples to a
        false alarm, Siegmund's approximation) the threshold is chosen for; ignored when
        ``threshold`` is given.
    threshold : float, optional
        The threshold ``h`` itself (then :attr:`arl0_` reports the ARL0 it gives).
    dim : int, default 1
        Number of innovation components per sample (a vector innovation is whitened with the
        Cholesky factor of its variance; the ARL0 is that of all components together).

    Attributes
    ----------
    alarm : bool
        True from the sample an alarm is raised until :meth:`reset`.
    alarm_index : int or None
        Index (samples since the last reset, from 0) of the first alarm.
    statistic : float
        ``max(g⁺, g⁻)`` over the components after the last sample.
    threshold_ : float
        The threshold in use.
    arl0_ : float
        The in-control ARL it gives (Siegmund).

    Notes
    -----
    The detector watches the innovation's *mean*. A parameter change whose innovation has zero
    mean (regressors of zero mean and random sign) shows as a larger innovation variance
    instead; the CUSUM of squares of :class:`RecursiveStatistics` tests for that offline.

    Examples
    --------
    >>> import numpy as np
    >>> det = CusumDetector(drift=0.5, arl0=1e4)
    >>> round(det.threshold_, 2), round(det.expected_delay(2.0), 1)
    (8.05, 5.9)
    >>> u = np.r_[np.zeros(100), np.full(50, 2.0)]
    >>> [det.update(v, 1.0) for v in u].index(True)
    105
    """

    def __init__(
        self,
        drift: float = 0.5,
        arl0: float = 1e5,
        threshold: float | None = None,
        dim: int = 1,
    ) -> None:
        owner = type(self).__name__
        self.drift = check_positive(drift, "drift", owner)
        self.dim = check_int(dim, "dim", owner)
        self.arl0 = check_positive(arl0, "arl0", owner)
        if not 10.0 <= self.arl0 <= 1e12:
            raise ParameterError(
                f"The 'arl0' parameter of {owner} must be in [10, 1e12] samples. Got {arl0!r}."
            )
        self.threshold = (
            None if threshold is None else check_positive(threshold, "threshold", owner)
        )
        if self.threshold is None:
            target = math.log(self.arl0)
            from scipy.optimize import brentq  # here: scipy.optimize costs ~0.3 s to import

            self.threshold_ = brentq(
                lambda h: math.log(self._arl(0.0, h)) - target, 0.0, 60.0 / self.drift
            )
        else:
            self.threshold_ = self.threshold
        self.arl0_ = self._arl(0.0, self.threshold_)
        self.reset()

    def _arl(self, shift: float, h: float) -> float:
        """Two-sided ARL of ``dim`` components with the shift on one component."""
        up = siegmund_arl(shift, self.drift, h)
        down = siegmund_arl(-shift, self.drift, h)
        quiet = siegmund_arl(0.0, self.drift, h)
        return 1.0 / (1.0 / up + 1.0 / down + 2.0 * (self.dim - 1) / quiet)

    def expected_delay(self, shift: float) -> float:
        """Average samples from a mean shift of ``shift`` standard deviations to the alarm.

        Siegmund's approximation, starting from ``g = 0`` (a zero-start delay); with the
        statistic already positive the delay is shorter.

        Examples
        --------
        >>> round(CusumDetector(arl0=1e5).expected_delay(3.0), 1)
        4.5
        """
        return self._arl(float(shift), self.threshold_)

    def reset(self) -> None:
        """Clear the statistic and the alarm."""
        self._g = np.zeros((2, self.dim))
        self.alarm = False
        self.alarm_index: int | None = None
        self.statistic = 0.0
        self._k = 0

    def update(self, innovation: ArrayLike, variance: ArrayLike) -> bool:
        """Fold one innovation in; True on the sample the alarm is raised.

        Parameters
        ----------
        innovation : float or array_like (dim,)
            ``e_k = z_k - H_k x_{k-1}`` (the estimator's ``y``), in the units of ``z``.
        variance : float or array_like (dim, dim)
            Its predicted variance ``S_k = σ² (1 + H P Hᵀ)`` (the estimator's ``S`` times the
            noise variance σ²), in units of z².

        Returns
        -------
        bool
            True only on the sample of the first alarm since :meth:`reset`.

        Raises
        ------
        ShapeError, NonFiniteError, ParameterError
            On a wrong shape, NaN/inf, or a variance that is not positive definite; the
            detector is left as it was.
        """
        owner = type(self).__name__
        e = np.asarray(innovation, dtype=float).reshape(-1)
        S = np.asarray(variance, dtype=float)
        if e.shape != (self.dim,) or S.size != self.dim * self.dim:
            raise ShapeError(
                f"The 'innovation' and 'variance' arguments of {owner}.update must have shapes "
                f"({self.dim},) and ({self.dim}, {self.dim}). Got {np.shape(innovation)} and "
                f"{np.shape(variance)} instead."
            )
        if not (np.isfinite(e).all() and np.isfinite(S).all()):
            raise NonFiniteError(
                f"The 'innovation' and 'variance' arguments of {owner}.update must be finite; "
                "the detector was left unchanged."
            )
        S = S.reshape(self.dim, self.dim)
        try:
            u = np.linalg.solve(np.linalg.cholesky(S), e)
        except np.linalg.LinAlgError:
            raise ParameterError(
                f"The 'variance' argument of {owner}.update must be positive definite. "
                f"Got {S.tolist()!r} instead."
            ) from None
        g = self._g
        g[0] = np.maximum(0.0, g[0] + u - self.drift)
        g[1] = np.maximum(0.0, g[1] - u - self.drift)
        self.statistic = float(g.max())
        k = self._k
        self._k += 1
        if not self.alarm and self.statistic > self.threshold_:
            self.alarm = True
            self.alarm_index = k
            return True
        return False

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(drift={self.drift}, arl0={self.arl0}, "
            f"threshold={self.threshold}, dim={self.dim})"
        )
