"""The frame every single-row kernel shares: innovation, gain step, symmetric update, checks.

A recursive estimator with one regressor row ``h_k`` (M,) per sample and ``q`` parameter
columns ``X`` (M, q) differs from another only in its gain and its covariance update; the rest
of a sample is the same lines in every kernel (Kalman, directional forgetting, gradient, RLS):

- :func:`innovation`: ``e = z_k - h_kᵀ X`` into a history row;
- :func:`gain_step`: ``K = scale W``, ``X ← X + K e``, the gain and the estimate recorded;
- :func:`quad_form`: ``W = P h_k`` and ``h_kᵀ P h_k``;
- :func:`symmetric_downdate`: ``P ← P - a U Vᵀ`` on the upper triangle, mirrored (``P`` stays
  exactly symmetric);
- :func:`sample_finite`, :func:`store_matrix`: the per-sample finiteness check and the
  covariance history;
- :func:`run_done`: the final check of the covariance;
- :func:`copy_state`, :func:`start_state`, :func:`copy_matrix`: a run's working copy of the
  state, its result, a bank filter's start;
- :func:`covariance_row_run`: the whole one-row covariance recursion, of which the Kalman
  filter and directional forgetting are two settings.

All are ``inline="always"``: numba copies them into each kernel, where a compile-time ``M``
(:func:`~rplik.filters._kernels.run.static_dim`) lets LLVM unroll their loops, so a kernel
written with them runs as fast as one written out (the benchmarks compare them with peers).
"""

from __future__ import annotations

import math

from numba import njit

__all__ = [
    "copy_matrix",
    "copy_state",
    "covariance_row_run",
    "gain_step",
    "innovation",
    "quad_form",
    "run_done",
    "sample_finite",
    "start_state",
    "store_matrix",
    "symmetric_downdate",
]

_JIT = {"cache": True, "error_model": "numpy", "nogil": True}


@njit(inline="always", **_JIT)
def innovation(Z2, H2, k, X, E2, ke, M, q):
    """``E2[ke, c] = Z2[k, c] - Σ_j H2[k, j] X[j, c]`` for every column ``c``."""
    for c in range(q):
        e = Z2[k, c]
        for j in range(M):
            e -= H2[k, j] * X[j, c]
        E2[ke, c] = e


@njit(inline="always", **_JIT)
def gain_step(X, W, scale, Ks, E2, xs, k, M, q):
    """``K = scale W``; ``X ← X + K E2[k]``; ``Ks[k, :, 0] = K``, ``xs[k] = X``.

    Returns the sum of the new ``X`` (NaN or infinite when any entry is).
    """
    check = 0.0
    for i in range(M):
        ki = W[i] * scale
        Ks[k, i, 0] = ki
        for c in range(q):
            X[i, c] += ki * E2[k, c]
            xs[k, i, c] = X[i, c]
            check += X[i, c]
    return check


@njit(inline="always", **_JIT)
def quad_form(P, H2, k, W, M):
    """``W = P h_k`` and return ``h_kᵀ P h_k``."""
    r = 0.0
    for i in range(M):
        a = 0.0
        for j in range(M):
            a += P[i, j] * H2[k, j]
        W[i] = a
        r += H2[k, i] * a
    return r


@njit(inline="always", **_JIT)
def symmetric_downdate(P, a, U, V, M):
    """``P ← P - a U Vᵀ`` computed on the upper triangle and mirrored."""
    for i in range(M):
        ai = a * U[i]
        for j in range(i, M):
            v = P[i, j] - ai * V[j]
            P[i, j] = v
            P[j, i] = v


@njit(inline="always", **_JIT)
def copy_state(X_to, P_to, X_from, P_from, M, q):
    """``X_to = X_from`` (M, q) and ``P_to = P_from`` (M, M): a run's working copy, or its result."""
    for i in range(M):
        for c in range(q):
            X_to[i, c] = X_from[i, c]
        for j in range(M):
            P_to[i, j] = P_from[i, j]


@njit(inline="always", **_JIT)
def start_state(X, P, X0, P0diag, M, q):
    """``X = X0`` and ``P = diag(P0diag)``: one filter of a bank at its start."""
    for i in range(M):
        for c in range(q):
            X[i, c] = X0[i, c]
        for j in range(M):
            P[i, j] = 0.0
        P[i, i] = P0diag[i]


@njit(inline="always", **_JIT)
def copy_matrix(dst, src, M):
    """``dst[:M, :M] = src[:M, :M]``."""
    for i in range(M):
        for j in range(M):
            dst[i, j] = src[i, j]


@njit(inline="always", **_JIT)
def sample_finite(check, E2, k, q):
    """Whether sample ``k`` left a finite state: ``check`` plus its innovations are finite.

    A NaN or infinity in the data or the state reaches the innovation, the gain or the
    estimate at its own sample; a covariance that overflows reaches the next sample's gain
    (and :func:`run_done` checks the last one).
    """
    for c in range(q):
        check += E2[k, c]
    return math.isfinite(check)


@njit(inline="always", **_JIT)
def store_matrix(Ps, k, P, M):
    """Copy ``P`` (M, M) into the history slot ``Ps[k]``."""
    for i in range(M):
        for j in range(M):
            Ps[k, i, j] = P[i, j]


@njit(inline="always", **_JIT)
def run_done(P, M, n):
    """-1 when the diagonal of the final ``P`` is finite, else ``n - 1`` (the last sample)."""
    for i in range(M):
        if not math.isfinite(P[i, i]):
            return n - 1
    return -1


@njit(inline="always", **_JIT)
def covariance_row_run(X, P, Q, R, mu, random_walk, Z2, H2, xs, Ps, Ks, Ys, Ss, Pp_last, W, M):
    """The one-row covariance recursion of the Kalman filter and of directional forgetting.

    Per sample: ``P⁻ = P + Q`` (``random_walk``; else ``P⁻ = P``), ``W = P⁻ h``,
    ``r = hᵀ P⁻ h``, ``s = R + r``, ``K = W / s``, ``X ← X + K e``, and the downdate
    ``P ← P⁻ - a W Wᵀ`` with ``a = 1 / s`` (Kalman) or, for directional forgetting
    (``R = 1``, factor ``mu``), ``a = β / (μ s)``, ``β = μ - (1 - μ) / r``, only when
    ``r > 0``. ``Ss[k] = s``; ``Pp_last`` receives the last ``P⁻``. Returns -1, or the first
    sample where ``r < 0`` (``P`` lost positive semi-definiteness) or the state stopped being
    finite.
    """
    n = Z2.shape[0]
    q = X.shape[1]
    store_P = Ps.shape[0] == n
    for k in range(n):
        if random_walk:
            for i in range(M):
                for j in range(M):
                    P[i, j] += Q[i, j]
        if k == n - 1:
            copy_matrix(Pp_last, P, M)
        r = quad_form(P, H2, k, W, M)
        if not r >= 0.0:  # hᵀ P⁻ h < 0 (or NaN): P⁻ is no longer positive semi-definite
            return k
        s = R + r
        inv = 1.0 / s
        innovation(Z2, H2, k, X, Ys, k, M, q)
        check = s + gain_step(X, W, inv, Ks, Ys, xs, k, M, q)
        if random_walk:
            symmetric_downdate(P, inv, W, W, M)
        elif r > 0.0:
            symmetric_downdate(P, (mu - (1.0 - mu) / r) * inv / mu, W, W, M)
        Ss[k, 0, 0] = s
        if not sample_finite(check, Ys, k, q):
            return k
        if store_P:
            store_matrix(Ps, k, P, M)
    return run_done(P, M, n)
