"""Directional-forgetting RLS: forget only in the direction the data excite (wind-up cure).

Exponential forgetting (``lam < 1``) divides all of ``P`` by ``lam`` every sample, so along a
direction the regressors never excite ``P`` grows like ``lam⁻ᵏ`` until it overflows (covariance
wind-up). Directional forgetting (Kulhavý, 1987; in the form of Bittanti, Bolzern & Campi,
1990) removes a fraction ``1 - μ`` of the information only along the current regressor, so an
unexcited direction keeps its covariance unchanged, forever; an excited one settles where new and
forgotten information balance. It is the structural alternative to the ``max_trace`` bound of
:class:`~rplik.filters.RecursiveLeastSquares` (which switches forgetting off when ``trace(P)``
is large, for all directions at once).

References
----------
R. Kulhavý, "Restricted exponential forgetting in real-time identification", Automatica 23(5),
589–600, 1987.

S. Bittanti, P. Bolzern, M. Campi, "Convergence and exponential convergence of identification
algorithms with directional forgetting factor", Automatica 26(5), 929–932, 1990.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from rplik.filters._kernels import frame, static_dim
from rplik.filters._params import HyperParameter
from rplik.filters._recursive import RecursiveEstimator, scalar
from rplik.filters.base import Layout, covariance_from

__all__ = ["DirectionalForgettingRLS", "df_run"]

_JIT = {"cache": True, "error_model": "numpy", "nogil": True}


@njit(**_JIT)
def df_run(X, P, mu, Z2, H2, xs, Ps, Ks, Ys, Ss, Pp_last, G, m_static):
    """Run directional-forgetting RLS over ``n`` samples, updating ``X`` (M, q), ``P`` in place.

    Per sample, with ``g = P h`` and ``r = hᵀ P h``::

        K = g / (1 + r) ;  e = z - hᵀ X ;  X ← X + K e
        β = μ - (1 - μ) / r           (β = 1 when r = 0: nothing to forget)
        P ← P - β g gᵀ / (μ (1 + r))   (= (P⁻¹ + β h hᵀ)⁻¹; upper triangle mirrored)

    ``1 + β r = μ (1 + r) > 0``, so the new ``P`` is positive definite for every ``r ≥ 0``.
    ``Ss[k] = 1 + r``; ``G`` (M,) is workspace; ``m_static`` is
    :func:`~rplik.filters._kernels.static_dim` of ``M`` (loops unrolled up to 16). Returns -1,
    or the first sample where the state is not finite or ``hᵀ P h < 0`` (``P`` lost positive
    definiteness).
    """
    M = len(m_static) if len(m_static) > 0 else P.shape[0]
    return frame.covariance_row_run(
        X, P, P, 1.0, mu, False, Z2, H2, xs, Ps, Ks, Ys, Ss, Pp_last, G, M
    )


class DirectionalForgettingRLS(RecursiveEstimator):
    """RLS that forgets only along the excited direction (Bittanti, Bolzern & Campi, 1990).

    Parameters
    ----------
    %(dims)s
    lam : float, default 0.98
        Directional forgetting factor ``μ`` in (0, 1]: the fraction of the information along
        the current regressor that is kept (``μ = 1`` is RLS without forgetting).
    P0 : float, array_like (M,) or (M, M), default 1000
        Initial covariance (parameter units² per output unit²).
    x0 : array_like, optional
        Initial estimate (zeros by default).
    %(shared_regressor)s

    Notes
    -----
    In information form (``P⁻¹``) one step is ``P⁻¹ ← P⁻¹ + β h hᵀ`` with
    ``β = μ - (1 - μ) / (hᵀ P h)``, i.e. the ordinary update ``P⁺⁻¹ = P⁻¹ + h hᵀ`` followed by
    forgetting ``(1 - μ) h hᵀ / (hᵀ P⁺ h)``: the part of the information along ``h`` only. So
    a direction orthogonal to every regressor keeps its covariance (no wind-up), and for a
    constant regressor ``h = a v`` (``‖v‖ = 1``) the variance along ``v`` converges to
    ``(1 - μ) / (μ a²)`` — a fixed point the tests check, along with ``P`` positive definite and
    bounded over 10⁵ samples at ``μ = 0.98``, ``M = 20`` with one excited direction, where
    :class:`~rplik.filters.RecursiveLeastSquares` with ``lam = 0.98`` winds up. The gain
    ``K = P h / (1 + hᵀ P h)`` uses the covariance before forgetting, as in the reference.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.filters import DirectionalForgettingRLS
    >>> Hs = np.tile([[2.0, 0.0, 0.0]], (2000, 1))  # one excited direction of three
    >>> df = DirectionalForgettingRLS(dim_x=3, lam=0.9, P0=1.0)
    >>> res = df.batch_filter(Hs @ np.array([1.0, 5.0, 5.0]), Hs)
    >>> np.round(np.diag(df.P), 6)  # (1 - 0.9) / (0.9 * 2²) along x0; the rest unchanged
    array([0.027778, 1.      , 1.      ])
    >>> round(float(df.x[0]), 6)
    1.0
    """

    lam = HyperParameter("Directional forgetting factor μ in (0, 1].")
    P0 = HyperParameter("Initial covariance.")
    x0 = HyperParameter("Initial estimate (None: zeros).")

    def __init__(
        self,
        dim_x: int,
        dim_z: int = 1,
        *,
        lam: float = 0.98,
        P0: ArrayLike = 1000.0,
        x0: ArrayLike | None = None,
        shared_regressor: bool = False,
    ) -> None:
        super().__init__(
            dim_x=dim_x, dim_z=dim_z, lam=lam, P0=P0, x0=x0, shared_regressor=shared_regressor
        )

    def _validated(self, params: dict[str, Any], layout: Layout, owner: str) -> dict[str, Any]:
        mu = scalar(params["lam"], "lam", owner, 0.0, 1.0, "right")
        P0 = covariance_from(params["P0"], layout.M, owner)
        if params["x0"] is not None:
            layout.x_internal(params["x0"], "x0")
        return {"mu": mu, "P0": P0, "G": np.empty(layout.M), "m": static_dim(layout.M)}

    def _initial(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        X, _ = super()._initial()
        return X, self._config["P0"].copy()

    def _run(self, X, P, Z2, H2, xs, Ps, Ks, Ys, Ss, Pp_last) -> int:
        c = self._config
        return int(df_run(X, P, c["mu"], Z2, H2, xs, Ps, Ks, Ys, Ss, Pp_last, c["G"], c["m"]))
