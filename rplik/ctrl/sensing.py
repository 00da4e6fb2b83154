"""What a drive controller measures: quantised encoder positions and filtered derivatives.

:class:`DerivativeFilter` is a third-order state-variable filter giving a signal's low-passed
value and its first two derivatives; :class:`Sensing` quantises the positions to the encoder
counts (after an optional seeded noise), filters them, filters the controller's own commands
alike, and filters the tracking error's derivative for the feedback.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import expm

from rplik._jit import law_kernel
from rplik._validation import as_finite_array, check_choice, check_positive
from rplik.exceptions import ShapeError

__all__ = ["DerivativeFilter", "Sensing"]


def quantise(q, noise, resolution):  # type: ignore[no-untyped-def]
    """An encoder's reading of ``q + noise``: the nearest count (half to even) times its size.

    Floats or arrays with numpy semantics (``np.rint`` is ``np.round`` to the count, in numpy
    and compiled alike); units of ``q`` (rad, m).
    """
    return np.rint((q + noise) / resolution) * resolution


def filter_step(c, s0, s1, s2, last, u):  # type: ignore[no-untyped-def]
    """One step of :class:`DerivativeFilter`: ``s ← A s + b0 u_last + b1 (u - u_last)``.

    ``c`` (3, 5) holds ``[A | b0 | b1]``; ``s0, s1, s2`` (the value and its two derivatives),
    ``last`` and ``u`` are one channel's floats or arrays of channels. Returns the new
    ``(s0, s1, s2)``: the one place the filter's law is written (numpy callers pass arrays, the
    compiled steps of :mod:`rplik.ctrl.sensing` floats).
    """
    du = u - last
    n0 = c[0, 0] * s0 + c[0, 1] * s1 + c[0, 2] * s2 + c[0, 3] * last + c[0, 4] * du
    n1 = c[1, 0] * s0 + c[1, 1] * s1 + c[1, 2] * s2 + c[1, 3] * last + c[1, 4] * du
    n2 = c[2, 0] * s0 + c[2, 1] * s1 + c[2, 2] * s2 + c[2, 3] * last + c[2, 4] * du
    return n0, n1, n2


_quantise = law_kernel(quantise)
_filter_step = law_kernel(filter_step)


@law_kernel
def _step_channel(c, buf, j, u):  # type: ignore[no-untyped-def]
    """Channel ``j`` of the state ``buf`` (4, n: s0, s1, s2, last) one step on with ``u``."""
    n0, n1, n2 = _filter_step(c, buf[0, j], buf[1, j], buf[2, j], buf[3, j], u)
    buf[0, j] = n0
    buf[1, j] = n1
    buf[2, j] = n2
    buf[3, j] = u


@law_kernel
def _filter_inplace(c, buf, u, out):  # type: ignore[no-untyped-def]
    """Step every channel of ``buf`` with ``u`` (n,); the new ``s0, s1, s2`` into ``out`` (3, n)."""
    for j in range(u.shape[0]):
        _step_channel(c, buf, j, u[j])
        out[0, j] = buf[0, j]
        out[1, j] = buf[1, j]
        out[2, j] = buf[2, j]


@law_kernel
def _read(k, q, u_prev, q_d, noise, res, coef, bufs, out):  # type: ignore[no-untyped-def]
    """:meth:`Sensing.read` in one call: ``out`` (6, 3) = ``q_m, q_f, q̇_f, q̈_f, T_f, ė_f``."""
    for j in range(3):
        qm = _quantise(q[j], noise[k, j], res[j])
        _step_channel(coef[0], bufs[0], j, qm)
        _step_channel(coef[1], bufs[1], j, u_prev[j])
        _step_channel(coef[2], bufs[2], j, q_d[j] - qm)
        out[0, j] = qm
        out[1, j] = bufs[0, 0, j]
        out[2, j] = bufs[0, 1, j]
        out[3, j] = bufs[0, 2, j]
        out[4, j] = bufs[1, 0, j]
        out[5, j] = bufs[2, 1, j]


class DerivativeFilter:
    """A third-order state-variable filter: the low-passed signal and its two derivatives.

    ``G(s) = w³ / (s + w)³`` per channel (critically damped: no overshoot on a quantised
    staircase), discretised exactly at ``rate_hz`` for an input that is linear between samples
    (``hold="linear"``: a sampled continuous signal such as a position) or held
    (``hold="zero"``: a zero-order-held command). The second derivative is a state of the
    filter; the delay at low frequency is ``3 / w``. Reading a sampled position as a staircase
    instead would leave a ripple at the sample rate in the second derivative (of amplitude
    ``w³ q̇ h / (2 ω_s)``), seen always at the same phase: a bias proportional to the velocity.

    Parameters
    ----------
    bandwidth : float
        ``w``, rad/s.
    rate_hz : float
        Sample rate, Hz.
    n : int, default 3
        Number of channels.
    hold : {"linear", "zero"}
        How the input moves between samples.

    Examples
    --------
    >>> f = DerivativeFilter(2 * np.pi * 20.0, 1000.0, n=1)
    >>> f.reset(np.zeros(1))
    >>> for k in range(2000):
    ...     y, yd, ydd = f(np.array([0.5 * (k / 1000.0)]))  # a ramp of 0.5 /s
    >>> round(float(yd[0]), 9), bool(abs(ydd[0]) < 1e-9)
    (0.5, True)
    """

    def __init__(
        self, bandwidth: float, rate_hz: float, *, n: int = 3, hold: str = "linear"
    ) -> None:
        w = check_positive(bandwidth, "bandwidth", "DerivativeFilter")
        h = 1.0 / check_positive(rate_hz, "rate_hz", "DerivativeFilter")
        check_choice(hold, "hold", ("linear", "zero"), "DerivativeFilter")
        big = np.zeros((5, 5))
        big[:3, :3] = [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-(w**3), -3.0 * w**2, -3.0 * w]]
        big[2, 3] = w**3
        big[3, 4] = 1.0
        e = expm(big * h)
        b1 = e[:3, 4] / h if hold == "linear" else np.zeros(3)
        self._coef = np.ascontiguousarray(np.column_stack([e[:3, :3], e[:3, 3], b1]))
        self._buf = np.zeros((4, n))  # s0, s1, s2 per channel, then the last input

    @property
    def state(self) -> NDArray[np.float64]:
        """The filter's state (3, n): value, first and second derivative per channel."""
        return self._buf[:3].copy()

    def reset(self, value: NDArray[np.float64]) -> None:
        """At rest on ``value`` (n,)."""
        value = np.asarray(value, dtype=float)
        self._buf[0] = value
        self._buf[1:3] = 0.0
        self._buf[3] = value

    def __call__(self, u: NDArray[np.float64]) -> tuple[NDArray, NDArray, NDArray]:
        """Take sample ``u`` (n,); the filtered value, its first and second derivatives."""
        u = np.asarray(u, dtype=float)
        n = self._buf.shape[1]
        if u.shape != (n,):  # the kernel does not check its bounds
            raise ShapeError(
                f"The input of DerivativeFilter must have shape ({n},). Got shape {u.shape} instead."
            )
        out = np.empty((3, n))
        _filter_inplace(self._coef, self._buf, u, out)
        return out[0], out[1], out[2]


class Sensing:
    """What the controller measures: quantised encoder positions, filtered derivatives.

    Parameters
    ----------
    resolution : array_like, shape (3,)
        Joint-side size of one encoder count (rad, m, m).
    noise : numpy.ndarray, shape (n_ctrl, 3)
        Position noise added before quantisation at each controller sample (rad, m), drawn by
        the caller from a seeded generator.
    bandwidth : float
        Bandwidth of the derivative filters of the identification signals, rad/s.
    rate_hz : float
        Controller rate, Hz.
    q0 : numpy.ndarray, shape (3,)
        Initial position (the filters start at rest there).
    feedback_bandwidth : float, default 2π·150
        Bandwidth of the filter of the tracking error's derivative, rad/s.

    Examples
    --------
    >>> s = Sensing([1e-3, 1e-3, 1e-3], np.zeros((5, 3)), 100.0, 1000.0, np.zeros(3))
    >>> qm, qf, vf, af, uf, ed = s.read(0, np.array([0.0104, 0.0, 0.0]), np.zeros(3), np.zeros(3))
    >>> qm.round(6).tolist()
    [0.01, 0.0, 0.0]
    """

    def __init__(
        self,
        resolution: ArrayLike,
        noise: NDArray[np.float64],
        bandwidth: float,
        rate_hz: float,
        q0: NDArray[np.float64],
        feedback_bandwidth: float = 2.0 * math.pi * 150.0,
    ) -> None:
        self.res = as_finite_array(resolution, "resolution", (3,), "Sensing")
        self.noise = np.ascontiguousarray(noise, dtype=float)
        self.q_filter = DerivativeFilter(bandwidth, rate_hz)
        self.u_filter = DerivativeFilter(bandwidth, rate_hz, hold="zero")
        self.e_filter = DerivativeFilter(feedback_bandwidth, rate_hz)
        filters = (self.q_filter, self.u_filter, self.e_filter)
        # one array of the three filters' states, which the filters keep views of, so that
        # read() is one compiled call and reset() on any filter still acts on it
        self._coef = np.stack([f._coef for f in filters])
        self._bufs = np.zeros((3, 4, 3))
        for i, f in enumerate(filters):
            f._buf = self._bufs[i]
        self.q_filter.reset(q0)
        self.u_filter.reset(np.zeros(3))
        self.e_filter.reset(np.zeros(3))

    def read(self, k: int, q: NDArray, u_prev: NDArray, q_d: NDArray) -> tuple:
        """``q_meas, q_f, qd_f, qdd_f, T_f, ė_f`` at sample ``k``.

        ``T_f`` are the filtered commands; ``ė_f`` the filtered derivative of the tracking error
        ``q_d - q_meas`` (its own, faster filter: the feedback's velocity error). One compiled
        call (:func:`quantise`, then :func:`filter_step` of each filter); the six arrays (3,)
        are new at each call. ``q``, ``u_prev`` and ``q_d`` are float arrays (3,), unchecked.
        """
        if not -self.noise.shape[0] <= k < self.noise.shape[0]:  # the kernel does not check
            raise IndexError(
                f"Sensing.read: sample {k} is beyond the {self.noise.shape[0]} of 'noise'."
            )
        out = np.empty((6, 3))
        _read(k, q, u_prev, q_d, self.noise, self.res, self._coef, self._bufs, out)
        return out[0], out[1], out[2], out[3], out[4], out[5]
