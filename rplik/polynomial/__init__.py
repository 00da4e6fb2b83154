"""Polynomial input-output models, recursive and batch: AR, ARX, ARMA, ARMAX, OE, Box-Jenkins.

The family ``A(q) y = B(q)/F(q) u + C(q)/D(q) e`` with MATLAB's order names ``na, nb, nc, nd,
nf, nk`` (:class:`PolynomialOrders`):

- **recursive** (MATLAB's online estimators): :class:`RecursiveAR`, :class:`RecursiveARX`
  (least squares on the lagged data), :class:`RecursiveARMA`, :class:`RecursiveARMAX`
  (extended least squares), :class:`RecursiveOE`, :class:`RecursiveBJ` (recursive prediction
  error with filtered regressors and a stability projection), each with the methods of
  :mod:`rplik.filters` (forgetting, Kalman, normalised gradient, gradient, finite window), the
  estimators' protocol (``predict``, ``update``, ``batch_filter``, ``step``,
  ``enable_adaptation``, ``set_params``) and a python-control block
  (:func:`polynomial_system`);
- **batch**: :func:`ar`, :func:`arx` (least squares), :func:`arma`, :func:`armax`, :func:`oe`,
  :func:`bj` (prediction-error minimisation with scipy), and order selection by validation
  fit and information criteria (:func:`select_orders`);
- every estimate is a :class:`PolynomialModel`: a discrete ``control.TransferFunction`` with
  its sample time (``to_tf``), simulation, one-step prediction, NRMSE fit.

A recursive ARX estimator also exists as dependency-free C99 for a controller:
:func:`export_c` (``rplik export-c``).
"""

from __future__ import annotations

from rplik.polynomial.batch import ar, arx
from rplik.polynomial.block import polynomial_system
from rplik.polynomial.codegen import C_METHODS, export_c
from rplik.polynomial.data import IOData, sample_time
from rplik.polynomial.families import (
    RecursiveAR,
    RecursiveARMA,
    RecursiveARMAX,
    RecursiveARX,
    RecursiveBJ,
    RecursiveOE,
)
from rplik.polynomial.model import PolynomialModel, polynomials_of
from rplik.polynomial.orders import FAMILIES, PolynomialOrders
from rplik.polynomial.pem import arma, armax, bj, oe
from rplik.polynomial.recursive import RECURSIVE_METHODS
from rplik.polynomial.selection import OrderSelection, estimate, order_grid, select_orders
from rplik.polynomial.stability import is_stable, project_stable

__all__ = [
    "C_METHODS",
    "FAMILIES",
    "RECURSIVE_METHODS",
    "IOData",
    "OrderSelection",
    "PolynomialModel",
    "PolynomialOrders",
    "RecursiveAR",
    "RecursiveARMA",
    "RecursiveARMAX",
    "RecursiveARX",
    "RecursiveBJ",
    "RecursiveOE",
    "ar",
    "arma",
    "armax",
    "arx",
    "bj",
    "estimate",
    "export_c",
    "is_stable",
    "oe",
    "order_grid",
    "polynomial_system",
    "polynomials_of",
    "project_stable",
    "sample_time",
    "select_orders",
]
