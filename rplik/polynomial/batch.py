"""Batch ARX and AR: least squares on the lagged regressor (:class:`rplik.filters.BatchLeastSquares`).

``arx(y, u, na=, nb=, nk=)`` is MATLAB's ``arx(data, [na nb nk])``: it minimises
``Σ_t (y(t) - φ(t)ᵀ θ)²`` over the samples whose lags all lie in the record (``initial="data"``,
MATLAB's default) or over every sample with zeros before the record (``initial="zero"``, what
a recursive estimator started at rest sees). The fit is the QR factorisation of
:class:`~rplik.filters.BatchLeastSquares`, so the regressor's condition number is not squared;
a regressor without full column rank (orders the data cannot determine) is refused.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from rplik._reduce import sum_of_squares
from rplik._validation import check_choice
from rplik.exceptions import ParameterError
from rplik.filters import BatchLeastSquares
from rplik.polynomial.checks import check_record, warn_unstable
from rplik.polynomial.model import PolynomialModel, polynomials_of
from rplik.polynomial.orders import PolynomialOrders
from rplik.polynomial.regressors import lagged_regressor

__all__ = ["ar", "arx"]


def arx(
    y: ArrayLike,
    u: ArrayLike,
    *,
    na: int,
    nb: int,
    nk: int = 1,
    dt: float | bool = True,
    initial: str = "data",
) -> PolynomialModel:
    """An ARX model ``A(q) y = B(q) u + e`` by least squares (MATLAB's ``arx``).

    Parameters
    ----------
    y : array_like, shape (n,)
        Output, in its unit.
    u : array_like, shape (n,)
        Input, in its unit.
    na, nb, nk : int
        Orders: ``A`` has ``na`` coefficients, ``B`` has ``nb`` after a delay of ``nk``
        samples (``nk = 0``: direct feed-through).
    dt : float or True, default True
        Sample time of the record, s (True: not known).
    initial : {"data", "zero"}, default "data"
        Fit the samples whose lags lie in the record, or every sample with zeros before it.

    Returns
    -------
    PolynomialModel
        With the covariance ``σ² (ΦᵀΦ)⁻¹``, ``σ² = Σ ε² / (N - d)`` (``noise_variance``) and
        ``loss = Σ ε² / N`` over the ``N`` fitted samples.

    Raises
    ------
    ParameterError
        If the orders need more samples than the record has, or the lagged regressor does not
        have full column rank (the message names the orders).
    StabilityWarning
        (a warning) If the estimated ``A`` is unstable, so the model's simulation diverges.

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.signal import lfilter
    >>> u = np.random.default_rng(0).normal(size=400)
    >>> y = lfilter([0.0, 1.0, 0.5], [1.0, -0.7], u)  # A = 1 - 0.7 q^-1, B = q^-1 + 0.5 q^-2
    >>> arx(y, u, na=1, nb=2, nk=1).parameters.round(10).tolist()
    [-0.7, 1.0, 0.5]
    """
    orders = PolynomialOrders("arx", na=na, nb=nb, nk=nk)
    return least_squares(orders, y, u, dt=dt, initial=initial, owner="arx")


def ar(y: ArrayLike, *, na: int, dt: float | bool = True, initial: str = "data") -> PolynomialModel:
    """An AR model ``A(q) y = e`` by least squares (MATLAB's ``ar`` with the ``'ls'`` approach).

    Parameters
    ----------
    y : array_like, shape (n,)
        The time series.
    na : int
        Number of coefficients of ``A``.
    dt : float or True, default True
        Sample time, s.
    initial : {"data", "zero"}, default "data"
        As in :func:`arx`.

    Returns
    -------
    PolynomialModel

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.signal import lfilter
    >>> y = lfilter([1.0], [1.0, -0.9], np.random.default_rng(1).normal(size=5000))
    >>> round(float(ar(y, na=1).parameters[0]), 1)
    -0.9
    """
    orders = PolynomialOrders("ar", na=na)
    return least_squares(orders, y, None, dt=dt, initial=initial, owner="ar")


def least_squares(
    orders: PolynomialOrders,
    y: ArrayLike,
    u: ArrayLike | None,
    *,
    dt: float | bool,
    initial: str,
    owner: str,
) -> PolynomialModel:
    """The least-squares AR/ARX fit behind :func:`arx` and :func:`ar` (see there).

    Parameters
    ----------
    orders : PolynomialOrders
        An ``"ar"`` or ``"arx"`` structure.
    y, u : array_like
        Output and input (None for AR).
    dt : float or True
        Sample time, s.
    initial : {"data", "zero"}
        Which samples are fitted.
    owner : str
        The function named in messages.

    Returns
    -------
    PolynomialModel

    Examples
    --------
    >>> o = PolynomialOrders("ar", na=1)
    >>> m = least_squares(o, [1.0, 0.5, 0.25, 0.125], None, dt=True, initial="data", owner="ar")
    >>> m.parameters.round(12).tolist()
    [-0.5]
    """
    check_choice(initial, "initial", ("data", "zero"), owner)
    if orders.family not in ("ar", "arx"):
        raise ParameterError(f"{owner}: least squares fits AR and ARX models, not {orders.family}.")
    yy, uu = check_record(orders, y, u, owner)
    n = yy.shape[0]
    orders.check_samples(n, owner)
    start = orders.max_lag if initial == "data" else 0
    Phi = lagged_regressor(orders, yy, uu)[start:]
    z = yy[start:]
    d = orders.n_params
    ls = BatchLeastSquares(d).fit(z, Phi)
    if not np.all(np.isfinite(ls.P)):
        raise ParameterError(
            f"{owner}: the lagged regressor of {orders.describe()} does not have full column "
            f"rank on this record, so the data cannot determine all {d} coefficients (an input "
            f"that is not persistently exciting of order nb={orders.nb}, or na={orders.na} above "
            "the output's own order). Lower the orders or excite the system more."
        )
    theta = np.asarray(ls.x, dtype=float).copy()
    sse = sum_of_squares(z - Phi @ theta)
    N = z.shape[0]
    sigma2 = sse / max(N - d, 1)
    model = PolynomialModel(
        orders,
        theta,
        dt=dt,
        noise_variance=sigma2,
        covariance=sigma2 * np.asarray(ls.P),
        loss=sse / N,
        n_samples=N,
        method="least squares",
        meta={"initial": initial},
    )
    warn_unstable(orders, polynomials_of(orders, theta), owner, "A")
    return model
