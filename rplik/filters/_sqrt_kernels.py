"""Compiled kernel of :class:`~rplik.filters.SquareRootRLS`: a factor of ``P``, never ``P``.

Two phases, one sample at a time (``X`` (M, q), ``H_k`` (r, M), ``Z_k`` (r, q), unit noise):

- **diffuse** (``P0="diffuse"``, until the regressors seen so far have full rank): the
  square-root *information* form of :mod:`rplik.filters._srif`. Forgetting scales
  ``[R | d]`` by ``√λ``; each row is folded in by Givens rotations; ``x`` is the (minimum-norm)
  least-squares solution of the data so far and ``P`` does not exist yet (NaN). At the first
  sample after which ``R`` is non-singular, the factor is inverted once: ``L = R⁻¹`` (upper
  triangular, ``P = L Lᵀ = (RᵀR)⁻¹`` exactly the least-squares covariance).
- **covariance** (from then on, or from ``P0``): an upper-triangular factor ``C`` with
  ``P = C Cᵀ`` (stored as its transpose ``T = Cᵀ``, lower triangular, so the loops run along
  rows), updated by Carlson's triangular square-root algorithm (Carlson, 1973, AIAA J. 11(9))::

      C ← C / √λ_k ;  f = Cᵀ h ;  α_0 = 1 ;  g = 0
      for j = 1..M:  α_j = α_{j-1} + f_j² ;
                     C[:j, j] ← √(α_{j-1}/α_j) C[:j, j] - f_j / √(α_{j-1} α_j) g[:j] ;
                     g[:j] += f_j C_old[:j, j]
      S = α_M ;  K = g / α_M (g = P_prior h) ;  y = z - hᵀ x ;  x ← x + K y

  which gives ``C Cᵀ = P_prior - K S Kᵀ``. The diagonal of ``C`` is only ever multiplied by
  ``√(α_{j-1}/α_j) ∈ (0, 1]``, so ``P = C Cᵀ`` is symmetric positive definite by construction
  as long as the factor is representable. Several rows per sample are folded one after another
  (unit noise: independent rows).

``trace(P)`` is tracked per step (``trace / λ_k - Σ_rows |g|² / α``, recomputed as
``||L||_F²`` every 256 steps and whenever ``max_trace`` needs it); above ``1e300`` the run stops
with the wind-up status instead of publishing an infinite ``P``.

``λ_k = λ`` unless ``max_trace > 0``: then ``λ_k = min(1, max(λ, trace(P) / max_trace))`` with
``trace(P) = ||L||_F²`` (the rule of :class:`~rplik.filters.RecursiveLeastSquares`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from rplik.filters._srif import _p_ht, _solve_x, rotate_in

__all__ = ["STATUS_OVERFLOW", "sqrt_run"]

STATUS_OVERFLOW = 3

#: ``trace(P)`` above which the factor counts as overflowed: every entry of ``P = L Lᵀ`` is at
#: most ``trace(P)`` in magnitude, so ``P`` is representable below it.
TRACE_LIMIT = 1e300


@njit(cache=True, error_model="numpy")
def _upper_inverse(R, L):  # type: ignore[no-untyped-def]
    """``L = R⁻¹`` of a non-singular upper-triangular ``R`` (upper triangular too)."""
    M = R.shape[0]
    for c in range(M):
        for i in range(M - 1, -1, -1):
            acc = 1.0 if i == c else 0.0
            for k in range(i + 1, M):
                acc -= R[i, k] * L[k, c]
            L[i, c] = acc / R[i, i] if i <= c else 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _carlson_row(T, h, f, g, c, M):  # type: ignore[no-untyped-def]
    """Fold one unit-noise row ``h`` into ``T`` (``P = TᵀT``, ``T`` lower triangular).

    Carlson's (1973) triangular square-root update, column by column of ``C = Tᵀ``: with
    ``f = Cᵀ h`` and ``α_j = 1 + Σ_{l<=j} f_l²``, column ``j`` of ``C`` becomes
    ``√(α_{j-1}/α_j) C_j - f_j / √(α_{j-1} α_j) g`` where ``g`` holds ``Σ_{l<j} C_l f_l``.
    Returns ``α = 1 + hᵀ P h``; ``g`` ends as ``P_prior h``. ``O(1.5 M²)`` and ``M`` square
    roots; ``T`` stays triangular, ``α_j`` only grows, so every factor is finite and positive.
    The ``α_j`` are prefix sums, so the square roots and divisions (``c`` (2, M) holds the
    column factors) do not wait on one another.
    """
    alpha = 1.0
    for j in range(M):  # f_j = Σ_{i<=j} C[i, j] h_i = Σ_{i<=j} T[j, i] h_i
        acc = 0.0
        for i in range(j + 1):
            acc += T[j, i] * h[i]
        f[j] = acc
        g[j] = 0.0
        a_old = alpha
        alpha = a_old + acc * acc
        c[0, j] = a_old
        c[1, j] = alpha
    for j in range(M):  # independent of one another: pipelined
        inv_gamma = 1.0 / np.sqrt(c[0, j] * c[1, j])
        c[0, j] = c[0, j] * inv_gamma
        c[1, j] = f[j] * inv_gamma
    for j in range(M):
        s = f[j]
        eta = c[0, j]
        zeta = c[1, j]
        for i in range(j + 1):
            a = T[j, i]
            T[j, i] = eta * a - zeta * g[i]
            g[i] += s * a
    return alpha


@njit(cache=True, error_model="numpy", inline="always")
def _sq(v, M):  # type: ignore[no-untyped-def]
    acc = 0.0
    for i in range(M):
        acc += v[i] * v[i]
    return acc


@njit(cache=True, error_model="numpy")
def _nonfinite(A):  # type: ignore[no-untyped-def]
    for v in A.ravel():
        if not np.isfinite(v):
            return True
    return False


@njit(cache=True, error_model="numpy")
def sqrt_run(  # type: ignore[no-untyped-def]
    phase, R, d, L, X, lam, max_trace, Zs, Hs, xs, K, Y, S, Ps, lam_ks, dims
):
    """Run samples ``Zs`` (n, r, q), ``Hs`` (n, r, M) from the state, in place.

    ``phase[0]`` is 0 (diffuse: ``R``, ``d`` hold the information factor) or 1 (``L`` holds
    the covariance factor). ``X`` (M, q) is the estimate. ``dims`` is
    :func:`rplik.filters._kernels.static_dims` of ``(M, q)``: numba compiles one
    specialisation per size up to 16, with the loops unrolled. Writes per sample ``xs`` (n, M, q),
    ``K`` (n, M, r), ``Y`` (n, r, q), ``S`` (n, r, r), ``lam_ks`` (n,) and, when ``Ps`` has
    ``n`` entries, ``P`` (NaN in the diffuse phase). Returns ``(status, k)``: 0 when every
    sample went through; 3 when the factor, its trace or the estimate stopped being finite at
    sample ``k`` (wind-up, or NaN / inf in ``Z_k`` or ``H_k``, which reach ``x`` or ``α`` at
    their own sample: the caller tells which). On a non-zero status the state arrays are
    partly updated: the caller works on copies.
    """
    m_static, q_static = dims  # compile-time sizes (empty tuples: sized at run time)
    M = len(m_static) if len(m_static) > 0 else X.shape[0]
    q = len(q_static) if len(q_static) > 0 else X.shape[1]
    n, r, _ = Hs.shape
    store = Ps.shape[0] == n
    h = np.empty(M)
    cw = np.empty((2, M))
    b = np.empty(q)
    f = np.empty(M)
    g = np.empty(M)
    A = np.empty((r, M))
    G = np.empty((M, r))
    C = np.empty((r, r))
    tr = 0.0
    if phase[0] == 1:
        for v in L.ravel():
            tr += v * v
    for k in range(n):
        for a in range(r):  # innovation against the prior estimate
            for c in range(q):
                acc = Zs[k, a, c]
                for i in range(M):
                    acc -= Hs[k, a, i] * X[i, c]
                Y[k, a, c] = acc
        if phase[0] == 0:
            sl = np.sqrt(lam)
            lam_ks[k] = lam
            for i in range(M):
                for j in range(M):
                    R[i, j] *= sl
                for c in range(q):
                    d[i, c] *= sl
            S[k] = np.nan  # the prior covariance is unbounded
            for a in range(r):
                for i in range(M):
                    h[i] = Hs[k, a, i]
                for c in range(q):
                    b[c] = Zs[k, a, c]
                rotate_in(R, d, h, b)
            full = _solve_x(R, d, X)
            if full:
                _upper_inverse(R, L)  # C = R⁻¹ upper, stored as T = Cᵀ (lower)
                for i in range(M):
                    for j in range(i + 1, M):
                        L[j, i] = L[i, j]
                        L[i, j] = 0.0
                phase[0] = 1
                tr = 0.0
                for v in L.ravel():
                    tr += v * v
                _p_ht(R, Hs[k], G)  # K = P_post Hᵀ (unit noise)
                for i in range(M):
                    for a in range(r):
                        K[k, i, a] = G[i, a]
            else:
                K[k] = np.nan
            if _nonfinite(X):
                return STATUS_OVERFLOW, k
        else:
            lam_k = lam
            if max_trace > 0.0 or k % 256 == 0:
                tr = 0.0
                for v in L.ravel():
                    tr += v * v
            if max_trace > 0.0:
                lam_k = min(1.0, max(lam, tr / max_trace))
            lam_ks[k] = lam_k
            if lam_k != 1.0:
                s = 1.0 / np.sqrt(lam_k)
                tr /= lam_k
                for i in range(M):
                    for j in range(M):
                        L[i, j] *= s
            if r == 1:
                for i in range(M):
                    h[i] = Hs[k, 0, i]
                alpha = _carlson_row(L, h, f, g, cw, M)
                tr -= _sq(g, M) / alpha
                S[k, 0, 0] = alpha
                inv_alpha = 1.0 / alpha
                for i in range(M):
                    gain = g[i] * inv_alpha
                    K[k, i, 0] = gain
                    for c in range(q):
                        X[i, c] += gain * Y[k, 0, c]
                if not np.isfinite(alpha):
                    return STATUS_OVERFLOW, k
            else:
                for a in range(r):  # A = H Tᵀ, G = Tᵀ Aᵀ = P_prior Hᵀ, S = A Aᵀ + I
                    for j in range(M):
                        acc = 0.0
                        for i in range(j + 1):
                            acc += Hs[k, a, i] * L[j, i]
                        A[a, j] = acc
                for i in range(M):
                    for a in range(r):
                        acc = 0.0
                        for j in range(i, M):
                            acc += L[j, i] * A[a, j]
                        G[i, a] = acc
                for a in range(r):
                    for c in range(r):
                        acc = 1.0 if a == c else 0.0
                        for j in range(M):
                            acc += A[a, j] * A[c, j]
                        S[k, a, c] = acc
                        C[a, c] = acc
                Kk = np.linalg.solve(C, G.T).T  # K = G S⁻¹ (S is symmetric)
                for i in range(M):
                    for a in range(r):
                        K[k, i, a] = Kk[i, a]
                    for c in range(q):
                        acc = 0.0
                        for a in range(r):
                            acc += Kk[i, a] * Y[k, a, c]
                        X[i, c] += acc
                for a in range(r):
                    for i in range(M):
                        h[i] = Hs[k, a, i]
                    alpha = _carlson_row(L, h, f, g, cw, M)
                    tr -= _sq(g, M) / alpha
                    if not np.isfinite(alpha):
                        return STATUS_OVERFLOW, k
            if not tr < TRACE_LIMIT:  # also catches NaN (from α or a NaN row)
                return STATUS_OVERFLOW, k
            for a in range(r):  # NaN / inf in z reach y first: x = x + K y
                for c in range(q):
                    if not np.isfinite(Y[k, a, c]):
                        return STATUS_OVERFLOW, k
        for i in range(M):
            for c in range(q):
                xs[k, i, c] = X[i, c]
        if store:
            if phase[0] == 0:
                Ps[k] = np.nan
            else:
                Ps[k] = L.T @ L
    if _nonfinite(X) or (phase[0] == 1 and _nonfinite(L)):
        return STATUS_OVERFLOW, n - 1
    return 0, -1
