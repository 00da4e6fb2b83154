"""MATLAB's online polynomial estimators: recursive AR, ARX, ARMA, ARMAX, OE and Box-Jenkins.

Each class is a :class:`~rplik.polynomial.recursive.RecursivePolynomialModel` with its orders
(MATLAB's names: ``na, nb, nc, nd, nf, nk``) and the settings of its estimator::

    MATLAB                                       rplik
    recursiveARX([na nb nk])                     RecursiveARX(na, nb, nk)
    'EstimationMethod','ForgettingFactor'        method="rls", lam=...
    'EstimationMethod','KalmanFilter'            method="kf", options={"Q": ..., "R": ...}
    'EstimationMethod','NormalizedGradient'      method="nlms", options={"mu": ..., "bias": ...}
    'EstimationMethod','Gradient'                method="gradient", options={"mu": ...}
    'History','Finite','WindowLength',L          method="window", options={"window": L}
    'InitialParameters', 'InitialParameterCovariance'   x0=..., P0=...
    [A, B, yhat] = step(obj, y, u)               x, y_hat = model.step(y, u)
    obj.EnableAdaptation = false                 model.enable_adaptation = False

The recursions are in :mod:`rplik.polynomial.laws`: least squares on the lagged data (AR,
ARX), extended least squares (ARMA, ARMAX), the recursive prediction-error method with a
stability projection (OE, BJ).
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Any, TypeVar

from numpy.typing import ArrayLike

from rplik.filters._params import HyperParameter
from rplik.polynomial.orders import FAMILIES
from rplik.polynomial.recursive import RecursivePolynomialModel

__all__ = [
    "RecursiveAR",
    "RecursiveARMA",
    "RecursiveARMAX",
    "RecursiveARX",
    "RecursiveBJ",
    "RecursiveOE",
]

_COMMON_DOC = """
    method : {"rls", "rls-sqrt", "rls-df", "kf", "nlms", "gradient", "window"}, default "rls"
        The estimator of :mod:`rplik.filters` that updates ``θ`` (see the module's table).
    lam : float, default 1.0
        Forgetting factor in (0, 1] of ``"rls"``, ``"rls-sqrt"``, ``"rls-df"``.
    P0 : float, array_like or "diffuse", default 1000.0
        Initial covariance of ``θ``, (units of θ)² (unit-noise scale); ``"diffuse"`` with
        ``"rls-sqrt"`` for an exact diffuse start (no prior).
    x0 : array_like, optional
        Initial ``θ`` (zeros by default).
    max_trace : float, optional
        Anti-windup bound on ``trace(P)`` of ``"rls"`` and ``"rls-sqrt"``.
    options : dict, optional
        Settings of ``"kf"`` (``Q``, ``R``), ``"nlms"`` (``mu``, ``bias``), ``"gradient"``
        (``mu``) and ``"window"`` (``window``).
    lam_profile : (float, float), optional
        ``(λ_start, ρ)``: Ljung's forgetting profile ``λ(t+1) = ρ λ(t) + (1 - ρ) lam`` from
        ``λ(0) = λ_start`` (forgetting methods only); ``(0.95, 0.99)`` for a cold start of OE
        and BJ (see :mod:`rplik.polynomial.recursive`).
    dt : float or True, default True
        Sample time, s, of the transfer functions (True: not known).
"""

_ATTRIBUTES_DOC = """
    Attributes
    ----------
    x, P, K, S, x_prior, P_prior, x_post, P_post, log_likelihood
        The estimator's (``x`` is ``θ``).
    y, z, H, y_hat : float or numpy.ndarray
        The last prediction error, measured output, regressor ``ψ`` and prediction.
    n_seen_, n_projections_, first_projection_ : int
        Samples taken; stability projections (OE, BJ) and the sample of the first.
    noise_variance_, covariance_, std_
        What the run says of ``e`` and of ``θ``'s uncertainty.
"""


#: The one-line ``help()`` of each order's hyper-parameter.
_ORDER_DOCS = {
    "na": "Coefficients of A.",
    "nb": "Coefficients of B.",
    "nc": "Coefficients of C.",
    "nd": "Coefficients of D.",
    "nf": "Coefficients of F.",
    "nk": "Input delay, samples.",
}

_Model = TypeVar("_Model", bound=type[RecursivePolynomialModel])


def _settings(
    *,
    method: str = "rls",
    lam: float = 1.0,
    P0: ArrayLike | str = 1000.0,
    x0: ArrayLike | None = None,
    max_trace: float | None = None,
    options: dict | None = None,
    lam_profile: tuple[float, float] | None = None,
    dt: float | bool = True,
) -> None:
    """The keyword-only estimator settings every family's constructor takes (its signature only)."""


def _constructor(family: str) -> Callable[..., None]:
    """``__init__(self, <the family's orders>, *, <the settings of _settings>)``.

    The orders are positional or keyword, in MATLAB's order (:data:`FAMILIES`); ``nk`` defaults
    to 1. The function carries that signature (``inspect.signature``, ``help()``) and passes
    every argument by name to :class:`RecursivePolynomialModel`, which validates them.
    """
    orders = [
        inspect.Parameter(
            name,
            inspect.Parameter.POSITIONAL_OR_KEYWORD,
            default=1 if name == "nk" else inspect.Parameter.empty,
            annotation="int",
        )
        for name in FAMILIES[family]
    ]
    signature = inspect.Signature(
        [
            inspect.Parameter("self", inspect.Parameter.POSITIONAL_OR_KEYWORD),
            *orders,
            *inspect.signature(_settings).parameters.values(),
        ],
        return_annotation="None",
    )

    def __init__(self: RecursivePolynomialModel, *args: Any, **kwargs: Any) -> None:
        bound = signature.bind(self, *args, **kwargs)
        bound.apply_defaults()
        del bound.arguments["self"]
        RecursivePolynomialModel.__init__(self, **bound.arguments)

    __init__.__signature__ = signature  # type: ignore[attr-defined]
    return __init__


def _family(family: str) -> Callable[[_Model], _Model]:
    """Class decorator: the family's name, its orders as hyper-parameters and its constructor."""

    def build(cls: _Model) -> _Model:
        cls.family = family
        for name in FAMILIES[family]:
            order = HyperParameter(_ORDER_DOCS[name])
            order.__set_name__(cls, name)
            setattr(cls, name, order)
        init = _constructor(family)
        init.__qualname__ = f"{cls.__qualname__}.__init__"
        init.__module__ = cls.__module__
        cls.__init__ = init  # type: ignore[misc]
        return cls

    return build


def _doc(text: str) -> str:
    return text.replace("{common}", _COMMON_DOC.strip("\n")).replace(
        "{attributes}", _ATTRIBUTES_DOC.strip("\n")
    )


@_family("arx")
class RecursiveARX(RecursivePolynomialModel):
    __doc__ = _doc(
        """Recursive ARX ``A(q) y = B(q) u + e``: least squares on the lagged data (MATLAB's ``recursiveARX``).

    Parameters
    ----------
    na : int
        Coefficients of ``A`` (``a1 ... a_na``).
    nb : int
        Coefficients of ``B`` (>= 1).
    nk : int, default 1
        Input delay in samples (0: direct feed-through).
{common}

{attributes}

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.signal import lfilter
    >>> u = np.random.default_rng(0).normal(size=300)
    >>> y = lfilter([0.0, 1.0, 0.5], [1.0, -0.7], u)
    >>> model = RecursiveARX(na=1, nb=2, nk=1, P0=1e6)
    >>> _ = model.batch_filter(y, u)
    >>> model.x.round(6).tolist(), model.parameter_names
    ([-0.7, 1.0, 0.5], ['a1', 'b1', 'b2'])
    >>> bool(np.isclose(model.update(0.0, 1.0), 0.7 * y[-1] + u[-1] + 0.5 * u[-2]))
    True
    """
    )


@_family("ar")
class RecursiveAR(RecursivePolynomialModel):
    __doc__ = _doc(
        """Recursive AR ``A(q) y = e``: least squares on the lagged output (MATLAB's ``recursiveAR``).

    Parameters
    ----------
    na : int
        Coefficients of ``A`` (>= 1).
{common}

{attributes}

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.signal import lfilter
    >>> y = lfilter([1.0], [1.0, -0.9], np.random.default_rng(1).normal(size=4000))
    >>> model = RecursiveAR(na=1)
    >>> _ = model.batch_filter(y)
    >>> round(float(model.x[0]), 1)
    -0.9
    """
    )


@_family("armax")
class RecursiveARMAX(RecursivePolynomialModel):
    __doc__ = _doc(
        """Recursive ARMAX ``A y = B u + C e``: extended least squares (MATLAB's ``recursiveARMAX``).

    The regressor holds the past a-posteriori residuals ``ε(t-1..t-nc)`` beside the lagged
    output and input (recursive pseudo-linear regression, :mod:`rplik.polynomial.laws`).

    Parameters
    ----------
    na, nb, nc : int
        Coefficients of ``A``, ``B`` (>= 1) and ``C`` (>= 1).
    nk : int, default 1
        Input delay in samples.
{common}

{attributes}

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.signal import lfilter
    >>> rng = np.random.default_rng(2)
    >>> u, e = rng.normal(size=(2, 5000))
    >>> y = lfilter([0.0, 1.0], [1.0, -0.8], u) + lfilter([1.0, 0.5], [1.0, -0.8], 0.2 * e)
    >>> model = RecursiveARMAX(na=1, nb=1, nc=1)
    >>> _ = model.batch_filter(y, u)
    >>> model.x.round(1).tolist()
    [-0.8, 1.0, 0.5]
    """
    )


@_family("arma")
class RecursiveARMA(RecursivePolynomialModel):
    __doc__ = _doc(
        """Recursive ARMA ``A y = C e``: extended least squares (MATLAB's ``recursiveARMA``).

    Parameters
    ----------
    na, nc : int
        Coefficients of ``A`` and ``C`` (>= 1).
{common}

{attributes}

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.signal import lfilter
    >>> y = lfilter([1.0, 0.4], [1.0, -0.6], np.random.default_rng(3).normal(size=6000))
    >>> model = RecursiveARMA(na=1, nc=1)
    >>> _ = model.batch_filter(y)
    >>> model.x.round(1).tolist()
    [-0.6, 0.4]
    """
    )


@_family("oe")
class RecursiveOE(RecursivePolynomialModel):
    __doc__ = _doc(
        """Recursive output-error ``y = B/F u + e``: recursive prediction error (MATLAB's ``recursiveOE``).

    The gradient is the regressor filtered by ``1/F`` with the current ``F``; an unstable ``F``
    after an update is projected back (see :mod:`rplik.polynomial.recursive`).

    Parameters
    ----------
    nb, nf : int
        Coefficients of ``B`` (>= 1) and ``F``.
    nk : int, default 1
        Input delay in samples.
{common}

{attributes}

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.signal import lfilter
    >>> rng = np.random.default_rng(4)
    >>> u, e = rng.normal(size=(2, 4000))
    >>> y = lfilter([0.0, 0.5], [1.0, -0.9], u) + 0.1 * e
    >>> model = RecursiveOE(nb=1, nf=1, P0=10.0)
    >>> _ = model.batch_filter(y, u)
    >>> model.x.round(2).tolist()
    [0.5, -0.9]
    """
    )


@_family("bj")
class RecursiveBJ(RecursivePolynomialModel):
    __doc__ = _doc(
        """Recursive Box-Jenkins ``y = B/F u + C/D e``: recursive prediction error (MATLAB's ``recursiveBJ``).

    Parameters
    ----------
    nb, nc, nd, nf : int
        Coefficients of ``B`` (>= 1), ``C``, ``D`` and ``F``.
    nk : int, default 1
        Input delay in samples.
{common}

{attributes}

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.signal import lfilter
    >>> rng = np.random.default_rng(5)
    >>> u, e = rng.normal(size=(2, 8000))
    >>> y = lfilter([0.0, 1.0], [1.0, -0.7], u) + lfilter([1.0], [1.0, -0.9], 0.3 * e)
    >>> model = RecursiveBJ(nb=1, nc=0, nd=1, nf=1, P0=10.0)
    >>> _ = model.batch_filter(y, u)
    >>> model.x.round(1).tolist()  # [b1, d1, f1]
    [1.0, -0.9, -0.7]
    """
    )
