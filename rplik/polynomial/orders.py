"""The orders of a polynomial model, named as MATLAB names them: ``na, nb, nc, nd, nf, nk``.

Every model of the family ::

    A(q) y(t) = B(q) / F(q) u(t) + C(q) / D(q) e(t)

with ``A = 1 + a1 q⁻¹ + ... + a_na q⁻ⁿᵃ`` (``C``, ``D``, ``F`` alike, all monic) and
``B = b_nk q⁻ⁿᵏ + ... + b_(nk+nb-1) q⁻⁽ⁿᵏ⁺ⁿᵇ⁻¹⁾`` (``nb`` coefficients after a delay of ``nk``
samples). A family fixes which polynomials are free:

======  ====================================  ====================
family  model                                 orders
======  ====================================  ====================
AR      ``A y = e``                           ``na``
ARX     ``A y = B u + e``                     ``na, nb, nk``
ARMA    ``A y = C e``                         ``na, nc``
ARMAX   ``A y = B u + C e``                   ``na, nb, nc, nk``
OE      ``y = B/F u + e``                     ``nb, nf, nk``
BJ      ``y = B/F u + C/D e``                 ``nb, nc, nd, nf, nk``
======  ====================================  ====================

The parameter vector is ``θ = [a, b, c, d, f]`` with the absent polynomials left out (MATLAB's
order for ARX, ARMAX, OE and BJ alike), so ``θ`` of an OE model is ``[b, f]``.
"""

from __future__ import annotations

from dataclasses import dataclass

from rplik._validation import check_choice, check_int
from rplik.exceptions import ParameterError

__all__ = ["FAMILIES", "PolynomialOrders"]

#: The orders each family takes, in MATLAB's order. ``nk`` is the input delay in samples.
FAMILIES: dict[str, tuple[str, ...]] = {
    "ar": ("na",),
    "arx": ("na", "nb", "nk"),
    "arma": ("na", "nc"),
    "armax": ("na", "nb", "nc", "nk"),
    "oe": ("nb", "nf", "nk"),
    "bj": ("nb", "nc", "nd", "nf", "nk"),
}

#: The smallest value of each order a family allows (the other orders of the family may be 0).
_MINIMUM: dict[str, dict[str, int]] = {
    "ar": {"na": 1},
    "arx": {"nb": 1},
    "arma": {"nc": 1},
    "armax": {"nb": 1, "nc": 1},
    "oe": {"nb": 1},
    "bj": {"nb": 1},
}

_POLYNOMIALS = ("a", "b", "c", "d", "f")


@dataclass(frozen=True)
class PolynomialOrders:
    """The orders of one polynomial model, checked against its family on construction.

    Parameters
    ----------
    family : {"ar", "arx", "arma", "armax", "oe", "bj"}
        The model family (see the module's table).
    na, nb, nc, nd, nf : int, default 0
        Number of coefficients of ``A``, ``B``, ``C``, ``D``, ``F`` (the leading 1 of the monic
        ones not counted). An order the family does not have must be 0.
    nk : int, default 1
        Input delay in samples (``nk = 0``: direct feed-through); ignored (set to 0) by the
        families without an input.

    Raises
    ------
    ParameterError
        If an order is not an int >= 0, is below its family's minimum, or is given to a family
        that does not have it; the message names the order.

    Examples
    --------
    >>> o = PolynomialOrders("armax", na=2, nb=2, nc=1, nk=1)
    >>> o.n_params, o.max_lag, o.parameter_names()
    (5, 2, ['a1', 'a2', 'b1', 'b2', 'c1'])
    >>> PolynomialOrders("oe", nb=2, nf=2, nk=0).parameter_names()
    ['b0', 'b1', 'f1', 'f2']
    """

    family: str
    na: int = 0
    nb: int = 0
    nc: int = 0
    nd: int = 0
    nf: int = 0
    nk: int = 1

    def __post_init__(self) -> None:
        family = check_choice(self.family, "family", tuple(FAMILIES), "PolynomialOrders")
        allowed = FAMILIES[family]
        for name in ("na", "nb", "nc", "nd", "nf", "nk"):
            value = check_int(getattr(self, name), name, f"PolynomialOrders({family!r})", minimum=0)
            if name not in allowed and value != 0 and name != "nk":
                raise ParameterError(
                    f"{family.upper()} models have no '{name}' order (their orders are "
                    f"{', '.join(allowed)}). Got {name}={value} instead."
                )
            object.__setattr__(self, name, value)
        if "nk" not in allowed:
            object.__setattr__(self, "nk", 0)
        for name, low in _MINIMUM[family].items():
            if getattr(self, name) < low:
                raise ParameterError(
                    f"The '{name}' parameter of PolynomialOrders({family!r}) must be an int >= {low}. "
                    f"Got {getattr(self, name)} instead."
                )

    # -- sizes ----------------------------------------------------------------------------------
    @property
    def n_params(self) -> int:
        """Number of free coefficients ``na + nb + nc + nd + nf``."""
        return self.na + self.nb + self.nc + self.nd + self.nf

    @property
    def max_lag(self) -> int:
        """The oldest sample a one-step prediction reaches back to (``nk + nb - 1`` for ``B``)."""
        lag_b = self.nk + self.nb - 1 if self.nb else 0
        return max(self.na, lag_b, self.nc, self.nd, self.nf)

    @property
    def has_input(self) -> bool:
        """Whether the model has an input ``u`` (``nb > 0``)."""
        return self.nb > 0

    def counts(self) -> dict[str, int]:
        """Number of coefficients per polynomial, ``{"a": na, "b": nb, ...}`` in ``θ``'s order.

        Returns
        -------
        dict
            One entry per polynomial letter.
        """
        return {p: getattr(self, f"n{p}") for p in _POLYNOMIALS}

    def slices(self) -> dict[str, slice]:
        """Where each polynomial's coefficients lie in ``θ``.

        Returns
        -------
        dict
            ``{"a": slice, "b": slice, ...}``; an absent polynomial gets an empty slice.
        """
        out: dict[str, slice] = {}
        start = 0
        for p, n in self.counts().items():
            out[p] = slice(start, start + n)
            start += n
        return out

    def parameter_names(self) -> list[str]:
        """Names of the entries of ``θ``: each coefficient by the power of ``q⁻¹`` it multiplies.

        Returns
        -------
        list of str
            ``a1 ... a_na``, ``b_nk ... b_(nk+nb-1)``, ``c1 ...``, ``d1 ...``, ``f1 ...``.
        """
        names = [f"a{i}" for i in range(1, self.na + 1)]
        names += [f"b{self.nk + j}" for j in range(self.nb)]
        for p in ("c", "d", "f"):
            names += [f"{p}{i}" for i in range(1, getattr(self, f"n{p}") + 1)]
        return names

    def describe(self) -> str:
        """The model as MATLAB writes its structure, e.g. ``"ARX(na=2, nb=2, nk=1)"``.

        Returns
        -------
        str
        """
        given = ", ".join(f"{n}={getattr(self, n)}" for n in FAMILIES[self.family])
        return f"{self.family.upper()}({given})"

    def check_samples(self, n_samples: int, owner: str) -> None:
        """Refuse a record too short for these orders, naming them.

        A least-squares or prediction-error fit of ``d = n_params`` coefficients needs more
        equations than unknowns after the first ``max_lag`` samples, which only supply lags.

        Parameters
        ----------
        n_samples : int
            Length of the record.
        owner : str
            The function named in the message.

        Raises
        ------
        ParameterError
            If ``n_samples - max_lag <= n_params``.
        """
        need = self.max_lag + self.n_params + 1
        if n_samples < need:
            raise ParameterError(
                f"{owner}: the orders {self.describe()} have {self.n_params} coefficients and "
                f"reach back {self.max_lag} samples, so they need at least {need} samples; the "
                f"data hold {n_samples}. Lower the orders or give a longer record."
            )
