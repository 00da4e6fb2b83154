"""Batch ARMA, ARMAX, OE and Box-Jenkins models by prediction-error minimisation (scipy).

The prediction error of the general model ``A y = B/F u + C/D e`` is ::

    ε(t, θ) = D/C (A y - B/F u)

and the estimate minimises ``Σ_t ε(t, θ)²`` over the samples after the first ``max_lag``
(MATLAB's ``armax``, ``oe``, ``bj`` with zero initial conditions). The minimisation is
:func:`scipy.optimize.least_squares` (Levenberg–Marquardt) with the analytic Jacobian, each
column a filtered, delayed signal::

    ∂ε/∂a_i =  D/C y(t-i)         ∂ε/∂b_j = -D/(C F) u(t-nk-j)
    ∂ε/∂c_i = -1/C ε(t-i)         ∂ε/∂d_i =  1/C v(t-i)       (v = A y - B/F u)
    ∂ε/∂f_i =  D/(C F) w(t-i)     (w = B/F u)

``v`` and the derivatives of ``v`` are taken as zero before ``max_lag`` (conditional least
squares): with zero initial conditions the first samples' errors are made of lags outside the
record, and through a slowly decaying ``1/C`` they would dominate the cost (on the DaISy arm
they held ``c1`` of an ARMAX(8, 8, 1) near 0 where the likelihood's optimum is 0.56).

The predictor divides by ``C`` and ``F``: while the optimiser visits a ``θ`` where either is
unstable, the errors are computed with it projected into the stability region
(:func:`~rplik.polynomial.stability.project_stable`, the stabilised predictor), and an unstable
final ``C`` or ``F`` is projected and reported with a :class:`~rplik.exceptions.StabilityWarning`.

The search starts where :mod:`rplik.polynomial.initial` says (Hannan–Rissanen,
Steiglitz–McBride).
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import least_squares as _scipy_least_squares
from scipy.signal import lfilter

from rplik._reduce import sum_of_squares, weighted_gram
from rplik.exceptions import ConvergenceError, StabilityWarning
from rplik.polynomial.checks import check_record, warn_unstable
from rplik.polynomial.initial import initial_guess
from rplik.polynomial.model import PolynomialModel, polynomials_of
from rplik.polynomial.orders import PolynomialOrders
from rplik.polynomial.regressors import delayed
from rplik.polynomial.stability import is_stable, project_stable

__all__ = ["arma", "armax", "bj", "oe", "prediction_error_fit"]


def armax(
    y: ArrayLike,
    u: ArrayLike,
    *,
    na: int,
    nb: int,
    nc: int,
    nk: int = 1,
    dt: float | bool = True,
    max_nfev: int | None = None,
) -> PolynomialModel:
    """An ARMAX model ``A y = B u + C e`` by prediction-error minimisation (MATLAB's ``armax``).

    Parameters
    ----------
    y, u : array_like, shape (n,)
        Output and input, in their units.
    na, nb, nc, nk : int
        Orders (``nk``: input delay in samples).
    dt : float or True, default True
        Sample time, s.
    max_nfev : int, optional
        Most evaluations of the errors (scipy's default: 100 per parameter).

    Returns
    -------
    PolynomialModel
        With the covariance ``σ² (JᵀJ)⁻¹`` at the minimum.

    Raises
    ------
    ParameterError
        If the orders need more samples than the record has.
    ConvergenceError
        If the optimiser fails.

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.signal import lfilter
    >>> rng = np.random.default_rng(0)
    >>> u, e = rng.normal(size=(2, 3000))
    >>> y = lfilter([0.0, 1.0], [1.0, -0.8], u) + lfilter([1.0, 0.5], [1.0, -0.8], 0.1 * e)
    >>> armax(y, u, na=1, nb=1, nc=1).parameters.round(1).tolist()
    [-0.8, 1.0, 0.5]
    """
    orders = PolynomialOrders("armax", na=na, nb=nb, nc=nc, nk=nk)
    return prediction_error_fit(orders, y, u, dt=dt, max_nfev=max_nfev, owner="armax")


def arma(
    y: ArrayLike, *, na: int, nc: int, dt: float | bool = True, max_nfev: int | None = None
) -> PolynomialModel:
    """An ARMA model ``A y = C e`` by prediction-error minimisation (MATLAB's ``armax`` on a time series).

    Parameters
    ----------
    y : array_like, shape (n,)
        The time series.
    na, nc : int
        Orders of ``A`` and ``C``.
    dt : float or True, default True
        Sample time, s.
    max_nfev : int, optional
        Most evaluations of the errors.

    Returns
    -------
    PolynomialModel

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.signal import lfilter
    >>> y = lfilter([1.0, 0.4], [1.0, -0.6], np.random.default_rng(2).normal(size=4000))
    >>> arma(y, na=1, nc=1).parameters.round(1).tolist()
    [-0.6, 0.4]
    """
    orders = PolynomialOrders("arma", na=na, nc=nc)
    return prediction_error_fit(orders, y, None, dt=dt, max_nfev=max_nfev, owner="arma")


def oe(
    y: ArrayLike,
    u: ArrayLike,
    *,
    nb: int,
    nf: int,
    nk: int = 1,
    dt: float | bool = True,
    max_nfev: int | None = None,
) -> PolynomialModel:
    """An output-error model ``y = B/F u + e`` by prediction-error minimisation (MATLAB's ``oe``).

    Parameters
    ----------
    y, u : array_like, shape (n,)
        Output and input.
    nb, nf, nk : int
        Orders (``nk``: input delay in samples).
    dt : float or True, default True
        Sample time, s.
    max_nfev : int, optional
        Most evaluations of the errors.

    Returns
    -------
    PolynomialModel

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.signal import lfilter
    >>> rng = np.random.default_rng(3)
    >>> u, e = rng.normal(size=(2, 2000))
    >>> y = lfilter([0.0, 0.5], [1.0, -0.9], u) + 0.1 * e
    >>> oe(y, u, nb=1, nf=1).parameters.round(2).tolist()
    [0.5, -0.9]
    """
    orders = PolynomialOrders("oe", nb=nb, nf=nf, nk=nk)
    return prediction_error_fit(orders, y, u, dt=dt, max_nfev=max_nfev, owner="oe")


def bj(
    y: ArrayLike,
    u: ArrayLike,
    *,
    nb: int,
    nc: int,
    nd: int,
    nf: int,
    nk: int = 1,
    dt: float | bool = True,
    max_nfev: int | None = None,
) -> PolynomialModel:
    """A Box-Jenkins model ``y = B/F u + C/D e`` by prediction-error minimisation (MATLAB's ``bj``).

    Parameters
    ----------
    y, u : array_like, shape (n,)
        Output and input.
    nb, nc, nd, nf, nk : int
        Orders (``nk``: input delay in samples).
    dt : float or True, default True
        Sample time, s.
    max_nfev : int, optional
        Most evaluations of the errors.

    Returns
    -------
    PolynomialModel

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.signal import lfilter
    >>> rng = np.random.default_rng(4)
    >>> u, e = rng.normal(size=(2, 4000))
    >>> y = lfilter([0.0, 1.0], [1.0, -0.7], u) + lfilter([1.0], [1.0, -0.9], 0.3 * e)
    >>> bj(y, u, nb=1, nc=0, nd=1, nf=1).parameters.round(1).tolist()
    [1.0, -0.9, -0.7]
    """
    orders = PolynomialOrders("bj", nb=nb, nc=nc, nd=nd, nf=nf, nk=nk)
    return prediction_error_fit(orders, y, u, dt=dt, max_nfev=max_nfev, owner="bj")


def prediction_error_fit(
    orders: PolynomialOrders,
    y: ArrayLike,
    u: ArrayLike | None,
    *,
    dt: float | bool = True,
    initial_parameters: ArrayLike | None = None,
    max_nfev: int | None = None,
    owner: str = "prediction_error_fit",
) -> PolynomialModel:
    """Minimise the prediction errors of any polynomial structure (the engine of :func:`armax` and kin).

    Parameters
    ----------
    orders : PolynomialOrders
        The structure (any family; AR and ARX give the least-squares answer iteratively).
    y, u : array_like, shape (n,)
        Output and input (None without one).
    dt : float or True, default True
        Sample time, s.
    initial_parameters : array_like, optional
        Where the search starts (default: the family's usual start, see the module).
    max_nfev : int, optional
        Most evaluations of the errors.
    owner : str, optional
        The function named in messages.

    Returns
    -------
    PolynomialModel
        ``meta`` holds the optimiser's ``nfev``, ``status`` and ``message``, and ``"projected"``
        (the polynomials projected into the stability region at the end).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.signal import lfilter
    >>> u = np.random.default_rng(5).normal(size=500)
    >>> y = lfilter([0.0, 2.0], [1.0, -0.5], u)
    >>> o = PolynomialOrders("oe", nb=1, nf=1)
    >>> prediction_error_fit(o, y, u).parameters.round(8).tolist()
    [2.0, -0.5]
    """
    yy, uu = check_record(orders, y, u, owner)
    orders.check_samples(yy.shape[0], owner)
    start = orders.max_lag
    theta0 = (
        initial_guess(orders, yy, uu)
        if initial_parameters is None
        else np.asarray(initial_parameters, dtype=float).reshape(orders.n_params)
    )

    def fun(theta: NDArray[np.float64]) -> NDArray[np.float64]:
        return _errors(orders, theta, yy, uu)[0][start:]

    def jac(theta: NDArray[np.float64]) -> NDArray[np.float64]:
        return error_jacobian(orders, theta, yy, uu)[start:]

    with np.errstate(over="ignore", invalid="ignore"):
        res = _scipy_least_squares(
            fun, theta0, jac=jac, method="lm", xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=max_nfev
        )
    if res.status <= 0 or not np.all(np.isfinite(res.x)):
        raise ConvergenceError(
            f"{owner}: the prediction-error minimisation of {orders.describe()} failed "
            f"({res.message}). Try lower orders, or initial_parameters from a simpler model."
        )
    theta, projected = stabilised_parameters(orders, res.x)
    if projected:
        warnings.warn(
            f"{owner}: the estimated {' and '.join(projected)} of {orders.describe()} "
            f"{'was' if len(projected) == 1 else 'were'} unstable and projected into the "
            "stability region (unstable roots reflected), so the predictor stays stable.",
            StabilityWarning,
            stacklevel=3,  # the caller of armax, oe, bj, arma or estimate
        )
    eps = _errors(orders, theta, yy, uu)[0][start:]
    J = error_jacobian(orders, theta, yy, uu)[start:]
    N, d = eps.shape[0], orders.n_params
    sse = sum_of_squares(eps)
    sigma2 = sse / max(N - d, 1)
    gram = weighted_gram(J, np.ones(N))
    cov = sigma2 * np.linalg.pinv(gram, hermitian=True)
    model = PolynomialModel(
        orders,
        theta,
        dt=dt,
        noise_variance=sigma2,
        covariance=cov,
        loss=sse / N,
        n_samples=N,
        method="prediction error",
        meta={"nfev": int(res.nfev), "status": int(res.status), "message": res.message,
              "projected": projected},
    )  # fmt: skip
    warn_unstable(orders, polynomials_of(orders, theta), owner, "A")
    return model


def stabilised_parameters(
    orders: PolynomialOrders, theta: NDArray[np.float64]
) -> tuple[NDArray[np.float64], list[str]]:
    """``θ`` with ``C`` and ``F`` projected into the stability region; which were projected."""
    polys = polynomials_of(orders, theta)
    out = np.array(theta, dtype=float, copy=True)
    sl = orders.slices()
    projected = []
    for letter in ("C", "F"):
        if sl[letter.lower()].stop > sl[letter.lower()].start and not is_stable(polys[letter]):
            out[sl[letter.lower()]] = project_stable(polys[letter])[1:]
            projected.append(f"{letter}(q)")
    return out, projected


def _stable(poly: NDArray[np.float64]) -> NDArray[np.float64]:
    return poly if is_stable(poly) else project_stable(poly)


def _errors(
    orders: PolynomialOrders,
    theta: NDArray[np.float64],
    y: NDArray[np.float64],
    u: NDArray[np.float64] | None,
) -> tuple[NDArray[np.float64], dict[str, Any]]:
    """``ε`` with the stabilised predictor, and the signals the Jacobian reuses.

    ``v = A y - B/F u`` is set to zero before ``max_lag`` (conditional least squares: the
    errors before the first fitted sample, whose lags reach outside the record, are taken as
    zero), so that a slowly decaying ``1/C`` does not carry those samples' garbage into the
    cost and pull ``C`` towards 1.
    """
    p = polynomials_of(orders, theta)
    C, F = _stable(p["C"]), _stable(p["F"])
    w = lfilter(p["B"], F, u) if u is not None and orders.nb else np.zeros_like(y)
    v = lfilter(p["A"], [1.0], y) - w
    v[: orders.max_lag] = 0.0
    eps = lfilter(p["D"], C, v)
    return eps, {"p": p, "C": C, "F": F, "w": w, "v": v, "eps": eps}


def error_jacobian(
    orders: PolynomialOrders,
    theta: NDArray[np.float64],
    y: NDArray[np.float64],
    u: NDArray[np.float64] | None,
) -> NDArray[np.float64]:
    """``∂ε/∂θ`` of every sample, ``(n, n_params)`` (the module's formulas, stabilised predictor).

    The derivatives of ``v`` (``y(t-i)`` for ``a_i``, ``-u(t-nk-j)/F`` for ``b_j``,
    ``w(t-i)/F`` for ``f_i``) are zeroed before ``max_lag`` as ``v`` is, then filtered by
    ``D/C``.

    Parameters
    ----------
    orders : PolynomialOrders
        The structure.
    theta : numpy.ndarray, shape (n_params,)
        Where to differentiate.
    y, u : numpy.ndarray, shape (n,)
        Output and input (None without one).

    Returns
    -------
    numpy.ndarray, shape (n, n_params)

    Examples
    --------
    >>> o = PolynomialOrders("arx", na=1, nb=1)
    >>> y, u = np.array([1.0, 2.0, 3.0]), np.array([1.0, 0.0, 1.0])
    >>> error_jacobian(o, np.array([0.5, 1.0]), y, u).tolist()  # [y(t-1), -u(t-1)], t >= 1
    [[0.0, 0.0], [1.0, -1.0], [2.0, 0.0]]
    """
    _, s = _errors(orders, theta, y, u)
    p, C, F = s["p"], s["C"], s["F"]
    lag = orders.max_lag
    dv: list[NDArray[np.float64]] = []
    dv += [delayed(y, i) for i in range(1, orders.na + 1)]
    if orders.nb:
        uF = lfilter([1.0], F, u)
        dv += [-delayed(uF, orders.nk + j) for j in range(orders.nb)]
    cols = []
    for col in dv:
        col[:lag] = 0.0
        cols.append(lfilter(p["D"], C, col))
    cols += [-lfilter([1.0], C, delayed(s["eps"], i)) for i in range(1, orders.nc + 1)]
    cols += [lfilter([1.0], C, delayed(s["v"], i)) for i in range(1, orders.nd + 1)]
    if orders.nf:
        wF = lfilter([1.0], F, s["w"])
        for i in range(1, orders.nf + 1):
            col = delayed(wF, i)
            col[:lag] = 0.0
            cols.append(lfilter(p["D"], C, col))
    return np.column_stack(cols)
