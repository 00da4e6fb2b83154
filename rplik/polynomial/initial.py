"""Where the prediction-error search of :mod:`rplik.polynomial.pem` starts.

The starts a practitioner would use, each a few least-squares fits:

- ARMA and ARMAX: Hannan–Rissanen. A long ARX model's residuals stand in for the unknown
  ``e``; one least-squares fit on the lagged ``y``, ``u`` and those residuals gives
  ``A``, ``B`` and ``C`` (``C`` projected into the stability region).
- OE: five Steiglitz–McBride iterations. ARX fits on the data filtered by the last ``1/F``
  converge towards the output-error fit.
- BJ: Steiglitz–McBride for ``B`` and ``F``, then Hannan–Rissanen on the output-error
  residual ``v = y - B/F u`` for ``D`` (its AR part) and ``C``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.signal import lfilter

from rplik.polynomial.orders import PolynomialOrders
from rplik.polynomial.regressors import delayed, lagged_regressor
from rplik.polynomial.stability import project_stable

__all__ = ["initial_guess"]


def initial_guess(
    orders: PolynomialOrders, y: NDArray[np.float64], u: NDArray[np.float64] | None
) -> NDArray[np.float64]:
    """The family's usual starting point (see the module): ``θ0`` of shape ``(n_params,)``.

    Parameters
    ----------
    orders : PolynomialOrders
        The structure.
    y, u : numpy.ndarray, shape (n,)
        Output and input (None without one).

    Returns
    -------
    numpy.ndarray, shape (n_params,)

    Examples
    --------
    >>> from scipy.signal import lfilter
    >>> u = np.random.default_rng(6).normal(size=300)
    >>> y = lfilter([0.0, 1.0], [1.0, -0.5], u)
    >>> initial_guess(PolynomialOrders("oe", nb=1, nf=1), y, u).round(8).tolist()
    [1.0, -0.5]
    """
    sl = orders.slices()
    theta = np.zeros(orders.n_params)
    if orders.family in ("ar", "arx", "arma", "armax"):
        a, b, c = _hannan_rissanen(y, u, orders.na, orders.nb, orders.nk, orders.nc)
        theta[sl["a"]], theta[sl["b"]], theta[sl["c"]] = a, b, c
        return theta
    b, f = _steiglitz_mcbride(y, u, orders.nb, orders.nf, orders.nk)  # type: ignore[arg-type]
    theta[sl["b"]], theta[sl["f"]] = b, f
    if orders.nc or orders.nd:
        v = y - lfilter(np.concatenate([np.zeros(orders.nk), b]), np.concatenate([[1.0], f]), u)
        d, _, c = _hannan_rissanen(v, None, orders.nd, 0, 0, orders.nc)
        theta[sl["c"]], theta[sl["d"]] = c, d
    return theta


def _ls(Phi: NDArray[np.float64], z: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.linalg.lstsq(Phi, z, rcond=None)[0]


def _hannan_rissanen(
    y: NDArray[np.float64], u: NDArray[np.float64] | None, na: int, nb: int, nk: int, nc: int
) -> tuple[NDArray, NDArray, NDArray]:
    """``(a, b, c)`` of ``A y = B u + C e``: a long ARX model's residuals stand in for ``e``."""
    n = y.shape[0]
    arx_orders = PolynomialOrders("arx" if nb else "ar", na=na, nb=nb, nk=nk if nb else 1)
    if nc == 0:
        if arx_orders.n_params == 0:
            return np.zeros(0), np.zeros(0), np.zeros(0)
        start = arx_orders.max_lag
        th = _ls(lagged_regressor(arx_orders, y, u)[start:], y[start:])
        return th[:na], th[na:], np.zeros(0)
    long = max(arx_orders.max_lag, nc) + 8
    long = min(max(long, 20), max(1, (n - 1) // 5))
    lo = PolynomialOrders("arx" if nb else "ar", na=long, nb=long if nb else 0, nk=nk if nb else 1)
    Phi = lagged_regressor(lo, y, u)
    th = _ls(Phi[lo.max_lag :], y[lo.max_lag :])
    e_hat = y - Phi @ th
    e_hat[: lo.max_lag] = 0.0
    cols = [lagged_regressor(arx_orders, y, u)] if arx_orders.n_params else []
    cols.append(np.column_stack([delayed(e_hat, i) for i in range(1, nc + 1)]))
    Psi = np.hstack(cols)
    start = lo.max_lag + max(arx_orders.max_lag, nc)
    theta = _ls(Psi[start:], y[start:]) if start < n - Psi.shape[1] else np.zeros(Psi.shape[1])
    c = project_stable(np.concatenate([[1.0], theta[na + nb :]]))[1:]
    return theta[:na], theta[na : na + nb], c


def _steiglitz_mcbride(
    y: NDArray[np.float64], u: NDArray[np.float64], nb: int, nf: int, nk: int, iterations: int = 5
) -> tuple[NDArray, NDArray]:
    """``(b, f)`` of ``y = B/F u``: ARX fits on the data filtered by the last ``1/F``."""
    arx_orders = PolynomialOrders("arx", na=nf, nb=nb, nk=nk)
    F = np.ones(1)
    theta = np.zeros(arx_orders.n_params)
    start = arx_orders.max_lag
    for _ in range(iterations if nf else 1):
        yf, uf = lfilter([1.0], F, y), lfilter([1.0], F, u)
        theta = _ls(lagged_regressor(arx_orders, yf, uf)[start:], yf[start:])
        F = project_stable(np.concatenate([[1.0], theta[:nf]]))
    return theta[nf:], F[1:]
