"""Lagged regressors of the ARX family, built for a whole record at once.

Row ``t`` of the ARX regressor is ::

    φ(t) = [-y(t-1), ..., -y(t-na), u(t-nk), ..., u(t-nk-nb+1)]

so that ``y(t) = φ(t)ᵀ θ + e(t)`` with ``θ = [a, b]``. Samples before the record are zero (the
recursive estimators start at rest) unless the caller passes what came before.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from rplik.polynomial.orders import PolynomialOrders

__all__ = ["delayed", "lagged_regressor"]


def delayed(x: NDArray[np.float64], lag: int) -> NDArray[np.float64]:
    """``x(t - lag)`` over the record, zero before it.

    Parameters
    ----------
    x : numpy.ndarray, shape (n,)
        A signal.
    lag : int
        Delay in samples, >= 0.

    Returns
    -------
    numpy.ndarray, shape (n,)

    Examples
    --------
    >>> delayed(np.array([1.0, 2.0, 3.0]), 1).tolist()
    [0.0, 1.0, 2.0]
    """
    out = np.zeros_like(x)
    if lag < x.shape[0]:
        out[lag:] = x[: x.shape[0] - lag]
    return out


def lagged_regressor(
    orders: PolynomialOrders,
    y: NDArray[np.float64],
    u: NDArray[np.float64] | None,
    *,
    y_past: NDArray[np.float64] | None = None,
    u_past: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    """The ARX regressor rows ``φ(t)`` of every sample of the record, ``(n, na + nb)``.

    Parameters
    ----------
    orders : PolynomialOrders
        ``na``, ``nb``, ``nk`` (an AR or ARX model).
    y : numpy.ndarray, shape (n,)
        Output.
    u : numpy.ndarray, shape (n,) or None
        Input (None when ``nb = 0``).
    y_past, u_past : numpy.ndarray, optional
        The samples before the record, newest first (``y(-1), y(-2), ...``); missing ones are
        zero.

    Returns
    -------
    numpy.ndarray, shape (n, na + nb)
        C-contiguous, time first.

    Examples
    --------
    >>> o = PolynomialOrders("arx", na=1, nb=1, nk=1)
    >>> lagged_regressor(o, np.array([1.0, 2.0, 3.0]), np.array([4.0, 5.0, 6.0])).tolist()
    [[-0.0, 0.0], [-1.0, 4.0], [-2.0, 5.0]]
    """
    n = y.shape[0]
    lag = orders.max_lag
    cols = []
    yx = _extended(y, y_past, lag)
    for i in range(1, orders.na + 1):
        cols.append(-yx[lag - i : lag - i + n])
    if orders.nb:
        ux = _extended(u, u_past, lag)  # type: ignore[arg-type]
        for j in range(orders.nb):
            shift = orders.nk + j
            cols.append(ux[lag - shift : lag - shift + n])
    if not cols:
        return np.zeros((n, 0))
    return np.ascontiguousarray(np.column_stack(cols))


def _extended(x: NDArray[np.float64], past: NDArray[np.float64] | None, lag: int) -> NDArray:
    """``lag`` samples before ``x`` (``past`` reversed, zeros where it is short), then ``x``."""
    before = np.zeros(lag)
    if past is not None and lag:
        m = min(lag, past.shape[0])
        before[lag - m :] = past[:m][::-1]
    return np.concatenate([before, x])
