"""Checks shared by the estimators: the record against the orders, and the estimated denominators."""

from __future__ import annotations

import warnings

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array
from rplik.exceptions import ParameterError, ShapeError, StabilityWarning
from rplik.polynomial.orders import PolynomialOrders
from rplik.polynomial.stability import root_radius

__all__ = ["check_record", "warn_unstable"]


def check_record(
    orders: PolynomialOrders, y: ArrayLike, u: ArrayLike | None, owner: str
) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
    """``y`` and ``u`` as finite 1-D float arrays of one length, ``u`` exactly when the model has one.

    Raises
    ------
    ShapeError, NonFiniteError
        On a wrong shape, unequal lengths or NaN/inf (the message gives the first bad index).
    ParameterError
        If ``u`` is missing for a model with an input, or given to a time-series model.
    """
    yy = as_finite_array(y, "y", (None,), owner)
    if orders.has_input:
        if u is None:
            raise ParameterError(f"{owner}: {orders.family.upper()} models need the input 'u'.")
        uu = as_finite_array(u, "u", (None,), owner)
        if uu.shape != yy.shape:
            raise ShapeError(
                f"The 'u' and 'y' arguments of {owner} must have the same length. Got "
                f"{uu.shape[0]} and {yy.shape[0]} instead."
            )
        return yy, uu
    if u is not None:
        raise ParameterError(f"{owner}: {orders.family.upper()} models have no input 'u'.")
    return yy, None


def warn_unstable(
    orders: PolynomialOrders,
    polys: dict[str, NDArray[np.float64]],
    owner: str,
    which: str = "AF",
    stacklevel: int = 4,
) -> None:
    """Warn (:class:`StabilityWarning`) for each unstable polynomial among ``which``, naming the orders.

    An unstable ``A`` or ``F`` makes the simulation ``B/(A F) u`` diverge (the one-step
    predictor of an ARX model stays finite: it divides by nothing). ``stacklevel`` counts from
    here to the user's call (4: warn_unstable, the fit, the public function, the user).
    """
    for letter in which:
        count = getattr(orders, f"n{letter.lower()}")
        if not count:
            continue
        radius = root_radius(polys[letter])
        if radius >= 1.0:
            warnings.warn(
                f"{owner}: the estimated {letter}(q) of {orders.describe()} is unstable (largest "
                f"root modulus {radius:.6g} >= 1): the model's simulation diverges. The data may "
                f"not support n{letter.lower()}={count}; try other orders or another family.",
                StabilityWarning,
                stacklevel=stacklevel,
            )
