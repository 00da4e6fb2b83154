"""Order selection: every candidate estimated on the first part of a record, scored on the rest.

:func:`select_orders` fits each orders of a grid (:func:`order_grid`) on the first
``n_estimation`` samples and reports, per candidate, the validation fit (NRMSE, percent, of
the simulation and of the one-step prediction, scored on the samples after ``n_estimation``
of a run over the whole record) and Akaike's and Schwarz's criteria on the estimation part
(``N ln V + 2d`` and ``N ln V + d ln N``, ``V`` the mean squared prediction error). The best
candidate is the one with the highest validation fit (``criterion="fit"``, MATLAB's
``arxstruc``/``selstruc`` on validation data) or the lowest criterion.
"""

from __future__ import annotations

import itertools
import math
import warnings
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rplik._validation import check_choice, check_int
from rplik.exceptions import ParameterError, RplikError, StabilityWarning
from rplik.polynomial.batch import least_squares
from rplik.polynomial.checks import check_record
from rplik.polynomial.model import PolynomialModel
from rplik.polynomial.orders import FAMILIES, PolynomialOrders
from rplik.polynomial.pem import prediction_error_fit

__all__ = ["OrderSelection", "estimate", "order_grid", "select_orders"]


def estimate(
    family: str,
    y: ArrayLike,
    u: ArrayLike | None = None,
    *,
    dt: float | bool = True,
    **orders: int,
) -> PolynomialModel:
    """The batch estimate of one family: least squares for AR/ARX, prediction error otherwise.

    Parameters
    ----------
    family : {"ar", "arx", "arma", "armax", "oe", "bj"}
        The model family.
    y, u : array_like, shape (n,)
        Output and input (None for AR and ARMA).
    dt : float or True, default True
        Sample time, s.
    **orders : int
        The family's orders (``na=2, nb=2, nk=1``).

    Returns
    -------
    PolynomialModel

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.signal import lfilter
    >>> u = np.random.default_rng(0).normal(size=300)
    >>> y = lfilter([0.0, 1.0], [1.0, -0.5], u)
    >>> estimate("arx", y, u, na=1, nb=1).parameters.round(8).tolist()
    [-0.5, 1.0]
    """
    po = PolynomialOrders(family, **orders)
    if po.family in ("ar", "arx"):
        return least_squares(po, y, u, dt=dt, initial="data", owner=po.family)
    return prediction_error_fit(po, y, u, dt=dt, owner=po.family)


def order_grid(family: str, **ranges: int | Iterable[int]) -> list[dict[str, int]]:
    """Every combination of the given orders (an int is one value, an iterable many).

    Parameters
    ----------
    family : str
        The model family (its orders not given take their smallest allowed value).
    **ranges : int or iterable of int
        Values per order.

    Returns
    -------
    list of dict
        One ``{order: value}`` per candidate, in the product's order.

    Raises
    ------
    ParameterError
        If an order is not the family's or a combination is invalid.

    Examples
    --------
    >>> order_grid("arx", na=[1, 2], nb=[1, 2], nk=1)[:2]
    [{'na': 1, 'nb': 1, 'nk': 1}, {'na': 1, 'nb': 2, 'nk': 1}]
    """
    check_choice(family, "family", tuple(FAMILIES), "order_grid")
    names = list(ranges)
    for name in names:
        if name not in FAMILIES[family]:
            raise ParameterError(
                f"order_grid: {family.upper()} models have no '{name}' order (their orders are "
                f"{', '.join(FAMILIES[family])})."
            )
    values = [[v] if isinstance(v, (int, np.integer)) else list(v) for v in ranges.values()]
    grid = [dict(zip(names, combo, strict=True)) for combo in itertools.product(*values)]
    for g in grid:
        PolynomialOrders(family, **g)
    return grid


@dataclass(frozen=True)
class OrderSelection:
    """The candidates of :func:`select_orders`, their scores and the chosen orders.

    Attributes
    ----------
    family : str
        The model family.
    criterion : str
        ``"fit"``, ``"aic"`` or ``"bic"``.
    kind : str
        Which validation fit ``"fit"`` maximises: ``"simulation"`` or ``"prediction"``.
    rows : list of dict
        One per candidate: its orders, ``n_params``, ``loss`` (output units²), ``aic``,
        ``bic``, ``fit_simulation`` and ``fit_prediction`` (percent, on the validation part),
        ``stable`` and ``note`` (why a candidate could not be fitted, or its warnings).
    best : dict
        The orders of the chosen candidate.
    models : list of PolynomialModel or None
        The fitted candidates (None where the fit failed).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.signal import lfilter
    >>> rng = np.random.default_rng(1)
    >>> u, e = rng.normal(size=(2, 1000))
    >>> y = lfilter([0.0, 1.0, 0.5], [1.0, -1.2, 0.5], u) + 0.05 * e
    >>> sel = select_orders(y, u, family="oe", grid=order_grid("oe", nb=[1, 2], nf=[1, 2]),
    ...                     n_estimation=600)
    >>> sel.best
    {'nb': 2, 'nf': 2, 'nk': 1}
    """

    family: str
    criterion: str
    kind: str
    rows: list[dict[str, Any]]
    best: dict[str, int]
    models: list[PolynomialModel | None] = field(repr=False)

    @property
    def best_model(self) -> PolynomialModel:
        """The fitted model of :attr:`best`."""
        index = next(i for i, r in enumerate(self.rows) if _orders_of(r, self.family) == self.best)
        model = self.models[index]
        assert model is not None  # the best row is always a fitted one
        return model

    def to_frame(self) -> Any:
        """The rows as a pandas DataFrame, one row per candidate.

        Returns
        -------
        pandas.DataFrame
        """
        import pandas as pd

        return pd.DataFrame(self.rows)


def _orders_of(row: Mapping[str, Any], family: str) -> dict[str, int]:
    return {n: row[n] for n in FAMILIES[family] if n in row}


def select_orders(
    y: ArrayLike,
    u: ArrayLike | None = None,
    *,
    family: str = "arx",
    grid: Iterable[Mapping[str, int]],
    n_estimation: int,
    criterion: str = "fit",
    kind: str = "simulation",
    dt: float | bool = True,
) -> OrderSelection:
    """Fit every candidate of ``grid`` on the first ``n_estimation`` samples and score it (see the module).

    Parameters
    ----------
    y, u : array_like, shape (n,)
        The whole record (``u`` None for AR and ARMA).
    family : str, default "arx"
        The model family.
    grid : iterable of dict
        Candidate orders (see :func:`order_grid`).
    n_estimation : int
        Samples of the estimation part; the rest validates.
    criterion : {"fit", "aic", "bic"}, default "fit"
        How the best candidate is chosen.
    kind : {"simulation", "prediction"}, default "simulation"
        The validation fit that ``criterion="fit"`` maximises (a time-series family has only
        ``"prediction"``).
    dt : float or True, default True
        Sample time, s.

    Returns
    -------
    OrderSelection

    Raises
    ------
    ParameterError
        If no candidate can be fitted (each row's ``note`` says why), or a setting is invalid.

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.signal import lfilter
    >>> rng = np.random.default_rng(2)
    >>> u, e = rng.normal(size=(2, 800))
    >>> y = lfilter([0.0, 1.0], [1.0, -1.5, 0.7], u) + lfilter([1.0], [1.0, -1.5, 0.7], 0.1 * e)
    >>> grid = order_grid("arx", na=[1, 2, 3], nb=[1, 2], nk=1)
    >>> sel = select_orders(y, u, family="arx", grid=grid, n_estimation=500, criterion="bic")
    >>> sel.best
    {'na': 2, 'nb': 1, 'nk': 1}
    """
    check_choice(criterion, "criterion", ("fit", "aic", "bic"), "select_orders")
    check_choice(kind, "kind", ("simulation", "prediction"), "select_orders")
    check_choice(family, "family", tuple(FAMILIES), "select_orders")
    grid = [dict(g) for g in grid]
    if not grid:
        raise ParameterError("The 'grid' argument of select_orders holds no candidate.")
    probe = PolynomialOrders(family, **grid[0])
    yy, uu = check_record(probe, y, u, "select_orders")
    n = yy.shape[0]
    n_est = check_int(n_estimation, "n_estimation", "select_orders")
    if n_est >= n:
        raise ParameterError(
            f"The 'n_estimation' parameter of select_orders must leave samples to validate "
            f"on: below {n}. Got {n_est} instead."
        )
    if not probe.has_input and kind == "simulation" and criterion == "fit":
        kind = "prediction"
    rows: list[dict[str, Any]] = []
    models: list[PolynomialModel | None] = []
    for g in grid:
        orders = PolynomialOrders(family, **g)
        row: dict[str, Any] = {**_orders_of(vars(orders), family), "n_params": orders.n_params}
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", StabilityWarning)
                model = estimate(family, yy[:n_est], None if uu is None else uu[:n_est], dt=dt, **g)
        except RplikError as exc:
            row.update(loss=math.nan, aic=math.nan, bic=math.nan, fit_simulation=math.nan,
                       fit_prediction=math.nan, stable=False, note=str(exc).split(". ")[0])  # fmt: skip
            rows.append(row)
            models.append(None)
            continue
        radius = model.denominator_radius()
        stable = all(radius.get(p, 0.0) < 1.0 for p in ("A", "F"))
        sim = model.fit(yy, uu, kind="simulation", start=n_est) if uu is not None else math.nan
        pred = model.fit(yy, uu, kind="prediction", start=n_est)
        row.update(loss=model.loss, aic=model.aic, bic=model.bic, fit_simulation=sim,
                   fit_prediction=pred, stable=stable,
                   note="; ".join(str(w.message).split(": ", 1)[-1][:60] for w in caught))  # fmt: skip
        rows.append(row)
        models.append(model)
    fitted = [i for i, m in enumerate(models) if m is not None]
    if not fitted:
        raise ParameterError(
            "select_orders: no candidate of the grid could be fitted: "
            + "; ".join(f"{_orders_of(r, family)}: {r['note']}" for r in rows)
        )
    if criterion == "fit":
        key = f"fit_{kind}"
        best = max(fitted, key=lambda i: _finite_or(rows[i][key], -math.inf))
    else:
        best = min(fitted, key=lambda i: _finite_or(rows[i][criterion], math.inf))
    return OrderSelection(family, criterion, kind, rows, _orders_of(rows[best], family), models)


def _finite_or(value: float, default: float) -> float:
    return value if math.isfinite(value) else default
