"""Gradient estimators: MATLAB ``recursiveLS``'s ``'Normalized Gradient'`` and ``'Gradient'``.

Both descend the instantaneous squared prediction error ``e_k² / 2`` with ``e_k = z_k - h_kᵀ x``,
at ``O(M)`` per sample and without a covariance::

    gradient (LMS):             x ← x + μ e h
    normalized gradient (NLMS): x ← x + μ e h / (b + hᵀ h)

``μ`` is MATLAB's ``AdaptationGain`` and ``b`` its ``NormalizationBias`` (padasip's ``mu`` and
``eps``). Use them where a covariance is too expensive or ``M`` is large; they converge more
slowly than RLS when the regressor's directions are excited unevenly (the error in direction
``v_i`` decays like ``(1 - μ λ_i)^k`` with ``λ_i`` the eigenvalues of ``E[h hᵀ]``, LMS), and
they have no noise model: ``P`` is None and ``S``, ``log_likelihood`` are NaN.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from rplik.filters._kernels import frame, static_dim
from rplik.filters._params import HyperParameter
from rplik.filters._recursive import RecursiveEstimator, scalar
from rplik.filters.base import Layout

__all__ = ["GradientEstimator", "NormalizedGradient", "gradient_run"]

_JIT = {"cache": True, "error_model": "numpy", "nogil": True}


@njit(**_JIT)
def gradient_run(X, mu, bias, normalized, Z2, H2, xs, Ks, Ys, Ss, m_static):
    """Run (normalized) gradient descent over ``n`` samples, updating ``X`` (M, q) in place.

    Per sample ``g = μ / (b + hᵀ h)`` (normalized) or ``g = μ``; ``e = z - hᵀ X``;
    ``X ← X + g h e``. ``Ks[k, :, 0] = g h`` is the gain; ``Ys`` (n, q) the innovations; ``Ss``
    is filled with NaN (no noise model); ``m_static`` is
    :func:`~rplik.filters._kernels.static_dim` of ``M`` (loops unrolled up to 16). Returns -1,
    or the first sample whose state is not finite (the gain was too large: divergence).
    """
    n = Z2.shape[0]
    M = len(m_static) if len(m_static) > 0 else X.shape[0]
    q = X.shape[1]
    for k in range(n):
        g = mu
        if normalized:
            hh = bias
            for j in range(M):
                hh += H2[k, j] * H2[k, j]
            g = mu / hh
        frame.innovation(Z2, H2, k, X, Ys, k, M, q)
        check = frame.gain_step(X, H2[k], g, Ks, Ys, xs, k, M, q)
        Ss[k, 0, 0] = np.nan
        if not frame.sample_finite(check, Ys, k, q):
            return k
    return -1


class _GradientBase(RecursiveEstimator):
    _has_P = False
    _normalized = True

    mu = HyperParameter("Adaptation gain μ (MATLAB's AdaptationGain).")
    x0 = HyperParameter("Initial estimate (None: zeros).")

    def _run(self, X, P, Z2, H2, xs, Ps, Ks, Ys, Ss, Pp_last) -> int:
        c = self._config
        return int(
            gradient_run(X, c["mu"], c["bias"], self._normalized, Z2, H2, xs, Ks, Ys, Ss, c["m"])
        )


class NormalizedGradient(_GradientBase):
    """Normalized gradient (NLMS): ``x ← x + μ e h / (b + hᵀ h)``, MATLAB ``'Normalized Gradient'``.

    Parameters
    ----------
    %(dims)s
    mu : float, default 1.0
        Adaptation gain ``μ`` (dimensionless), in (0, 2): the a-posteriori error is
        ``(1 - μ hᵀh / (b + hᵀh)) e``, so ``μ = 1``, ``b = 0`` fits each sample exactly and
        ``μ ≥ 2`` diverges. MATLAB's ``AdaptationGain``; padasip's ``mu``.
    bias : float, default 1e-3
        Normalization bias ``b ≥ 0`` (units of ``h``²): keeps the step finite for a near-zero
        regressor. MATLAB's ``NormalizationBias``; padasip's ``eps``.
    x0 : array_like, optional
        Initial estimate (zeros by default).
    %(shared_regressor)s

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.filters import NormalizedGradient
    >>> rng = np.random.default_rng(0)
    >>> Hs = rng.normal(size=(2000, 3))
    >>> nlms = NormalizedGradient(dim_x=3, mu=0.5)
    >>> res = nlms.batch_filter(Hs @ np.array([1.0, -2.0, 0.5]), Hs)
    >>> np.round(nlms.x, 6)
    array([ 1. , -2. ,  0.5])
    >>> nlms.P is None
    True
    """

    bias = HyperParameter("Normalization bias b (MATLAB's NormalizationBias), units of h².")

    def __init__(
        self,
        dim_x: int,
        dim_z: int = 1,
        *,
        mu: float = 1.0,
        bias: float = 1e-3,
        x0: ArrayLike | None = None,
        shared_regressor: bool = False,
    ) -> None:
        super().__init__(
            dim_x=dim_x, dim_z=dim_z, mu=mu, bias=bias, x0=x0, shared_regressor=shared_regressor
        )

    def _validated(self, params: dict[str, Any], layout: Layout, owner: str) -> dict[str, Any]:
        mu = scalar(params["mu"], "mu", owner, 0.0, 2.0, "neither")
        bias = scalar(params["bias"], "bias", owner, 0.0, np.inf, "both")
        if params["x0"] is not None:
            layout.x_internal(params["x0"], "x0")
        return {"mu": mu, "bias": bias, "m": static_dim(layout.M)}


class GradientEstimator(_GradientBase):
    """Gradient (LMS): ``x ← x + μ e h``, MATLAB ``recursiveLS``'s ``'Gradient'`` method.

    Parameters
    ----------
    %(dims)s
    mu : float
        Adaptation gain ``μ > 0`` (units of 1 / h²). The mean error converges when
        ``0 < μ < 2 / λ_max(E[h hᵀ])``; it is not normalised, so choose it for the scale of
        your regressors. MATLAB's ``AdaptationGain``; padasip's ``mu``.
    x0 : array_like, optional
        Initial estimate (zeros by default).
    %(shared_regressor)s

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.filters import GradientEstimator
    >>> rng = np.random.default_rng(0)
    >>> Hs = rng.normal(size=(3000, 2))
    >>> lms = GradientEstimator(dim_x=2, mu=0.05)
    >>> res = lms.batch_filter(Hs @ np.array([0.3, 0.7]), Hs)
    >>> np.round(lms.x, 6)
    array([0.3, 0.7])
    """

    _normalized = False

    def __init__(
        self,
        dim_x: int,
        dim_z: int = 1,
        *,
        mu: float = 0.01,
        x0: ArrayLike | None = None,
        shared_regressor: bool = False,
    ) -> None:
        super().__init__(dim_x=dim_x, dim_z=dim_z, mu=mu, x0=x0, shared_regressor=shared_regressor)

    def _validated(self, params: dict[str, Any], layout: Layout, owner: str) -> dict[str, Any]:
        mu = scalar(params["mu"], "mu", owner, 0.0, np.inf, "neither")
        if params["x0"] is not None:
            layout.x_internal(params["x0"], "x0")
        return {"mu": mu, "bias": 0.0, "m": static_dim(layout.M)}
