"""Input-output records for the polynomial models: one output, one input, a uniform time axis.

:class:`IOData` holds ``y`` (output) and ``u`` (input, absent for the time-series models AR and
ARMA) sampled every ``dt`` seconds, and splits into estimation and validation parts.
:func:`sample_time` turns a time axis into ``dt``, refusing one that is not uniform: a
polynomial model in ``q⁻¹`` means one fixed sample time, and a resampled record would be a
different system. The error names the first sample where the step differs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array, check_int, check_positive
from rplik.exceptions import DataFormatError, ShapeError

__all__ = ["IOData", "sample_time"]

#: Relative deviation of one time step from the median step that still counts as uniform
#: (a logger's clock written with 9 significant digits passes; a dropped sample does not).
UNIFORM_RTOL = 1e-6


def sample_time(t: ArrayLike, *, rtol: float = UNIFORM_RTOL) -> float:
    """The sample time of a uniform time axis, s.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, s, increasing; ``n >= 2``.
    rtol : float, default 1e-6
        Largest relative deviation of a step ``t[k+1] - t[k]`` from the median step.

    Returns
    -------
    float
        The mean step ``(t[-1] - t[0]) / (n - 1)``, s.

    Raises
    ------
    DataFormatError
        If the axis does not increase or a step deviates by more than ``rtol``; the message
        names the first such sample and its step.
    ShapeError, NonFiniteError
        If ``t`` is not 1-D with at least two finite values.

    Examples
    --------
    >>> sample_time([0.0, 0.01, 0.02, 0.03])
    0.01
    >>> try:
    ...     sample_time([0.0, 0.01, 0.03, 0.04])
    ... except DataFormatError as exc:
    ...     print(str(exc).split(";")[0])
    The time axis is not uniform at sample 2 (t = 0.03 s, 0.02 s after the previous sample)
    """
    arr = as_finite_array(t, "t", (None,), "sample_time")
    if arr.size < 2:
        raise ShapeError(
            f"The 't' argument of sample_time needs 2 or more samples; got {arr.size}."
        )
    rtol = check_positive(rtol, "rtol", "sample_time")
    steps = np.diff(arr)
    bad = np.flatnonzero(steps <= 0)
    if bad.size:
        k = int(bad[0]) + 1
        raise DataFormatError(
            f"The time axis does not increase at sample {k} (t = {arr[k]:.12g} s after "
            f"{arr[k - 1]:.12g} s); sort the record or remove the repeated sample."
        )
    step = float(np.median(steps))
    bad = np.flatnonzero(np.abs(steps - step) > rtol * step)
    if bad.size:
        k = int(bad[0]) + 1
        raise DataFormatError(
            f"The time axis is not uniform at sample {k} (t = {arr[k]:.12g} s, "
            f"{steps[k - 1]:.12g} s after the previous sample); the median step is "
            f"{step:.12g} s. A polynomial model needs one sample time: resample the record "
            "(rplik.preprocess) or estimate on a uniform stretch."
        )
    return float((arr[-1] - arr[0]) / (arr.size - 1))


@dataclass(frozen=True)
class IOData:
    """One output and (optionally) one input, sampled every ``dt`` seconds.

    Parameters
    ----------
    y : array_like, shape (n,)
        Output samples, in the output's unit.
    u : array_like, shape (n,), optional
        Input samples, in the input's unit (None for AR and ARMA time series).
    dt : float or True, default True
        Sample time, s; True (python-control's convention) when it is not known, as for the
        DaISy records.
    name : str, optional
        Where the record comes from (shown in tables).

    Raises
    ------
    ShapeError, NonFiniteError
        If ``y`` or ``u`` is not 1-D and finite, or their lengths differ.

    Examples
    --------
    >>> d = IOData.from_time([0.0, 0.25, 0.5, 0.75], y=[1.0, 2.0, 3.0, 4.0], u=[0.0, 1.0, 0.0, 1.0])
    >>> d.dt, d.n_samples
    (0.25, 4)
    >>> est, val = d.split(3)
    >>> est.y.tolist(), val.y.tolist()
    ([1.0, 2.0, 3.0], [4.0])
    """

    y: NDArray[np.float64]
    u: NDArray[np.float64] | None = None
    dt: float | bool = True
    name: str = ""

    def __post_init__(self) -> None:
        y = as_finite_array(self.y, "y", (None,), "IOData")
        object.__setattr__(self, "y", y)
        if self.u is not None:
            u = as_finite_array(self.u, "u", (None,), "IOData")
            if u.shape != y.shape:
                raise ShapeError(
                    f"The 'u' and 'y' arguments of IOData must have the same length. Got "
                    f"{u.shape[0]} and {y.shape[0]} instead."
                )
            object.__setattr__(self, "u", u)
        if self.dt is not True:
            object.__setattr__(self, "dt", check_positive(self.dt, "dt", "IOData"))

    @classmethod
    def from_time(
        cls, t: ArrayLike, y: ArrayLike, u: ArrayLike | None = None, *, name: str = ""
    ) -> IOData:
        """A record with its sample time read from a time axis (checked uniform).

        Parameters
        ----------
        t : array_like, shape (n,)
            Sample times, s.
        y, u : array_like, shape (n,)
            Output and input samples.
        name : str, optional
            Where the record comes from.

        Returns
        -------
        IOData

        Raises
        ------
        DataFormatError
            If the time axis is not uniform (see :func:`sample_time`).
        """
        dt = sample_time(t)
        data = cls(y=np.asarray(y, dtype=float), u=None if u is None else np.asarray(u, float))
        if np.shape(t)[0] != data.n_samples:
            raise ShapeError(
                f"The 't' and 'y' arguments of IOData.from_time must have the same length. "
                f"Got {np.shape(t)[0]} and {data.n_samples} instead."
            )
        return cls(y=data.y, u=data.u, dt=dt, name=name)

    @property
    def n_samples(self) -> int:
        """Number of samples ``n``."""
        return int(self.y.shape[0])

    def split(self, n_estimation: int) -> tuple[IOData, IOData]:
        """The first ``n_estimation`` samples and the rest (estimation, validation).

        Parameters
        ----------
        n_estimation : int
            Samples in the first part, ``1 <= n_estimation < n``.

        Returns
        -------
        tuple of IOData

        Raises
        ------
        ParameterError
            If ``n_estimation`` leaves either part empty.
        """
        n_est = check_int(n_estimation, "n_estimation", "IOData.split")
        if n_est >= self.n_samples:
            check_int(self.n_samples - n_est, "n_samples - n_estimation", "IOData.split")
        first = IOData(
            self.y[:n_est], None if self.u is None else self.u[:n_est], self.dt, self.name
        )
        rest = IOData(
            self.y[n_est:], None if self.u is None else self.u[n_est:], self.dt, self.name
        )
        return first, rest
