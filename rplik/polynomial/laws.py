"""One sample of each recursive algorithm: the regressor before the update, the memory after it.

Every recursive polynomial model runs the same loop (:mod:`rplik.polynomial.recursive`): its
law forms the prediction ``ŷ(t)`` and the regressor ``ψ(t)`` from its registers, a
linear-in-parameters estimator of :mod:`rplik.filters` takes the sample, and the law pushes the
sample's signals into its registers with the new estimate. The three laws:

- :class:`LeastSquaresLaw` (AR, ARX): ``ψ = φ = [-y(t-1..t-na), u(t-nk..t-nk-nb+1)]``,
  ``ŷ = φᵀθ``: recursive least squares on the lagged data.
- :class:`PseudoLinearLaw` (ARMA, ARMAX): extended least squares, Ljung's recursive
  pseudo-linear regression: ``φ`` also holds the past residuals ``ε(t-1..t-nc)``, each the
  a-posteriori residual ``y - φᵀθ(t)`` of its sample.
- :class:`PredictionErrorLaw` (OE, BJ): the recursive prediction-error method (Gauss–Newton) for
  ``y = B/F u + C/D e``. With ``w = B/F u`` (the noise-free output), ``v = y - w`` and
  ``ε = D/C v``, the prediction is ``ŷ = w - Σ d_i v(t-i) + Σ c_i ε(t-i)``, and the gradient
  ``ψ = ∂ŷ/∂θ`` is made of filtered regressors::

      ψ = [ũ(t-nk..), ε̃(t-1..t-nc), -ṽ(t-1..t-nd), -w̃(t-1..t-nf)]
      ũ = D/(C F) u,  w̃ = D/(C F) w,  ε̃ = ε / C,  ṽ = v / C

  filtered with the current estimates of ``C``, ``D`` and ``F``. The estimator then sees the
  pseudo-measurement ``z = ε + ψᵀθ`` with regressor ``ψ``: its innovation ``z - ψᵀθ`` is the
  prediction error ``ε`` and its gain ``K = Pψ / (λ + ψᵀPψ)``, which is exactly the
  Gauss–Newton step of RPEM (Ljung & Söderström, 1983) with any of the estimators' methods.

Signals before the first sample are zero. The arithmetic of each law is a compiled kernel of
:mod:`rplik.polynomial._kernels`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from rplik.polynomial import _kernels
from rplik.polynomial.orders import PolynomialOrders
from rplik.polynomial.registers import Registers

__all__ = ["LAWS", "LeastSquaresLaw", "PredictionErrorLaw", "PseudoLinearLaw"]


class LeastSquaresLaw:
    """AR and ARX: the lagged regressor (see the module).

    Parameters
    ----------
    orders : PolynomialOrders
        ``na``, ``nb``, ``nk``.

    Attributes
    ----------
    lengths : dict
        The registers: ``y`` (``na``), ``u`` (``nk + nb - 1``), ``e`` (``nc``, ARMA/ARMAX).
    pseudo_measurement : bool
        False: the estimator sees ``z = y`` itself.
    denominators : tuple of str
        Polynomials checked for stability after each update (none).

    Examples
    --------
    >>> law = LeastSquaresLaw(PolynomialOrders("arx", na=1, nb=1, nk=1))
    >>> reg = Registers(law.lengths)
    >>> law.advance(reg, np.array([-0.5, 2.0]), 1.0, 3.0, np.zeros(2), None)
    >>> y_hat, phi, _ = law.regress(reg, np.array([-0.5, 2.0]), 0.0)
    >>> phi.tolist(), y_hat
    ([-1.0, 3.0], 6.5)
    """

    pseudo_measurement = False
    denominators: tuple[str, ...] = ()
    _residuals = False

    def __init__(self, orders: PolynomialOrders) -> None:
        self.orders = orders
        self.na, self.nb, self.nk, self.nc = orders.na, orders.nb, orders.nk, orders.nc
        self.d = orders.n_params
        self.lengths = {"y": self.na, "u": self.nk + self.nb - 1 if self.nb else 0, "e": self.nc}
        self._oy, self._ou, self._oe = 0, self.na, self.na + self.lengths["u"]

    def regress(
        self, reg: Registers, theta: NDArray[np.float64], u: float
    ) -> tuple[float, NDArray[np.float64], Any]:
        """``(ŷ(t), ψ(t), aux)`` from the registers and this sample's input ``u`` (0 without one)."""
        phi = np.empty(self.d)
        y_hat = _kernels.lagged_phi(
            reg.vector, self._oy, self.na, self._ou, self.nb, self.nk, self._oe, self.nc, u,
            phi, theta,
        )  # fmt: skip
        return float(y_hat), phi, None

    def advance(
        self,
        reg: Registers,
        theta: NDArray[np.float64],
        y: float,
        u: float,
        psi: NDArray[np.float64],
        aux: Any,
    ) -> None:
        """Push the sample's signals, ``θ`` being the estimate after it."""
        residual = y - float(psi @ theta) if self._residuals else 0.0
        _kernels.lagged_advance(
            reg.vector, self._oy, self.na, self._ou, self.lengths["u"], self._oe, self.nc, y, u,
            residual,
        )  # fmt: skip


class PseudoLinearLaw(LeastSquaresLaw):
    """ARMA and ARMAX: extended least squares with a-posteriori residuals (see the module).

    Parameters
    ----------
    orders : PolynomialOrders
        ``na``, ``nb``, ``nc``, ``nk``.

    Examples
    --------
    >>> law = PseudoLinearLaw(PolynomialOrders("arma", na=1, nc=1))
    >>> reg = Registers(law.lengths)
    >>> theta = np.array([-0.5, 0.2])
    >>> y_hat, phi, _ = law.regress(reg, theta, 0.0)
    >>> law.advance(reg, theta, 1.0, 0.0, phi, None)  # residual 1 - 0 = 1
    >>> reg["e"].tolist(), law.regress(reg, theta, 0.0)[1].tolist()
    ([1.0], [-1.0, 1.0])
    """

    _residuals = True


class PredictionErrorLaw:
    """OE and BJ: the recursive prediction-error method with filtered regressors (see the module).

    Parameters
    ----------
    orders : PolynomialOrders
        ``nb``, ``nc``, ``nd``, ``nf``, ``nk`` (``nc = nd = 0`` for OE).

    Attributes
    ----------
    lengths : dict
        Registers of ``u``, ``w``, ``v``, ``ε`` and of their filtered versions.
    pseudo_measurement : bool
        True: the estimator sees ``z = ε + ψᵀθ``.
    denominators : tuple of str
        ``("C", "F")``: the predictor divides by both, so both are checked after each update.

    Examples
    --------
    >>> law = PredictionErrorLaw(PolynomialOrders("oe", nb=1, nf=1, nk=1))
    >>> reg = Registers(law.lengths)
    >>> theta = np.array([2.0, -0.5])  # y = 2 q^-1 / (1 - 0.5 q^-1) u
    >>> y_hat, psi, aux = law.regress(reg, theta, 1.0)
    >>> law.advance(reg, theta, 0.0, 1.0, psi, aux)
    >>> y_hat, law.regress(reg, theta, 0.0)[0]  # the step response 0, 2
    (0.0, 2.0)
    """

    pseudo_measurement = True
    denominators: tuple[str, ...] = ("C", "F")

    def __init__(self, orders: PolynomialOrders) -> None:
        self.orders = orders
        o = orders
        lag_b = o.nk + o.nb - 1
        self.lengths = {
            "u": max(lag_b, o.nd),
            "w": max(o.nf, o.nd),
            "v": o.nd,
            "e": o.nc,
            "uf": max(lag_b, o.nc + o.nf),
            "wf": o.nc + o.nf,
            "vf": max(o.nd, o.nc),
            "ef": o.nc,
        }
        offsets = np.cumsum([0, *self.lengths.values()])[:-1]
        sl = o.slices()
        self._layout = np.array(
            [*offsets, *self.lengths.values(), o.nb, o.nc, o.nd, o.nf, o.nk,
             sl["b"].start, sl["c"].start, sl["d"].start, sl["f"].start],
            dtype=np.int64,
        )  # fmt: skip
        self._g = np.empty(max(1, o.nc + o.nf))
        self.d = o.n_params

    def regress(
        self, reg: Registers, theta: NDArray[np.float64], u: float
    ) -> tuple[float, NDArray[np.float64], Any]:
        """``(ŷ(t), ψ(t), ũ(t))`` from the registers and this sample's input ``u``."""
        psi = np.empty(self.d)
        y_hat, u_f = _kernels.pem_regress(reg.vector, self._layout, theta, u, psi, self._g)
        return float(y_hat), psi, u_f

    def advance(
        self,
        reg: Registers,
        theta: NDArray[np.float64],
        y: float,
        u: float,
        psi: NDArray[np.float64],
        aux: Any,
    ) -> None:
        """Push the a-posteriori ``w, v, ε`` (with the new ``θ``) and their filtered versions."""
        _kernels.pem_advance(reg.vector, self._layout, theta, y, u, aux, self._g)


#: The law of each family.
LAWS: dict[str, type] = {
    "ar": LeastSquaresLaw,
    "arx": LeastSquaresLaw,
    "arma": PseudoLinearLaw,
    "armax": PseudoLinearLaw,
    "oe": PredictionErrorLaw,
    "bj": PredictionErrorLaw,
}
