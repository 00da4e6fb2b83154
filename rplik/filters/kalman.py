"""Random-walk parameter Kalman filter: MATLAB ``recursiveLS``'s ``'Kalman Filter'`` method.

The parameters drift as a random walk and each sample measures one linear combination::

    x_k = x_{k-1} + w_k,   w_k ~ N(0, Q)
    z_k = h_kᵀ x_k + v_k,  v_k ~ N(0, R)

which is a Kalman filter with ``F = I``. ``Q = 0`` and ``R = 1`` give recursive least squares
without forgetting; ``Q > 0`` keeps the gain from vanishing, so slowly varying parameters are
tracked, and (unlike ``lam < 1``) inflates ``P`` only by ``Q`` per step, additively, so
unexcited directions grow linearly instead of exponentially.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array, check_positive
from rplik.exceptions import ParameterError
from rplik.filters._kernels import frame, static_dim
from rplik.filters._params import HyperParameter
from rplik.filters._recursive import RecursiveEstimator, scalar
from rplik.filters.base import Layout, covariance_from

__all__ = ["RandomWalkKalman", "kalman_run"]

_JIT = {"cache": True, "error_model": "numpy", "nogil": True}


@njit(**_JIT)
def kalman_run(X, P, Q, R, Z2, H2, xs, Ps, Ks, Ys, Ss, Pp_last, W, m_static):
    """Run the random-walk Kalman filter over ``n`` samples, updating ``X`` and ``P`` in place.

    Per sample: ``P⁻ = P + Q``; ``s = R + hᵀ P⁻ h``; ``K = P⁻ h / s``; ``e = z - hᵀ X``;
    ``X ← X + K e``; ``P ← P⁻ - K (P⁻ h)ᵀ`` (upper triangle computed and mirrored, so ``P`` is
    exactly symmetric). ``X`` (M, q), ``P``, ``Q`` (M, M), ``Z2`` (n, q), ``H2`` (n, M);
    histories ``xs`` (n, M, q), ``Ks`` (n, M, 1), ``Ys`` (n, q), ``Ss`` (n, 1, 1) (``s``, the
    innovation variance in the units of ``z``²), ``Ps`` (n, M, M) only when its first
    dimension is ``n``; ``Pp_last`` receives the last ``P⁻``; ``W`` (M,) is workspace.
    ``m_static`` is :func:`~rplik.filters._kernels.static_dim` of ``M`` (``M`` fixed at compile
    time up to 16, so the loops unroll). Returns -1, or the first sample whose innovation
    variance or state is not finite, or where ``hᵀ P⁻ h < 0`` (``P`` lost positive
    definiteness, as rounding can at extreme ``P0``).
    """
    M = len(m_static) if len(m_static) > 0 else P.shape[0]
    return frame.covariance_row_run(
        X, P, Q, R, 1.0, True, Z2, H2, xs, Ps, Ks, Ys, Ss, Pp_last, W, M
    )


class RandomWalkKalman(RecursiveEstimator):
    """Kalman filter for parameters that drift as a random walk (MATLAB ``'Kalman Filter'``).

    Parameters
    ----------
    %(dims)s
    Q : float, array_like (M,) or (M, M), default 0
        Process-noise covariance of the parameter random walk per sample (parameter units²).
        A scalar means ``Q I``, a vector a diagonal; ``Q = 0`` turns the drift off. MATLAB's
        ``ProcessNoise``.
    R : float, default 1
        Measurement-noise variance (output units²). MATLAB's ``NoiseCovariance``.
    P0 : float, array_like (M,) or (M, M), default 1000
        Initial covariance (parameter units²). MATLAB's ``InitialParameterCovariance``.
    x0 : array_like, optional
        Initial estimate (zeros by default). MATLAB's ``InitialParameters``.
    %(shared_regressor)s

    Notes
    -----
    One step (``update``; ``predict()`` only shows the prior)::

        P⁻ = P + Q ;  S = hᵀ P⁻ h + R ;  K = P⁻ h / S
        y  = z - hᵀ x ;  x ← x + K y ;  P ← P⁻ - K S Kᵀ

    Unlike :class:`~rplik.filters.RecursiveLeastSquares`, ``S`` (and ``log_likelihood``)
    include ``R``: they are the innovation variance in the units of ``z``², as in filterpy's
    ``KalmanFilter``, which this filter equals with ``F = I`` (tested to 1e-12).
    ``update(None)`` (missing sample) applies ``P ← P + Q``.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.filters import RandomWalkKalman
    >>> rng = np.random.default_rng(0)
    >>> Hs = rng.normal(size=(500, 2))
    >>> kf = RandomWalkKalman(dim_x=2, Q=1e-6, R=0.01, P0=100.0)
    >>> res = kf.batch_filter(Hs @ np.array([1.5, -0.5]), Hs)
    >>> np.round(kf.x, 6)
    array([ 1.5, -0.5])
    >>> round(float(kf.update(0.0, [1.0, 1.0])[0]), 6)  # the prediction h x before the sample
    1.0
    """

    Q = HyperParameter("Process-noise covariance per sample (parameter units²).")
    R = HyperParameter("Measurement-noise variance (output units²).")
    P0 = HyperParameter("Initial covariance (parameter units²).")
    x0 = HyperParameter("Initial estimate (None: zeros).")

    def __init__(
        self,
        dim_x: int,
        dim_z: int = 1,
        *,
        Q: ArrayLike = 0.0,
        R: float = 1.0,
        P0: ArrayLike = 1000.0,
        x0: ArrayLike | None = None,
        shared_regressor: bool = False,
    ) -> None:
        super().__init__(
            dim_x=dim_x, dim_z=dim_z, Q=Q, R=R, P0=P0, x0=x0, shared_regressor=shared_regressor
        )

    def _validated(self, params: dict[str, Any], layout: Layout, owner: str) -> dict[str, Any]:
        M = layout.M
        R = scalar(params["R"], "R", owner, 0.0, np.inf, "neither")
        Q = process_noise(params["Q"], M, owner)
        P0 = covariance_from(params["P0"], M, owner)
        if params["x0"] is not None:
            layout.x_internal(params["x0"], "x0")
        return {"Q": Q, "R": R, "P0": P0, "W": np.empty(M), "m": static_dim(M)}

    def _initial(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        X, _ = super()._initial()
        return X, self._config["P0"].copy()

    def _prior_P(self, P: NDArray[np.float64]) -> NDArray[np.float64]:
        return P + self._config["Q"]

    def _missing(self) -> None:
        self._P = self._P + self._config["Q"]

    def _run(self, X, P, Z2, H2, xs, Ps, Ks, Ys, Ss, Pp_last) -> int:
        c = self._config
        return int(
            kalman_run(X, P, c["Q"], c["R"], Z2, H2, xs, Ps, Ks, Ys, Ss, Pp_last, c["W"], c["m"])
        )


def process_noise(Q: ArrayLike, M: int, owner: str) -> NDArray[np.float64]:
    """``Q`` as a symmetric positive semi-definite ``(M, M)`` matrix (0 allowed).

    Raises
    ------
    ParameterError
        If a scalar or diagonal entry is negative, or a matrix is not symmetric positive
        semi-definite.
    """
    if isinstance(Q, (str, bytes)):
        raise ParameterError(
            f"The 'Q' parameter of {owner} must be a non-negative float, a diagonal or an "
            f"(M, M) matrix. Got {Q!r} instead."
        )
    arr = np.asarray(Q, dtype=float)
    if arr.ndim == 0:
        return check_positive(float(arr), "Q", owner, strict=False) * np.eye(M)
    if arr.ndim == 1:
        arr = as_finite_array(arr, "Q", (M,), owner)
        if np.any(arr < 0):
            raise ParameterError(
                f"The 'Q' parameter of {owner} must have non-negative diagonal entries. "
                f"Got {arr.tolist()!r} instead."
            )
        return np.diag(arr)
    arr = as_finite_array(arr, "Q", (M, M), owner)
    if not np.allclose(arr, arr.T, rtol=1e-12, atol=1e-14 * max(1.0, np.abs(arr).max())):
        raise ParameterError(f"The 'Q' parameter of {owner} must be a symmetric matrix.")
    sym = 0.5 * (arr + arr.T)
    if np.linalg.eigvalsh(sym).min() < -1e-12 * max(1.0, np.abs(sym).max()):
        raise ParameterError(f"The 'Q' parameter of {owner} must be positive semi-definite.")
    return sym
