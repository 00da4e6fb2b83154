"""Square-root information kernels of :class:`~rplik.filters.BatchLeastSquares` (Givens QR).

The least-squares state is the upper-triangular factor ``R`` of the (weighted) regressor and
``d = Qᵀ z``: the information matrix is ``RᵀR`` and the estimate solves ``R x = d``. Folding a
sample in is a sequence of Givens rotations (``O(r M²)``), so the condition number is that of the
regressor, not its square as with the normal equations, and the memory is ``O(M²)``.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = ["covariance", "fold_rows", "min_norm", "rotate_in", "srif_run"]

# -- the square-root information kernel -----------------------------------------------------------
_EPS = float(np.finfo(float).eps)


@njit(cache=True, error_model="numpy")
def _full_rank(R):  # type: ignore[no-untyped-def]
    """Whether the triangular ``R`` is numerically non-singular (a diagonal test, O(M))."""
    M = R.shape[0]
    top = 0.0
    low = np.inf
    for i in range(M):
        a = abs(R[i, i])
        top = max(top, a)
        low = min(low, a)
    return top > 0.0 and low > 10.0 * M * _EPS * top


@njit(cache=True, error_model="numpy", inline="always")
def rotate_in(R, d, h, b):  # type: ignore[no-untyped-def]
    """Fold the row ``[h | b]`` into ``[R | d]`` by Givens rotations (``h``, ``b`` are consumed)."""
    M = R.shape[0]
    q = d.shape[1]
    for i in range(M):
        if h[i] == 0.0:
            continue
        rad = np.hypot(R[i, i], h[i])
        c = R[i, i] / rad
        s = h[i] / rad
        R[i, i] = rad
        h[i] = 0.0
        for j in range(i + 1, M):
            rij = R[i, j]
            R[i, j] = c * rij + s * h[j]
            h[j] = c * h[j] - s * rij
        for j in range(q):
            dij = d[i, j]
            d[i, j] = c * dij + s * b[j]
            b[j] = c * b[j] - s * dij


@njit(cache=True, error_model="numpy")
def _p_ht(R, H, out):  # type: ignore[no-untyped-def]
    """``out = R⁻¹ R⁻ᵀ Hᵀ`` (= P Hᵀ) by two triangular solves; ``H`` is ``(r, M)``."""
    M = R.shape[0]
    r = H.shape[0]
    for a in range(r):
        u = np.empty(M)
        for i in range(M):  # Rᵀ u = hᵀ (forward)
            acc = H[a, i]
            for k in range(i):
                acc -= R[k, i] * u[k]
            u[i] = acc / R[i, i]
        for i in range(M - 1, -1, -1):  # R v = u (back)
            acc = u[i]
            for k in range(i + 1, M):
                acc -= R[i, k] * out[k, a]
            out[i, a] = acc / R[i, i]


@njit(cache=True, error_model="numpy")
def _solve_x(R, d, x):  # type: ignore[no-untyped-def]
    """``x = R⁻¹ d`` (full rank) or the minimum-norm ``pinv(R) d`` (rank-deficient)."""
    M = R.shape[0]
    q = d.shape[1]
    if _full_rank(R):
        for c in range(q):
            for i in range(M - 1, -1, -1):
                acc = d[i, c]
                for k in range(i + 1, M):
                    acc -= R[i, k] * x[k, c]
                x[i, c] = acc / R[i, i]
        return True
    U, sv, Vt = np.linalg.svd(R)
    tol = 10.0 * M * _EPS * (sv[0] if M else 0.0)
    for c in range(q):
        for i in range(M):
            x[i, c] = 0.0
        for j in range(M):
            if sv[j] > tol:
                coef = 0.0
                for i in range(M):
                    coef += U[i, j] * d[i, c]
                coef /= sv[j]
                for i in range(M):
                    x[i, c] += Vt[j, i] * coef
    return False


@njit(cache=True, error_model="numpy")
def srif_run(R, d, x, Zs, Hs, sw, xs, K, Y, S, Ps, R_prev):  # type: ignore[no-untyped-def]
    """Fold samples one by one into ``[R | d]``; the least-squares answer after each.

    ``R`` (M, M) upper triangular and ``d`` (M, q) with information ``RᵀR`` and ``Rᵀd``; ``x``
    (M, q) the estimate before the first sample; ``Zs`` (n, r, q), ``Hs`` (n, r, M), ``sw``
    (n,) square roots of the weights. Writes per sample ``xs`` (n, M, q), ``K = P Hᵀ w``
    (n, M, r), ``Y = z - H x_prior`` (n, r, q), ``S = H P_prior Hᵀ + I/w`` (n, r, r) and, when
    ``Ps`` has n entries, ``P`` (NaN while the information is singular); ``R_prev`` is ``R``
    before the last sample. ``R``, ``d`` and ``x`` end as the state after the last sample.
    """
    M = R.shape[0]
    n, r, q = Zs.shape
    store = Ps.shape[0] == n
    V = np.empty((M, r))
    h = np.empty(M)
    b = np.empty(q)
    for k in range(n):
        w = sw[k] * sw[k]
        if _full_rank(R):
            _p_ht(R, Hs[k], V)
            for a in range(r):
                for c in range(r):
                    acc = 0.0
                    for i in range(M):
                        acc += Hs[k, a, i] * V[i, c]
                    S[k, a, c] = acc + (1.0 / w if a == c else 0.0)
        else:
            S[k] = np.nan
        for a in range(r):
            for c in range(q):
                acc = Zs[k, a, c]
                for i in range(M):
                    acc -= Hs[k, a, i] * x[i, c]
                Y[k, a, c] = acc
        if k == n - 1:
            R_prev[:, :] = R
        for a in range(r):
            for i in range(M):
                h[i] = Hs[k, a, i] * sw[k]
            for c in range(q):
                b[c] = Zs[k, a, c] * sw[k]
            rotate_in(R, d, h, b)
        full = _solve_x(R, d, x)
        xs[k] = x
        if full:
            _p_ht(R, Hs[k], V)
            for i in range(M):
                for a in range(r):
                    K[k, i, a] = V[i, a] * w
            if store:
                Ps[k] = _cov(R)
        else:
            K[k] = np.nan
            if store:
                Ps[k] = np.nan


@njit(cache=True, error_model="numpy")
def _cov(R):  # type: ignore[no-untyped-def]
    """``P = R⁻¹ R⁻ᵀ`` (symmetric) of a full-rank triangular ``R``."""
    M = R.shape[0]
    Rinv = np.zeros((M, M))
    for c in range(M):
        for i in range(M - 1, -1, -1):
            acc = 1.0 if i == c else 0.0
            for k in range(i + 1, M):
                acc -= R[i, k] * Rinv[k, c]
            Rinv[i, c] = acc / R[i, i]
    P = Rinv @ Rinv.T
    return 0.5 * (P + P.T)


def covariance(R: NDArray[np.float64]) -> NDArray[np.float64]:
    """``P = (RᵀR)⁻¹``, NaN while ``R`` is singular."""
    R = np.ascontiguousarray(R, dtype=np.float64)
    if R.shape[0] == 0 or not _full_rank(R):
        return np.full(R.shape, np.nan)
    return _cov(R)


def min_norm(
    R: NDArray[np.float64], d: NDArray[np.float64], n_rows: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Minimum-norm solution of ``R x = d`` and ``(RᵀR)⁻¹`` (NaN when rank-deficient).

    The singular values of ``R`` are those of the stacked regressor; the tolerance is numpy's
    ``lstsq``/``pinv`` one, ``max(rows, M) eps s_max``.
    """
    M = R.shape[0]
    U, s, Vt = np.linalg.svd(R)
    keep = s > n_rows * np.finfo(float).eps * (s[0] if s.size else 0.0)
    inv_s = np.where(keep, 1.0 / np.where(keep, s, 1.0), 0.0)
    X = Vt.T @ (inv_s[:, None] * (U.T @ d))
    if np.all(keep) and keep.size == M:
        with np.errstate(over="ignore", invalid="ignore"):  # P overflows at regressors ~1e-300
            P = Vt.T @ (inv_s[:, None] ** 2 * Vt)
        P = 0.5 * (P + P.T)
    else:
        P = np.full((M, M), np.nan)
    return X, P


def fold_rows(R: NDArray[np.float64], rows: NDArray[np.float64]) -> NDArray[np.float64]:
    """The triangular QR factor of ``[R; rows]``, padded to ``R``'s square shape.

    The chunked least squares of :meth:`~rplik.filters.BatchLeastSquares.fit` and of the
    identification (:mod:`rplik.identification._chunked`) fold a chunk of rows at a time into
    the factor with LAPACK's Householder QR (``O(c k²)`` for ``c`` rows of ``k`` columns), so the
    memory is ``O(k²)`` beyond one chunk, and the condition number is that of the rows, not its
    square as with the normal equations.

    Examples
    --------
    >>> import numpy as np
    >>> A = np.arange(12.0).reshape(6, 2) + np.eye(6, 2)
    >>> R = fold_rows(fold_rows(np.zeros((2, 2)), A[:3]), A[3:])
    >>> bool(np.allclose(R.T @ R, A.T @ A))
    True
    """
    k = R.shape[1]
    out = np.linalg.qr(np.vstack([R, rows]), mode="r")[:k]
    if out.shape[0] < k:
        out = np.vstack([out, np.zeros((k - out.shape[0], k))])
    return out
