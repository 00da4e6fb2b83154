"""The fits the commissioning identification is made of, each on a linear-in-parameters form.

* :func:`phasor` -- a sinusoid of known frequency, ``y = Re(X e^{jωt}) + c``: linear in
  ``(Re X, Im X, c)``;
* :func:`sequence_phasor` -- a three-phase vector ``α + jβ = P e^{jωt} + N e^{-jωt} + c``:
  linear in the positive and negative sequences ``P``, ``N``;
* :func:`rotation_frequency` -- the frequency of a rotating vector from
  ``s_k = e^{jωT} s_{k-1}``, linear in ``(cos ωT, sin ωT)``;
* :func:`exponential_fit` -- ``y = H θ + Σ_j c_j e^{-(t - t_j)/τ} [t in window j]``: linear in
  ``θ`` and the ``c_j`` for a given time constant, which a one-dimensional search finds
  (variable projection); the standard deviations come from the Jacobian of all the
  parameters, ``τ`` included.

Every linear solve is :class:`rplik.filters.BatchLeastSquares` (QR, never the normal
equations); residual variances are exact sums (:mod:`rplik._reduce`). Standard deviations are
``σ² (JᵀJ)⁻¹`` with ``σ²`` the residual variance: the noise of the drive's sensors is white at
the log's sample rate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize_scalar

from rplik._reduce import sum_of_squares
from rplik.exceptions import ParameterError
from rplik.filters import BatchLeastSquares

#: Samples the time-constant search of :func:`exponential_fit` looks at (every k-th one).
SEARCH_SAMPLES = 4000

__all__ = [
    "ExponentialFit",
    "LinearFit",
    "exponential_fit",
    "linear_fit",
    "phasor",
    "rotation_frequency",
    "sequence_phasor",
    "slope",
]


@dataclass(frozen=True)
class LinearFit:
    """Result of a least-squares fit ``z = H x``.

    Attributes
    ----------
    x : numpy.ndarray, shape (M,)
        Estimate.
    cov : numpy.ndarray, shape (M, M)
        Covariance ``σ² (HᵀH)⁻¹``.
    sigma2 : float
        Residual variance (per measured value).
    n : int
        Number of measured values.

    Examples
    --------
    >>> fit = linear_fit(np.array([1.0, 2.0, 3.1]), np.array([[1.0], [2.0], [3.0]]))
    >>> round(float(fit.x[0]), 4), fit.n
    (1.0214, 3)
    """

    x: NDArray[np.float64]
    cov: NDArray[np.float64]
    sigma2: float
    n: int

    @property
    def std(self) -> NDArray[np.float64]:
        """Standard deviations of ``x``."""
        return np.sqrt(np.clip(np.diag(self.cov), 0.0, None))


def linear_fit(z: ArrayLike, H: ArrayLike) -> LinearFit:
    """Least squares ``z = H x`` by :class:`rplik.filters.BatchLeastSquares`, with its covariance.

    Parameters
    ----------
    z : array_like, shape (n,) or (n, r)
        Measurements (``r`` values per sample).
    H : array_like, shape (n, M) or (n, r, M)
        Regressor rows.

    Returns
    -------
    LinearFit

    Raises
    ------
    ParameterError
        If there are no more measured values than parameters.

    Examples
    --------
    >>> H = np.column_stack([np.arange(5.0), np.ones(5)])
    >>> np.round(linear_fit(2.0 * H[:, 0] + 1.0, H).x, 12).tolist()
    [2.0, 1.0]
    """
    z = np.asarray(z, dtype=float)
    H = np.asarray(H, dtype=float)
    r = 1 if z.ndim == 1 else z.shape[1]
    M = H.shape[-1]
    n_values = z.size
    if n_values <= M:
        raise ParameterError(
            f"linear_fit needs more measured values ({n_values}) than parameters ({M})."
        )
    est = BatchLeastSquares(dim_x=M, dim_z=r).fit(z, H)
    x = np.asarray(est.x, dtype=float).ravel()
    pred = H @ x if H.ndim == 2 else np.einsum("nrm,m->nr", H, x)
    sigma2 = sum_of_squares(z - pred) / (n_values - M)
    cov = sigma2 * np.asarray(est.P, dtype=float)
    return LinearFit(x=x, cov=cov, sigma2=sigma2, n=n_values)


def slope(t: ArrayLike, y: ArrayLike) -> tuple[float, float]:
    """The least-squares slope of ``y = a t + b``, and its standard deviation.

    The mean speed of a window from a quantised encoder angle: the quantisation error of a
    ramp is a sawtooth that the fit averages out, where the difference of the window's two
    end samples keeps one count of error.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, s.
    y : array_like, shape (n,)
        Samples (e.g. an angle, rad).

    Returns
    -------
    slope, std : float
        ``a`` and its standard deviation (unit of ``y`` per second).

    Examples
    --------
    >>> t = np.arange(100) * 1e-3
    >>> round(slope(t, np.floor(157.0 * t / 1e-3) * 1e-3)[0], 2)
    157.0
    """
    t = np.asarray(t, dtype=float)
    t_mid = 0.5 * (t[0] + t[-1])
    fit = linear_fit(y, np.column_stack([t - t_mid, np.ones_like(t)]))
    return float(fit.x[0]), float(fit.std[0])


def phasor(
    t: ArrayLike, y: ArrayLike, omega: float
) -> tuple[complex, NDArray[np.float64], LinearFit]:
    """Complex amplitude ``X`` of ``y(t) = Re(X e^{jωt}) + c``, with its covariance.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, s.
    y : array_like, shape (n,)
        Samples (any unit).
    omega : float
        Angular frequency, rad/s.

    Returns
    -------
    X : complex
        The phasor (peak amplitude, same unit as ``y``).
    cov : numpy.ndarray, shape (2, 2)
        Covariance of ``(Re X, Im X)``.
    fit : LinearFit
        The underlying fit of ``(a, b, c)`` in ``y = a cos ωt + b sin ωt + c``.

    Examples
    --------
    >>> t = np.arange(1000) * 1e-3
    >>> X, cov, _ = phasor(t, 2.0 * np.cos(2 * np.pi * 10 * t - 0.5), 2 * np.pi * 10)
    >>> round(abs(X), 12), round(float(np.angle(X)), 12)
    (2.0, -0.5)
    """
    t = np.asarray(t, dtype=float)
    wt = omega * t
    H = np.column_stack([np.cos(wt), np.sin(wt), np.ones_like(t)])
    fit = linear_fit(y, H)
    a, b = fit.x[0], fit.x[1]
    conj = np.diag([1.0, -1.0])  # X = a - j b
    cov = conj @ fit.cov[:2, :2] @ conj
    return complex(a, -b), cov, fit


def sequence_phasor(
    t: ArrayLike, alpha: ArrayLike, beta: ArrayLike, omega: float
) -> tuple[complex, complex, NDArray[np.float64], LinearFit]:
    """Positive and negative sequences of ``α + jβ = P e^{jωt} + N e^{-jωt} + c``.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, s.
    alpha, beta : array_like, shape (n,)
        The stationary-frame components (:func:`~rplik.commissioning.clarke`).
    omega : float
        Angular frequency, rad/s.

    Returns
    -------
    P, N : complex
        Positive- and negative-sequence phasors (peak).
    cov : numpy.ndarray, shape (4, 4)
        Covariance of ``(Re P, Im P, Re N, Im N)``.
    fit : LinearFit
        The underlying fit.

    Examples
    --------
    >>> t = np.arange(2000) * 1e-3
    >>> s = 3.0 * np.exp(1j * (2 * np.pi * 50 * t + 0.2)) + 0.1 * np.exp(-1j * 2 * np.pi * 50 * t)
    >>> P, N, _, _ = sequence_phasor(t, s.real, s.imag, 2 * np.pi * 50)
    >>> round(abs(P), 12), round(abs(N), 12)
    (3.0, 0.1)
    """
    t = np.asarray(t, dtype=float)
    c, s = np.cos(omega * t), np.sin(omega * t)
    one, zero = np.ones_like(t), np.zeros_like(t)
    # α = Pr c - Pi s + Nr c + Ni s + cα ;  β = Pr s + Pi c - Nr s + Ni c + cβ
    row_a = np.column_stack([c, -s, c, s, one, zero])
    row_b = np.column_stack([s, c, -s, c, zero, one])
    H = np.stack([row_a, row_b], axis=1)
    fit = linear_fit(np.column_stack([alpha, beta]), H)
    x = fit.x
    return complex(x[0], x[1]), complex(x[2], x[3]), fit.cov[:4, :4], fit


def rotation_frequency(t: ArrayLike, alpha: ArrayLike, beta: ArrayLike) -> tuple[float, float]:
    """Angular frequency of a rotating vector from ``s_k = e^{jωT} s_{k-1}`` (uniform samples).

    The rotation ``(cos ωT, sin ωT)`` is the least-squares solution of the linear form; its
    angle gives ``ω`` (noise shrinks its length, not its angle).

    Parameters
    ----------
    t : array_like, shape (n,)
        Uniform sample times, s.
    alpha, beta : array_like, shape (n,)
        The vector's components.

    Returns
    -------
    omega : float
        Angular frequency, rad/s (positive for a counter-clockwise, positive-sequence vector).
    std : float
        Its standard deviation, rad/s.

    Examples
    --------
    >>> t = np.arange(500) * 2e-4
    >>> w, _ = rotation_frequency(t, np.cos(314.0 * t), np.sin(314.0 * t))
    >>> round(w, 9)
    314.0
    """
    t = np.asarray(t, dtype=float)
    a, b = np.asarray(alpha, dtype=float), np.asarray(beta, dtype=float)
    dt = (t[-1] - t[0]) / (t.size - 1)
    H = np.stack([np.column_stack([a[:-1], -b[:-1]]), np.column_stack([b[:-1], a[:-1]])], axis=1)
    fit = linear_fit(np.column_stack([a[1:], b[1:]]), H)
    c, s = fit.x
    r2 = c * c + s * s
    grad = np.array([-s, c]) / r2  # d atan2(s, c)
    std = math.sqrt(float(grad @ fit.cov @ grad)) / dt
    return float(math.atan2(s, c) / dt), float(std)


@dataclass(frozen=True)
class ExponentialFit:
    """Result of :func:`exponential_fit`.

    Attributes
    ----------
    theta : numpy.ndarray, shape (M,)
        The linear parameters of ``H``.
    amplitudes : numpy.ndarray, shape (n_windows,)
        The exponentials' amplitudes ``c_j``.
    tau : float
        Time constant, s.
    cov : numpy.ndarray
        Covariance of ``(θ, c, τ)``, in that order.
    sigma2 : float
        Residual variance.

    Examples
    --------
    >>> t = np.linspace(0.0, 2.0, 401)
    >>> fit = exponential_fit(t, 3.0 + np.exp(-t / 0.4), np.ones((t.size, 1)), [(0.0, 2.0)])
    >>> round(fit.tau, 9), round(float(fit.theta[0]), 9)
    (0.4, 3.0)
    """

    theta: NDArray[np.float64]
    amplitudes: NDArray[np.float64]
    tau: float
    cov: NDArray[np.float64]
    sigma2: float

    @property
    def std(self) -> NDArray[np.float64]:
        """Standard deviations of ``(θ, c, τ)``."""
        return np.sqrt(np.clip(np.diag(self.cov), 0.0, None))


def exponential_fit(
    t: ArrayLike,
    y: ArrayLike,
    H: ArrayLike,
    windows: list[tuple[float, float]],
    tau_bounds: tuple[float, float] = (1e-3, 1e4),
) -> ExponentialFit:
    """``y = H θ + c_j e^{-(t - t_j)/τ}`` on window ``j = [t_j, t_j')``, one ``τ`` for all.

    For a given ``τ`` the model is linear in ``θ`` and the ``c_j``; the residual sum of
    squares is minimised over ``log τ`` within ``tau_bounds`` (a grid, then Brent's method, on
    at most :data:`SEARCH_SAMPLES` evenly spread samples), and Gauss-Newton steps on all the
    samples and parameters finish it.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, s (each inside one window).
    y : array_like, shape (n,)
        Measurements.
    H : array_like, shape (n, M)
        Regressor of the linear part (M may be 0).
    windows : list of (float, float)
        Start and end of each window, s; the exponential of window ``j`` starts at its start.
    tau_bounds : (float, float), optional
        Search interval of ``τ``, s.

    Returns
    -------
    ExponentialFit

    Examples
    --------
    >>> t = np.r_[np.linspace(0.0, 1.0, 201), np.linspace(1.5, 2.5, 201)]
    >>> i = np.where(t < 1.2, 1.0, 2.0)
    >>> y = 0.5 * i + np.where(t < 1.2, 0.3 * np.exp(-t / 0.2), 0.3 * np.exp(-(t - 1.5) / 0.2))
    >>> fit = exponential_fit(t, y, i[:, None], [(0.0, 1.0), (1.5, 2.5)])
    >>> round(float(fit.theta[0]), 9), round(fit.tau, 9)
    (0.5, 0.2)
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    H = np.asarray(H, dtype=float).reshape(t.size, -1)
    M = H.shape[1]
    member = np.full(t.size, -1)
    starts = np.empty(len(windows))
    for j, (lo, hi) in enumerate(windows):
        member[(t >= lo) & (t <= hi)] = j
        starts[j] = lo
    if (member < 0).any():
        raise ParameterError("exponential_fit: every sample must lie inside one window.")
    age = t - starts[member]

    def design(
        tau: float, sel: slice = slice(None)
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        a, m = age[sel], member[sel]
        E = np.zeros((a.size, len(windows)))
        E[np.arange(a.size), m] = np.exp(-a / tau)
        return np.hstack([H[sel], E]), E

    # the search runs on every k-th sample (a start for Gauss-Newton, which then polishes τ on
    # all of them); its objective uses QR and einsum sums, no threaded BLAS reduction over
    # the samples; the fit at the optimum is linear_fit's
    every = slice(None, None, max(1, t.size // SEARCH_SAMPLES))
    y_s = y[every]

    def rss(log_tau: float) -> float:
        A = design(math.exp(log_tau), every)[0]
        q, r = np.linalg.qr(A)
        coef = np.linalg.solve(r, np.einsum("ij,i->j", q, y_s))
        res = y_s - np.einsum("ij,j->i", A, coef)
        return float(np.einsum("i,i->", res, res))

    lo, hi = (math.log(b) for b in tau_bounds)
    grid = np.linspace(lo, hi, 13)
    values = [rss(g) for g in grid]
    k = int(np.argmin(values))
    bracket = (grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)])
    res = minimize_scalar(rss, bounds=bracket, method="bounded", options={"xatol": 1e-12})
    tau = math.exp(float(res.x))
    # the residual sum is flat at its minimum to within rounding: Gauss-Newton steps on all
    # parameters (the gradient, not the function's values) polish τ to full precision
    for _ in range(6):
        A, E = design(tau)
        coef = np.linalg.lstsq(A, y, rcond=None)[0]
        d_tau = np.einsum("ij,j->i", E * age[:, None] / tau**2, coef[M:])  # ∂y/∂τ
        J = np.column_stack([A, d_tau])
        step = np.linalg.lstsq(J, y - np.einsum("ij,j->i", A, coef), rcond=None)[0]
        tau_new = tau + float(step[-1])
        if not tau_new > 0.0:
            break
        converged = abs(tau_new - tau) <= 1e-14 * tau
        tau = tau_new
        if converged:
            break
    A, E = design(tau)
    fit = linear_fit(y, A)
    amplitudes = fit.x[M:]
    d_tau = np.einsum("ij,j->i", E * age[:, None] / tau**2, amplitudes)  # ∂y/∂τ
    J = np.column_stack([A, d_tau])
    _, r = np.linalg.qr(J)
    r_inv = np.linalg.inv(r)
    cov = fit.sigma2 * (r_inv @ r_inv.T)
    return ExponentialFit(
        theta=fit.x[:M], amplitudes=amplitudes, tau=tau, cov=cov, sigma2=fit.sigma2
    )
