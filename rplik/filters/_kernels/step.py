"""One RLS step: the single-row step and the block step, shared by every other kernel.

``step_r1`` (one regressor row) is the only implementation of the step that ``update``, the
batch run and the particle bank take for ``r = 1``; ``step_rows`` is the block step for
``r > 1`` regressor rows per sample. Both are ``inline="always"``: numba copies them into each
caller, where a compile-time ``M`` (see :func:`~rplik.filters._kernels.run.static_dim`) lets
LLVM unroll their loops. Neither allocates: callers pass every workspace.
"""

from __future__ import annotations

import math

from numba import njit

__all__ = [
    "STATUS_NONFINITE_H",
    "STATUS_NONFINITE_STATE",
    "STATUS_NONFINITE_Z",
    "STATUS_OK",
    "all_finite",
    "effective_lambda",
    "loglik_S",
    "state_finite",
    "step_r1",
    "step_rows",
]

STATUS_OK = 0
STATUS_NONFINITE_Z = 1
STATUS_NONFINITE_H = 2
STATUS_NONFINITE_STATE = 3
_LOG_2PI = math.log(2.0 * math.pi)

_JIT = {"cache": True, "error_model": "numpy", "nogil": True}


@njit(inline="always", **_JIT)
def effective_lambda(P, lam, max_trace):
    """Forgetting factor of this step (anti-windup when ``max_trace > 0``)."""
    if max_trace <= 0.0:
        return lam
    tr = 0.0
    for i in range(P.shape[0]):
        tr += P[i, i]
    lam_k = tr / max_trace
    if lam_k < lam:
        lam_k = lam
    if lam_k > 1.0:
        lam_k = 1.0
    return lam_k


@njit(inline="always", **_JIT)
def step_r1(X, P, lam_k, Z2, H2, k, G, E2, ke, M, q):
    """One in-place step for a single regressor row ``H2[k]`` (M,) and outputs ``Z2[k]`` (q,).

    ``s = λ + hᵀ P h``, ``K = P h / s``, ``X <- X + K e`` with ``e = z - hᵀ X``, and
    ``P <- P / λ - K (P h / λ)ᵀ`` (upper triangle computed and mirrored, so ``P`` stays exactly
    symmetric), with no temporary prior matrix. ``P h / λ`` is formed before the division by
    ``s``, so only two operations (a product and a difference) separate ``1 / s`` from the new
    ``P``: a shorter chain of dependent operations from one sample to the next than
    ``(P - K (P h)ᵀ) / λ`` (about 10 % faster), with the same operation count.
    Rows are addressed by index, not sliced, so no array views (and their reference counts) are
    created in the inner loop. ``M`` and ``q`` are ``P.shape[0]`` and ``X.shape[1]``, passed in
    so that a caller that knows them at compile time (a literal ``1``, or the length of a
    tuple) gets the loops unrolled. ``G`` (2, M) is workspace: on return ``G[0]`` holds
    the gain ``K`` and ``G[1]`` holds ``P_old h / λ``; ``E2[ke]`` (q,) holds the innovation.
    Returns ``s`` (the innovation variance is ``s / λ``).
    """
    inv_lam = 1.0 / lam_k
    s = lam_k
    for i in range(M):
        a = 0.0
        for j in range(M):
            a += P[i, j] * H2[k, j]
        G[0, i] = a
        G[1, i] = a * inv_lam
        s += H2[k, i] * a
    inv_s = 1.0 / s
    for c in range(q):  # written out, not frame.innovation: tests run this as plain Python
        a = Z2[k, c]
        for j in range(M):
            a -= H2[k, j] * X[j, c]
        E2[ke, c] = a
    for i in range(M):
        ki = G[0, i] * inv_s
        G[0, i] = ki
        for c in range(q):
            X[i, c] += ki * E2[ke, c]
        for j in range(i, M):
            v = P[i, j] * inv_lam - ki * G[1, j]
            P[i, j] = v
            P[j, i] = v
    return s


@njit(inline="always", **_JIT)
def loglik_S(S, E2, k):
    """Log-likelihood of innovations ``E2[k]`` (q,) with variance ``S`` each."""
    m = 0.0
    q = E2.shape[1]
    for c in range(q):
        m += E2[k, c] * E2[k, c]
    return -0.5 * (q * (_LOG_2PI + math.log(S)) + m / S)


@njit(inline="always", **_JIT)
def step_rows(X, P, lam_k, Z, H, Xn, Pn, Xp, Pp, K, Y, S, L, W, v, want_ll, M, r):
    """One RLS step with ``r`` regressor rows ``H`` (r, M) from (X, P) into the outputs.

    ``P_prior = P / λ``, ``S = H P_prior Hᵀ + I``, ``K = P_prior Hᵀ S⁻¹``, ``Y = Z - H X``,
    ``Xn = X + K Y``, ``Pn = P_prior - K S Kᵀ`` (upper triangle mirrored). ``L`` (r, r) receives
    the Cholesky factor of ``S``; ``W`` (M, r) is workspace for ``P_prior Hᵀ`` and ``v`` (r,) for
    the Mahalanobis term. Inputs are not modified (outputs may not alias inputs). Returns the
    log-likelihood, or 0 with ``want_ll`` False. ``M`` and ``r`` are ``P.shape[0]`` and
    ``H.shape[0]``, passed in as in :func:`step_r1`.
    """
    q = X.shape[1]
    inv_lam = 1.0 / lam_k
    for i in range(M):
        for j in range(M):
            Pp[i, j] = P[i, j] * inv_lam
        for c in range(q):
            Xp[i, c] = X[i, c]
    # W = P_prior H^T
    for i in range(M):
        for a in range(r):
            acc = 0.0
            for j in range(M):
                acc += Pp[i, j] * H[a, j]
            W[i, a] = acc
    # S = H W + I (symmetric; lower triangle computed, mirrored)
    for a in range(r):
        for b in range(a + 1):
            acc = 0.0
            for j in range(M):
                acc += H[a, j] * W[j, b]
            if a == b:
                acc += 1.0
            S[a, b] = acc
            S[b, a] = acc
    # innovation Y = Z - H x_prior
    for a in range(r):
        for c in range(q):
            acc = Z[a, c]
            for j in range(M):
                acc -= H[a, j] * Xp[j, c]
            Y[a, c] = acc
    # Cholesky S = L L^T (lower triangle; the upper one is never read)
    for a in range(r):
        for b in range(a + 1):
            acc = S[a, b]
            for t in range(b):
                acc -= L[a, t] * L[b, t]
            if a == b:
                L[a, a] = math.sqrt(acc)
            else:
                L[a, b] = acc / L[b, b]
    # K^T = S^-1 W^T: solve L L^T K^T = W^T column by column (one column per state i)
    for i in range(M):
        for a in range(r):
            acc = W[i, a]
            for t in range(a):
                acc -= L[a, t] * K[i, t]
            K[i, a] = acc / L[a, a]
        for a in range(r - 1, -1, -1):
            acc = K[i, a]
            for t in range(a + 1, r):
                acc -= L[t, a] * K[i, t]
            K[i, a] = acc / L[a, a]
    for i in range(M):
        for c in range(q):
            acc = Xp[i, c]
            for a in range(r):
                acc += K[i, a] * Y[a, c]
            Xn[i, c] = acc
    # P = P_prior - K W^T  (= P_prior - K S K^T), upper triangle mirrored
    for i in range(M):
        for j in range(i, M):
            acc = Pp[i, j]
            for a in range(r):
                acc -= K[i, a] * W[j, a]
            Pn[i, j] = acc
            Pn[j, i] = acc
    if not want_ll:
        return 0.0
    logdet = 0.0
    for a in range(r):
        logdet += 2.0 * math.log(L[a, a])
    # Mahalanobis term: sum_c y_c^T S^-1 y_c via forward substitution with L
    maha = 0.0
    for c in range(q):
        total = 0.0
        for a in range(r):
            acc = Y[a, c]
            for t in range(a):
                acc -= L[a, t] * v[t]
            v[a] = acc / L[a, a]
            total += v[a] * v[a]
        maha += total
    return -0.5 * (q * (r * _LOG_2PI + logdet) + maha)


@njit(inline="always", **_JIT)
def all_finite(A):
    """True when no entry of the 2-D array ``A`` is NaN or infinite."""
    for i in range(A.shape[0]):
        for j in range(A.shape[1]):
            if not math.isfinite(A[i, j]):
                return False
    return True


@njit(inline="always", **_JIT)
def state_finite(X, P):
    """True when ``X`` and the diagonal of ``P`` are finite (enough: see the callers)."""
    for i in range(P.shape[0]):
        if not math.isfinite(P[i, i]):
            return False
        for c in range(X.shape[1]):
            if not math.isfinite(X[i, c]):
                return False
    return True
