"""Velocities and accelerations from sampled positions, as identification practice does it.

Two recipes:

* IDIM-LS (Gautier): a zero-phase Butterworth low-pass (``butter`` + ``sosfiltfilt``, so no
  delay) on the positions, then central differences (``numpy.gradient``, second-order accurate
  also at the ends) for ``qd`` and, once more, for ``qdd``. The cut-off is usually chosen well
  above the bandwidth of the motion (e.g. 5-10x) and well below the noise.
* Savitzky-Golay: local least-squares polynomial fits (the numbers of ``scipy.signal``'s
  ``savgol_filter`` with ``deriv=0, 1, 2`` and ``mode="interp"``, by FFT convolution).

Both need uniform sampling; resample irregular logs first
(:func:`~rplik.preprocess.resample`).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array, check_positive
from rplik.datasets.schema import TIME_COLUMN, SchemaProblem, column_name, parse_column
from rplik.exceptions import ParameterError
from rplik.preprocess.resampling import uniform_step

__all__ = [
    "butterworth_derivatives",
    "central_difference",
    "joint_derivatives",
    "lowpass",
    "savgol_derivatives",
]


def _signal(x: ArrayLike, name: str, owner: str) -> NDArray[np.float64]:
    arr = as_finite_array(x, name, owner=owner)
    if arr.ndim not in (1, 2):
        raise ParameterError(f"The '{name}' argument of {owner} must be (n,) or (n, k).")
    return arr


def lowpass(
    x: ArrayLike, dt_s: float, cutoff_hz: float, order: int = 4, *, edges: str = "odd"
) -> NDArray[np.float64]:
    """Zero-phase Butterworth low-pass along time (axis 0).

    Parameters
    ----------
    x : array_like, shape (n,) or (n, k)
        Uniformly sampled signal(s), time first.
    dt_s : float
        Sampling interval [s].
    cutoff_hz : float
        -3 dB frequency of the single pass [Hz], below the Nyquist frequency ``1 / (2 dt)``.
        The forward-backward pass squares the magnitude response (-6 dB at the cut-off).
    order : int, optional
        Butterworth order of the single pass (the zero-phase result has twice that slope).
    edges : {"odd", "extrapolate"}, optional
        How the signal is extended past its ends for the forward-backward pass. ``"odd"``
        (scipy's default) reflects it about each end point, which keeps the value and slope
        continuous but flips the curvature: a second derivative taken afterwards has a
        transient of the order of the signal's own curvature for about ``1 / cutoff_hz``
        seconds at each end. ``"extrapolate"`` continues each end with the least-squares cubic
        through its last ``1 / cutoff_hz`` seconds (at least 5 samples, at most a quarter of
        the record) for ``6 / cutoff_hz`` seconds, so curvature is continuous too; positions
        that will be differentiated twice should use it.

    Returns
    -------
    numpy.ndarray
        Same shape as ``x``.

    Examples
    --------
    >>> t = np.arange(1000) * 1e-3
    >>> y = lowpass(np.sin(2 * np.pi * t) + np.sin(2 * np.pi * 200 * t), 1e-3, 20.0)
    >>> bool(np.max(np.abs(y - np.sin(2 * np.pi * t))[100:-100]) < 1e-3)
    True

    A cubic passes a zero-phase Butterworth unchanged; only the extrapolated ends keep it so:

    >>> cubic = 1.0 + t - 3.0 * t**2 + 2.0 * t**3
    >>> bool(np.max(np.abs(lowpass(cubic, 1e-3, 5.0, edges="extrapolate") - cubic)) < 1e-6)
    True
    >>> bool(np.max(np.abs(lowpass(cubic, 1e-3, 5.0) - cubic)) > 1e-4)
    True
    """
    owner = "lowpass"
    arr = _signal(x, "x", owner)
    dt = check_positive(dt_s, "dt_s", owner)
    fc = check_positive(cutoff_hz, "cutoff_hz", owner)
    nyquist = 0.5 / dt
    if fc >= nyquist:
        raise ParameterError(
            f"The 'cutoff_hz' parameter of {owner} must be below the Nyquist frequency "
            f"{nyquist:g} Hz. Got {cutoff_hz!r} instead."
        )
    if int(order) != order or order < 1:
        raise ParameterError(f"The 'order' parameter of {owner} must be a positive integer.")
    if edges not in ("odd", "extrapolate"):
        raise ParameterError(
            f"The 'edges' parameter of {owner} must be 'odd' or 'extrapolate'. Got {edges!r}."
        )
    from scipy import signal  # here, not at import: scipy.signal costs ~0.5 s to import

    sos = signal.butter(int(order), fc, btype="low", fs=1.0 / dt, output="sos")
    padlen = 3 * (2 * len(sos) + 1)
    if arr.shape[0] <= padlen:
        raise ParameterError(f"{owner} needs more than {padlen} samples, got {arr.shape[0]}.")
    if edges == "odd":
        return signal.sosfiltfilt(sos, arr, axis=0)
    return _lowpass_extrapolated(arr, dt, fc, sos, owner)


def _lowpass_extrapolated(
    arr: NDArray[np.float64], dt: float, fc: float, sos: NDArray[np.float64], owner: str
) -> NDArray[np.float64]:
    """:func:`lowpass` with each end continued by its least-squares cubic (``edges="extrapolate"``)."""
    n = arr.shape[0]
    n_fit = min(max(5, round(1.0 / (fc * dt))), n // 4)
    if n_fit < 5:
        raise ParameterError(f"{owner} with edges='extrapolate' needs at least 20 samples.")
    n_pad = max(1, round(6.0 / (fc * dt)))  # the start-up transient decays to ~1e-7 by then
    poly = np.polynomial.polynomial
    tau = np.arange(n_fit) * dt  # local time of each end window, s
    head = poly.polyval(-dt * np.arange(n_pad, 0, -1), poly.polyfit(tau, arr[:n_fit], 3))
    tail = poly.polyval(tau[-1] + dt * np.arange(1, n_pad + 1), poly.polyfit(tau, arr[-n_fit:], 3))
    padded = np.concatenate([head.T, arr, tail.T]) if arr.ndim == 2 else np.r_[head, arr, tail]
    from scipy import signal

    return signal.sosfiltfilt(sos, padded, axis=0, padtype=None)[n_pad : n_pad + n]


def central_difference(x: ArrayLike, dt_s: float) -> NDArray[np.float64]:
    """Time derivative by central differences (``numpy.gradient``, edge order 2).

    Parameters
    ----------
    x : array_like, shape (n,) or (n, k)
        Uniformly sampled signal(s), time first, n >= 3.
    dt_s : float
        Sampling interval [s].

    Returns
    -------
    numpy.ndarray
        ``dx/dt``, same shape; exact for polynomials of degree 2.

    Examples
    --------
    >>> central_difference(np.array([0.0, 1.0, 4.0, 9.0]), 1.0).tolist()
    [0.0, 2.0, 4.0, 6.0]
    """
    arr = _signal(x, "x", "central_difference")
    dt = check_positive(dt_s, "dt_s", "central_difference")
    if arr.shape[0] < 3:
        raise ParameterError("central_difference needs at least 3 samples.")
    return np.gradient(arr, dt, axis=0, edge_order=2)


def butterworth_derivatives(
    q: ArrayLike, dt_s: float, cutoff_hz: float, order: int = 4
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The IDIM-LS recipe: zero-phase Butterworth low-pass, then central differences.

    Parameters
    ----------
    q : array_like, shape (n,) or (n, k)
        Positions [rad or m], uniformly sampled, time first.
    dt_s : float
        Sampling interval [s].
    cutoff_hz : float
        Low-pass cut-off [Hz].
    order : int, optional
        Butterworth order.

    Returns
    -------
    q_f, qd, qdd : numpy.ndarray
        Filtered positions and their first and second derivatives [unit/s, unit/s²].

    Examples
    --------
    >>> t = np.arange(2000) * 1e-3
    >>> _, qd, _ = butterworth_derivatives(np.sin(t), 1e-3, 20.0)
    >>> bool(np.max(np.abs(qd - np.cos(t))[200:-200]) < 1e-4)
    True
    """
    q_f = lowpass(q, dt_s, cutoff_hz, order)
    qd = central_difference(q_f, dt_s)
    return q_f, qd, central_difference(qd, dt_s)


def savgol_derivatives(
    q: ArrayLike, dt_s: float, window: int, polyorder: int = 3
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Savitzky-Golay smoothing and derivatives, as ``scipy.signal.savgol_filter`` (``"interp"``).

    Each sample away from the ends is the value (or derivative) at its centre of the
    least-squares polynomial of degree ``polyorder`` over the ``window`` samples around it; the
    first and last ``window // 2`` samples take the polynomial fitted to the first or last
    window. The same numbers as ``savgol_filter(..., mode="interp")`` to rounding
    (``tests/test_preprocess.py`` holds them to it), computed by one FFT convolution per
    derivative instead of a direct one: the cost no longer grows with the window, and
    :mod:`scipy.signal` (slow to import) is not needed.

    Parameters
    ----------
    q : array_like, shape (n,) or (n, k)
        Positions [rad or m], uniformly sampled, time first.
    dt_s : float
        Sampling interval [s].
    window : int
        Odd window length [samples], > ``polyorder``.
    polyorder : int, optional
        Degree of the local polynomial, >= 2 for an acceleration.

    Returns
    -------
    q_f, qd, qdd : numpy.ndarray
        Smoothed positions and their first and second derivatives (units of ``q`` per s and
        per s²).

    Examples
    --------
    >>> t = np.arange(1000) * 1e-3
    >>> _, _, qdd = savgol_derivatives(t**2, 1e-3, window=11, polyorder=3)
    >>> bool(np.allclose(qdd, 2.0))
    True
    """
    owner = "savgol_derivatives"
    arr = _signal(q, "q", owner)
    dt = check_positive(dt_s, "dt_s", owner)
    if int(window) != window or window % 2 == 0 or window <= polyorder or polyorder < 2:
        raise ParameterError(
            f"{owner} needs an odd integer 'window' > 'polyorder' >= 2. "
            f"Got window={window!r}, polyorder={polyorder!r}."
        )
    if arr.shape[0] < window:
        raise ParameterError(f"{owner} needs at least window={window} samples.")
    x = arr.reshape(arr.shape[0], -1)
    w, p = int(window), int(polyorder)
    half = w // 2
    n = x.shape[0]
    # least-squares fit on the window's positions u = -1 .. 1 (well conditioned): the row d of
    # the pseudo-inverse gives the d-th coefficient, d! / (half dt)^d times it the derivative
    u = np.arange(-half, half + 1) / half
    fit = np.linalg.pinv(np.vander(u, p + 1, increasing=True))  # (p + 1, w)
    size = 1 << (n + w - 2).bit_length()  # a power of two >= the full convolution's length
    spectrum = np.fft.rfft(x, size, axis=0)
    # the polynomials of the first and last windows, in the same local coordinate
    ends = (fit @ x[:w], fit @ x[n - w :])
    u_head, u_tail = u[:half], u[half + 1 :]
    out = []
    for d in range(3):
        scale = math.factorial(d) / (half * dt) ** d
        kernel = fit[d, ::-1] * scale  # correlation with fit[d] is convolution with it reversed
        full = np.fft.irfft(spectrum * np.fft.rfft(kernel, size)[:, None], size, axis=0)
        y = full[half : half + n].copy()
        for coef, where, rows in (
            (ends[0], u_head, slice(0, half)),
            (ends[1], u_tail, slice(n - half, n)),
        ):
            deriv = np.polynomial.polynomial.polyder(coef, d, axis=0) if d else coef
            y[rows] = np.polynomial.polynomial.polyval(where, deriv).T / (half * dt) ** d
        out.append(y.reshape(arr.shape))
    return out[0], out[1], out[2]


def joint_derivatives(
    df: pd.DataFrame,
    *,
    method: str = "butterworth",
    cutoff_hz: float | None = None,
    order: int = 4,
    window: int | None = None,
    polyorder: int = 3,
) -> pd.DataFrame:
    """Filtered joint positions, velocities and accelerations of a log.

    Takes every measured joint position column ``q{j}_rad`` / ``q{j}_m`` (no tag) of ``df``.

    Parameters
    ----------
    df : pandas.DataFrame
        Uniformly sampled log indexed by ``t_s`` [s].
    method : {"butterworth", "savgol"}, optional
        :func:`butterworth_derivatives` (needs ``cutoff_hz``) or :func:`savgol_derivatives`
        (needs ``window``).
    cutoff_hz, order : optional
        Butterworth settings.
    window, polyorder : optional
        Savitzky-Golay settings.

    Returns
    -------
    pandas.DataFrame
        Columns ``q{j}_<u>``, ``qd{j}_<u>_s``, ``qdd{j}_<u>_s2`` for each joint (filtered
        positions and their derivatives), same index; ``attrs["rplik"]["derivatives"]`` records
        the method and its settings. Columns of ``df`` are not touched.

    Raises
    ------
    ParameterError
        If ``df`` has no joint position column, is not uniformly sampled, or the method's
        settings are missing or invalid.

    Examples
    --------
    >>> t = np.arange(1000) * 1e-3
    >>> df = pd.DataFrame({"q1_rad": np.sin(t)}, index=pd.Index(t, name="t_s"))
    >>> list(joint_derivatives(df, method="savgol", window=21).columns)
    ['q1_rad', 'qd1_rad_s', 'qdd1_rad_s2']
    """
    owner = "joint_derivatives"
    positions = []
    for c in df.columns:
        try:
            spec = parse_column(str(c))
        except SchemaProblem:
            continue
        if spec.quantity == "q" and spec.tag is None:
            positions.append(spec)
    if not positions:
        raise ParameterError(f"{owner} found no joint position column (q{{j}}_rad / q{{j}}_m).")
    positions.sort(key=lambda s: s.joint)
    dt = uniform_step(np.asarray(df.index, dtype=np.float64), owner)
    q = df[[s.name for s in positions]].to_numpy(dtype=np.float64)
    if method == "butterworth":
        if cutoff_hz is None:
            raise ParameterError(f"{owner} with method='butterworth' needs 'cutoff_hz'.")
        q_f, qd, qdd = butterworth_derivatives(q, dt, cutoff_hz, order)
        settings = {"method": method, "cutoff_hz": float(cutoff_hz), "order": int(order)}
    elif method == "savgol":
        if window is None:
            raise ParameterError(f"{owner} with method='savgol' needs 'window' (samples).")
        q_f, qd, qdd = savgol_derivatives(q, dt, window, polyorder)
        settings = {"method": method, "window": int(window), "polyorder": int(polyorder)}
    else:
        raise ParameterError(
            f"The 'method' parameter of {owner} must be 'butterworth' or 'savgol'. "
            f"Got {method!r} instead."
        )
    cols: dict[str, NDArray[np.float64]] = {}
    for k, s in enumerate(positions):  # positions, then velocities, then accelerations
        cols[s.name] = q_f[:, k]
    for k, s in enumerate(positions):
        cols[column_name("qd", s.joint, f"{s.unit}_s")] = qd[:, k]
    for k, s in enumerate(positions):
        cols[column_name("qdd", s.joint, f"{s.unit}_s2")] = qdd[:, k]
    out = pd.DataFrame(cols, index=pd.Index(df.index, name=TIME_COLUMN))
    attrs = dict(df.attrs)
    record = dict(attrs.get("rplik") or {})
    record["derivatives"] = {**settings, "dt_s": dt}
    attrs["rplik"] = record
    out.attrs = attrs
    return out
