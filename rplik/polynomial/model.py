"""An estimated polynomial model: its polynomials, transfer functions, predictions and fit.

:class:`PolynomialModel` is what every estimator of :mod:`rplik.polynomial` hands back, batch
or recursive (``RecursiveARX(...).to_model()``): the orders, the parameter vector
``θ = [a, b, c, d, f]`` and what is known of its uncertainty. It converts to python-control
(:meth:`~PolynomialModel.to_tf`, :meth:`~PolynomialModel.noise_tf`: discrete, with the sample
time), simulates, predicts one step ahead and scores itself (NRMSE fit, AIC, BIC).

Signals before the first sample are taken as zero (the filters start at rest), in
:meth:`~PolynomialModel.simulate`, :meth:`~PolynomialModel.predict` and the recursive estimators
alike. To validate on the tail of a record, run the model over the whole record and score the
tail (``fit(..., start=n_est)``): the predictions of the tail then use only the model, the inputs
and, for one-step predictions, the outputs before each sample.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.signal import lfilter

from rplik._validation import as_finite_array, check_choice, check_int
from rplik.exceptions import ParameterError, ShapeError
from rplik.metrics import nrmse_fit
from rplik.polynomial.orders import PolynomialOrders
from rplik.polynomial.stability import root_radius

__all__ = ["PolynomialModel", "polynomials_of"]


def polynomials_of(orders: PolynomialOrders, theta: ArrayLike) -> dict[str, NDArray[np.float64]]:
    """The polynomials ``A, B, C, D, F`` of ``θ`` as coefficient arrays in powers of ``q⁻¹``.

    Parameters
    ----------
    orders : PolynomialOrders
        The model's orders.
    theta : array_like, shape (n_params,)
        Parameters ``[a, b, c, d, f]``.

    Returns
    -------
    dict
        ``"A"``, ``"C"``, ``"D"``, ``"F"``: monic ``[1, c1, ...]``; ``"B"``: ``nk`` zeros then the
        ``nb`` coefficients (MATLAB's ``B`` with its leading zeros; ``[]`` without an input).

    Examples
    --------
    >>> o = PolynomialOrders("arx", na=1, nb=2, nk=1)
    >>> {k: v.tolist() for k, v in polynomials_of(o, [-0.5, 1.0, 0.2]).items()}
    {'A': [1.0, -0.5], 'B': [0.0, 1.0, 0.2], 'C': [1.0], 'D': [1.0], 'F': [1.0]}
    """
    th = np.asarray(theta, dtype=float)
    sl = orders.slices()
    out = {p.upper(): np.concatenate([[1.0], th[sl[p]]]) for p in ("a", "c", "d", "f")}
    out["B"] = np.concatenate([np.zeros(orders.nk), th[sl["b"]]]) if orders.nb else np.zeros(0)
    return {k: out[k] for k in ("A", "B", "C", "D", "F")}


@dataclass(frozen=True)
class PolynomialModel:
    """A polynomial model ``A y = B/F u + C/D e`` with its parameters and their uncertainty.

    Parameters
    ----------
    orders : PolynomialOrders
        Family and orders.
    parameters : array_like, shape (n_params,)
        ``θ = [a, b, c, d, f]`` (the absent polynomials left out); ``b`` in output units per
        input unit, the others dimensionless.
    dt : float or True, default True
        Sample time, s (True: discrete with an unspecified sample time).
    noise_variance : float, default NaN
        Variance of ``e``, output units²; NaN when unknown.
    covariance : array_like, shape (n_params, n_params), optional
        Covariance of ``θ`` (NaN-free), in the parameters' units².
    loss : float, default NaN
        Mean squared one-step prediction error on the estimation data, output units².
    n_samples : int, default 0
        Number of prediction errors ``loss`` averages.
    method : str, optional
        How the model was estimated (e.g. ``"least squares"``, ``"prediction error"``).
    meta : dict, optional
        Anything else worth keeping (the optimiser's status, the recursive estimator's repr).

    Attributes
    ----------
    A, B, C, D, F : numpy.ndarray
        The polynomials in powers of ``q⁻¹`` (see :func:`polynomials_of`).

    Examples
    --------
    >>> m = PolynomialModel(PolynomialOrders("arx", na=1, nb=1, nk=1), [-0.5, 2.0], dt=0.1)
    >>> m.B.tolist(), m.parameter_names
    ([0.0, 2.0], ['a1', 'b1'])
    >>> g = m.to_tf()
    >>> g.dt, round(float(np.real(g(1.0))), 12)  # static gain 2 / (1 - 0.5)
    (0.1, 4.0)
    >>> m.simulate([1.0, 1.0, 1.0]).tolist()
    [0.0, 2.0, 3.0]
    """

    orders: PolynomialOrders
    parameters: NDArray[np.float64]
    dt: float | bool = True
    noise_variance: float = math.nan
    covariance: NDArray[np.float64] | None = None
    loss: float = math.nan
    n_samples: int = 0
    method: str = ""
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.orders, PolynomialOrders):
            raise ParameterError(
                "The 'orders' argument of PolynomialModel must be a PolynomialOrders. Got "
                f"{type(self.orders).__name__} instead."
            )
        d = self.orders.n_params
        theta = as_finite_array(self.parameters, "parameters", (d,), "PolynomialModel")
        object.__setattr__(self, "parameters", theta)
        if self.covariance is not None:
            cov = as_finite_array(self.covariance, "covariance", (d, d), "PolynomialModel")
            object.__setattr__(self, "covariance", cov)
        polys = polynomials_of(self.orders, theta)
        for name, value in polys.items():
            object.__setattr__(self, f"_{name}", value)

    # -- the polynomials ------------------------------------------------------------------------
    @property
    def A(self) -> NDArray[np.float64]:
        """``A(q)``, monic, in powers of ``q⁻¹``."""
        return self._A.copy()  # type: ignore[attr-defined]

    @property
    def B(self) -> NDArray[np.float64]:
        """``B(q)`` with ``nk`` leading zeros, in output units per input unit."""
        return self._B.copy()  # type: ignore[attr-defined]

    @property
    def C(self) -> NDArray[np.float64]:
        """``C(q)``, monic."""
        return self._C.copy()  # type: ignore[attr-defined]

    @property
    def D(self) -> NDArray[np.float64]:
        """``D(q)``, monic."""
        return self._D.copy()  # type: ignore[attr-defined]

    @property
    def F(self) -> NDArray[np.float64]:
        """``F(q)``, monic."""
        return self._F.copy()  # type: ignore[attr-defined]

    @property
    def family(self) -> str:
        """The model family (``"arx"``, ``"armax"``, ...)."""
        return self.orders.family

    @property
    def parameter_names(self) -> list[str]:
        """Names of the entries of :attr:`parameters` (``a1``, ``b1``, ...)."""
        return self.orders.parameter_names()

    @property
    def std(self) -> NDArray[np.float64] | None:
        """Standard deviations of the parameters (square roots of the covariance's diagonal)."""
        if self.covariance is None:
            return None
        return np.sqrt(np.clip(np.diag(self.covariance), 0.0, None))

    @property
    def aic(self) -> float:
        """Akaike's criterion ``N ln(loss) + 2 d`` on the estimation data (smaller is better)."""
        return self.n_samples * math.log(self.loss) + 2.0 * self.orders.n_params

    @property
    def bic(self) -> float:
        """The Bayesian (Schwarz) criterion ``N ln(loss) + d ln N`` (smaller is better)."""
        return self.n_samples * math.log(self.loss) + self.orders.n_params * math.log(
            self.n_samples
        )

    def denominator_radius(self) -> dict[str, float]:
        """Largest root modulus of each denominator that a simulation or prediction divides by.

        Returns
        -------
        dict
            ``{"A": ..., "F": ..., "C": ..., "D": ...}`` for the polynomials the family has
            (``A F`` is the simulation's denominator, ``C F`` the one-step predictor's);
            each stable when below 1.
        """
        counts = self.orders.counts()
        return {
            p.upper(): root_radius(getattr(self, f"_{p.upper()}"))
            for p in ("a", "f", "c", "d")
            if counts[p]
        }

    # -- python-control -------------------------------------------------------------------------
    def to_tf(self) -> Any:
        """The transfer function from ``u`` to ``y``, ``B(z) / (A(z) F(z))``, discrete.

        Returns
        -------
        control.TransferFunction
            With sampling time :attr:`dt`, input ``u`` and output ``y``.

        Raises
        ------
        ParameterError
            For AR and ARMA models, which have no input.
        """
        if not self.orders.has_input:
            raise ParameterError(
                f"{self.family.upper()} models have no input; use noise_tf() for the "
                "noise model C / (A D)."
            )
        return _tf(self._B, np.convolve(self._A, self._F), self.dt, "u", "y")  # type: ignore[attr-defined]

    def noise_tf(self) -> Any:
        """The transfer function from ``e`` to ``y``, ``C(z) / (A(z) D(z))``, discrete.

        Returns
        -------
        control.TransferFunction
            With sampling time :attr:`dt`, input ``e`` and output ``y``.
        """
        return _tf(self._C, np.convolve(self._A, self._D), self.dt, "e", "y")  # type: ignore[attr-defined]

    # -- signals --------------------------------------------------------------------------------
    def _signals(
        self, y: ArrayLike | None, u: ArrayLike | None, owner: str
    ) -> tuple[NDArray[np.float64] | None, NDArray[np.float64] | None]:
        yy = None if y is None else as_finite_array(y, "y", (None,), owner)
        if self.orders.has_input:
            if u is None:
                raise ParameterError(f"{owner}: {self.family.upper()} models need the input 'u'.")
            uu = as_finite_array(u, "u", (None,), owner)
            if yy is not None and uu.shape != yy.shape:
                raise ShapeError(
                    f"The 'u' and 'y' arguments of {owner} must have the same length. Got "
                    f"{uu.shape[0]} and {yy.shape[0]} instead."
                )
            return yy, uu
        if u is not None:
            raise ParameterError(f"{owner}: {self.family.upper()} models have no input 'u'.")
        return yy, None

    def simulate(
        self, u: ArrayLike | None = None, e: ArrayLike | None = None
    ) -> NDArray[np.float64]:
        """The output ``y = B/(A F) u + C/(A D) e`` from rest.

        Parameters
        ----------
        u : array_like, shape (n,), optional
            Input, in the input's unit (required when the model has one).
        e : array_like, shape (n,), optional
            Noise sequence, output units (default none: the noise-free simulation).

        Returns
        -------
        numpy.ndarray, shape (n,)
            Simulated output; non-finite values grow out of an unstable ``A F``.
        """
        _, uu = self._signals(None, u, "PolynomialModel.simulate")
        ee = None if e is None else as_finite_array(e, "e", (None,), "PolynomialModel.simulate")
        n = uu.shape[0] if uu is not None else (ee.shape[0] if ee is not None else None)
        if n is None:
            raise ParameterError("PolynomialModel.simulate: give the noise 'e' for a time series.")
        out = np.zeros(n)
        with np.errstate(over="ignore", invalid="ignore"):
            if uu is not None:
                out += lfilter(self._B, np.convolve(self._A, self._F), uu)  # type: ignore[attr-defined]
            if ee is not None:
                if ee.shape[0] != n:
                    raise ShapeError("The 'e' and 'u' arguments of simulate must have one length.")
                out += lfilter(self._C, np.convolve(self._A, self._D), ee)  # type: ignore[attr-defined]
        return out

    def prediction_errors(self, y: ArrayLike, u: ArrayLike | None = None) -> NDArray[np.float64]:
        """One-step prediction errors ``ε = D/C (A y - B/F u)`` from rest.

        Parameters
        ----------
        y : array_like, shape (n,)
            Measured output.
        u : array_like, shape (n,), optional
            Input (required when the model has one).

        Returns
        -------
        numpy.ndarray, shape (n,)
            Output units; they grow without bound when ``C`` or ``F`` is unstable.
        """
        yy, uu = self._signals(y, u, "PolynomialModel.prediction_errors")
        return prediction_errors(self._polys(), yy, uu)  # type: ignore[arg-type]

    def _polys(self) -> dict[str, NDArray[np.float64]]:
        return {k: getattr(self, f"_{k}") for k in ("A", "B", "C", "D", "F")}

    def predict(self, y: ArrayLike, u: ArrayLike | None = None) -> NDArray[np.float64]:
        """One-step-ahead predictions ``ŷ(t | t-1) = y - ε``.

        Parameters
        ----------
        y : array_like, shape (n,)
            Measured output (sample ``t`` enters only the predictions after it).
        u : array_like, shape (n,), optional
            Input.

        Returns
        -------
        numpy.ndarray, shape (n,)
            Predictions, output units.
        """
        yy, _ = self._signals(y, u, "PolynomialModel.predict")
        return yy - self.prediction_errors(y, u)  # type: ignore[operator]

    def fit(
        self,
        y: ArrayLike,
        u: ArrayLike | None = None,
        *,
        kind: str = "simulation",
        start: int = 0,
    ) -> float:
        """NRMSE fit in percent of the simulation or the one-step prediction to ``y``.

        Parameters
        ----------
        y : array_like, shape (n,)
            Measured output.
        u : array_like, shape (n,), optional
            Input (required when the model has one; a time-series model has no simulation).
        kind : {"simulation", "prediction"}, default "simulation"
            Score the noise-free simulation ``B/(A F) u`` or the one-step predictions.
        start : int, default 0
            Score samples ``start`` onwards (the run itself starts at sample 0).

        Returns
        -------
        float
            ``100 (1 - ‖y - ŷ‖ / ‖y - ȳ‖)`` over the scored samples; ``-inf`` when the
            simulation or prediction diverges (an unstable denominator).
        """
        check_choice(kind, "kind", ("simulation", "prediction"), "PolynomialModel.fit")
        yy, uu = self._signals(y, u, "PolynomialModel.fit")
        start = check_int(start, "start", "PolynomialModel.fit", minimum=0)
        if start >= yy.shape[0]:  # type: ignore[union-attr]
            raise ParameterError(
                f"The 'start' parameter of PolynomialModel.fit must be below the record's "
                f"length {yy.shape[0]}. Got {start} instead."  # type: ignore[union-attr]
            )
        if kind == "simulation":
            if uu is None:
                raise ParameterError(
                    f"{self.family.upper()} models have no input to simulate; use kind='prediction'."
                )
            y_hat = self.simulate(uu)
        else:
            with np.errstate(over="ignore", invalid="ignore"):
                y_hat = yy - prediction_errors(self._polys(), yy, uu)  # type: ignore[operator]
        if not np.all(np.isfinite(y_hat[start:])):
            return -math.inf
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            return nrmse_fit(yy[start:], y_hat[start:])  # type: ignore[index,return-value]

    def __repr__(self) -> str:
        theta = np.array2string(self.parameters, precision=4, separator=", ")
        return f"PolynomialModel({self.orders.describe()}, parameters={theta}, dt={self.dt})"


def prediction_errors(
    polys: dict[str, NDArray[np.float64]], y: NDArray[np.float64], u: NDArray[np.float64] | None
) -> NDArray[np.float64]:
    """``ε = D/C (A y - B/F u)`` by :func:`scipy.signal.lfilter`, from rest (unchecked)."""
    with np.errstate(over="ignore", invalid="ignore"):
        v = lfilter(polys["A"], [1.0], y)
        if u is not None and polys["B"].size:
            v = v - lfilter(polys["B"], polys["F"], u)
        return lfilter(polys["D"], polys["C"], v)


def _tf(num: NDArray, den: NDArray, dt: float | bool, inp: str, out: str) -> Any:
    """``num(q⁻¹) / den(q⁻¹)`` as a python-control transfer function in ``z``."""
    import control

    n = max(num.size, den.size)
    num_z = np.concatenate([num, np.zeros(n - num.size)])
    den_z = np.concatenate([den, np.zeros(n - den.size)])
    return control.tf(num_z, den_z, dt, inputs=inp, outputs=out)
