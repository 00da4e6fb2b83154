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
- :func:`run_done`: the final check of the covariance.

All are ``inline="always"``: numba copies them into each kernel, where a compile-time ``M``
(:func:`~rplik.filters._kernels.run.static_dim`) lets LLVM unroll their loops, so a kernel
written with them runs as fast as one written out (the benchmarks compare them with peers).
"""

from __future__ import annotations

import math

from numba import njit

__all__ = [
    "copy_matrix",
    "gain_step",
    "innovation",
    "quad_form",
    "run_done",
    "sample_finite",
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
