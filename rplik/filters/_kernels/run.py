"""Checked single steps (``update``) and runs over a sequence (``batch_filter``).

Every function here applies :func:`~rplik.filters._kernels.step.step_r1` (one regressor row)
or :func:`~rplik.filters._kernels.step.step_rows` (``r > 1`` rows) and adds the bookkeeping of
its caller: finiteness checks, the prior, the history arrays. None allocates: the estimator
passes its workspaces.
"""

from __future__ import annotations

import math

from numba import njit

from rplik.filters._kernels.frame import copy_matrix, copy_state, store_matrix
from rplik.filters._kernels.step import (
    STATUS_NONFINITE_H,
    STATUS_NONFINITE_STATE,
    STATUS_NONFINITE_Z,
    STATUS_OK,
    all_finite,
    effective_lambda,
    loglik_S,
    state_finite,
    step_r1,
    step_rows,
)

__all__ = [
    "MAX_STATIC_DIM",
    "rls_run_r1",
    "rls_run_rows",
    "rls_step_r1",
    "rls_step_rows",
    "static_dim",
    "static_dims",
]

MAX_STATIC_DIM = 16
"""Largest number of parameters for which the single-row kernels are compiled with ``M`` fixed."""

_JIT = {"cache": True, "error_model": "numpy", "nogil": True}


def static_dim(M: int) -> tuple[int, ...]:
    """The ``m_static`` argument of the single-row kernels: ``M`` zeros, or ``()`` above 16.

    A tuple's length is part of its numba type, so passing ``static_dim(M)`` makes numba
    compile (and cache on disk) one specialisation of the kernel per ``M`` with ``M`` a
    constant, and LLVM unrolls the loops over the parameters; larger problems share one
    generic compilation, where unrolling gains little. The cost is one compilation per ``M``
    (``benchmarks/bench_coldstart.py`` measures both sides).
    """
    return (0,) * M if M <= MAX_STATIC_DIM else ()


def static_dims(M: int, r: int) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """The ``dims`` argument of the kernels: :func:`static_dim` of ``M`` and of ``r`` (or ``q``).

    Each size up to 16 is fixed at compile time (one compilation per pair); a larger one is not.
    """
    return static_dim(M), static_dim(r)


@njit(inline="always", **_JIT)
def _input_status(Z, H):
    """``STATUS_NONFINITE_Z`` / ``_H`` when ``Z`` or ``H`` holds NaN or infinity, else OK."""
    if not all_finite(Z):
        return STATUS_NONFINITE_Z
    if not all_finite(H):
        return STATUS_NONFINITE_H
    return STATUS_OK


@njit(**_JIT)
def rls_step_r1(X, P, lam, max_trace, Z, H, Xn, Pn, Xp, Pp, K, Y, S, Zp, G, out):
    """One checked step with one regressor row ``H`` (1, M), outputs ``Z`` (1, q).

    Writes the new state to ``Xn`` (M, q), ``Pn`` (M, M), the prior to ``Xp``, ``Pp``, the gain
    to ``K`` (M, 1), the innovation to ``Y`` (1, q), its variance to ``S`` (1, 1), the
    one-step-ahead prediction ``H Xp`` to ``Zp`` (1, q), the log-likelihood to ``out[0]`` and ``lam_k`` to ``out[1]``; ``G`` (2, M) is workspace.
    Returns ``STATUS_OK``, or ``STATUS_NONFINITE_Z`` / ``STATUS_NONFINITE_H`` when ``Z`` or
    ``H`` holds NaN or infinity (nothing written), or ``STATUS_NONFINITE_STATE`` when the new
    ``x`` or ``P`` is not finite (covariance wind-up).
    """
    status = _input_status(Z, H)
    if status != STATUS_OK:
        return status
    lam_k = effective_lambda(P, lam, max_trace)
    M = P.shape[0]
    inv_lam = 1.0 / lam_k
    for i in range(M):
        for c in range(X.shape[1]):
            Xp[i, c] = X[i, c]
            Xn[i, c] = X[i, c]
        for j in range(M):
            Pp[i, j] = P[i, j] * inv_lam
            Pn[i, j] = P[i, j]
    s = step_r1(Xn, Pn, lam_k, Z, H, 0, G, Y, 0, M, X.shape[1])
    for i in range(M):
        K[i, 0] = G[0, i]
    for c in range(X.shape[1]):
        acc = 0.0
        for i in range(M):
            acc += H[0, i] * Xp[i, c]
        Zp[0, c] = acc
    S[0, 0] = s / lam_k
    out[0] = loglik_S(S[0, 0], Y, 0)
    out[1] = lam_k
    if not state_finite(Xn, Pn):
        return STATUS_NONFINITE_STATE
    return STATUS_OK


@njit(**_JIT)
def rls_step_rows(X, P, lam, max_trace, Z, H, Xn, Pn, Xp, Pp, K, Y, S, Zp, L, W, v, out):
    """:func:`rls_step_r1` for ``r > 1`` regressor rows ``H`` (r, M), ``Z`` (r, q).

    ``K`` is (M, r), ``S`` (r, r), ``Zp`` (r, q); ``L`` (r, r), ``W`` (M, r) and ``v`` (r,) are
    workspace.
    """
    status = _input_status(Z, H)
    if status != STATUS_OK:
        return status
    lam_k = effective_lambda(P, lam, max_trace)
    M = P.shape[0]
    r = H.shape[0]
    out[0] = step_rows(X, P, lam_k, Z, H, Xn, Pn, Xp, Pp, K, Y, S, L, W, v, True, M, r)
    out[1] = lam_k
    for j in range(r):
        for c in range(X.shape[1]):
            acc = 0.0
            for i in range(M):
                acc += H[j, i] * Xp[i, c]
            Zp[j, c] = acc
    if not state_finite(Xn, Pn):
        return STATUS_NONFINITE_STATE
    return STATUS_OK


@njit(**_JIT)
def rls_run_r1(X, P, lam, max_trace, Z2, H2, xs, Ps, Ks, Y2, Ss, Pp_last, last, Xa, Pa, G, dims):
    """Run the single-row recursion over ``n`` samples, updating ``X`` and ``P`` in place.

    ``Z2`` (n, q) and ``H2`` (n, M) are the data: a NaN or infinity in them reaches ``s``,
    ``x`` or ``P`` at its own sample, so the run stops there as it does for wind-up (the caller
    then tells the two apart). The history arrays ``xs`` (n, M, q) (a-posteriori; the priors
    are ``X`` then ``xs[:-1]``), ``Ks`` (n, M, 1), ``Y2`` (n, q), ``Ss`` (n, 1, 1) are always
    filled; ``Ps`` (n, M, M) only when its first dimension is ``n`` (pass ``(0, M, M)`` to skip
    storing covariances). ``Pp_last`` (M, M) receives the last step's ``P_prior``, ``last`` (2,)
    its ``lam_k`` and log-likelihood (computed as :func:`rls_step_r1` does, so ``update`` and
    ``batch_filter`` leave the same value on the estimator). ``Xa`` (M, q), ``Pa`` (M, M) and
    ``G`` (2, M) are workspace. ``dims`` is :func:`static_dims` of ``(M, q)``: when its tuples
    are non-empty, their lengths are ``M`` and ``q`` as compile-time constants (one compilation
    per pair, loops unrolled).
    Every step is :func:`~rplik.filters._kernels.step.step_r1`, so the results are
    bit-identical to a loop of ``update``.
    Returns -1, or the index of the sample where the recursion was found not finite (a
    non-finite ``x`` or datum at its own sample, a non-finite ``P`` at the next one or at the
    end); then ``X`` and ``P`` are left as they were.
    """
    n = Z2.shape[0]
    m_static, q_static = dims
    M = len(m_static) if len(m_static) > 0 else P.shape[0]
    q = len(q_static) if len(q_static) > 0 else X.shape[1]
    store_P = Ps.shape[0] == n
    copy_state(Xa, Pa, X, P, M, q)
    lam_k = lam
    for k in range(n):
        if max_trace > 0.0:
            lam_k = effective_lambda(Pa, lam, max_trace)
        if k == n - 1:
            inv_lam = 1.0 / lam_k
            for i in range(M):
                for j in range(M):
                    Pp_last[i, j] = Pa[i, j] * inv_lam
        s = step_r1(Xa, Pa, lam_k, Z2, H2, k, G, Y2, k, M, q)
        for i in range(M):
            Ks[k, i, 0] = G[0, i]
            for c in range(q):
                xs[k, i, c] = Xa[i, c]
        # inf and NaN propagate: a non-finite z, h or x makes this sample's innovation
        # non-finite, a non-finite P makes the next sample's s non-finite (and the final state
        # is checked after the loop)
        check = s
        for c in range(q):
            check += Y2[k, c]
        Ss[k, 0, 0] = s / lam_k
        if not math.isfinite(check):
            return k
        if store_P:
            store_matrix(Ps, k, Pa, M)
    if not state_finite(Xa, Pa):
        return n - 1
    copy_state(X, P, Xa, Pa, M, q)
    last[0] = lam_k
    last[1] = loglik_S(Ss[n - 1, 0, 0], Y2, n - 1)
    return -1


@njit(**_JIT)
def rls_run_rows(X, P, lam, max_trace, Zs, Hs, xs, Ps, Ks, Ys, Ss, Pp_last, last, work, dims):
    """:func:`rls_run_r1` for ``r > 1`` regressor rows per sample.

    ``Zs`` (n, r, q), ``Hs`` (n, r, M), ``Ks`` (n, M, r), ``Ys`` (n, r, q), ``Ss`` (n, r, r).
    ``work`` is the tuple ``(Xa, Xb, Xp (M, q), Pa, Pb, Pp (M, M), L (r, r), W (M, r), v (r,))``
    of workspaces. The log-likelihood of the last step is computed in the step, as in
    :func:`rls_step_rows`. ``dims`` is :func:`static_dims` of ``(M, r)``: non-empty tuples make
    ``M`` and ``r`` compile-time constants (one compilation per pair).
    """
    n = Zs.shape[0]
    m_static, r_static = dims
    M = len(m_static) if len(m_static) > 0 else P.shape[0]
    r = len(r_static) if len(r_static) > 0 else Hs.shape[1]
    q = X.shape[1]
    Xa, Xb, Xp, Pa, Pb, Pp, L, W, v = work
    store_P = Ps.shape[0] == n
    copy_state(Xa, Pa, X, P, M, q)
    lam_k = lam
    ll = 0.0
    for k in range(n):
        lam_k = effective_lambda(Pa, lam, max_trace)
        ll = step_rows(
            Xa, Pa, lam_k, Zs[k], Hs[k], Xb, Pb, Xp, Pp, Ks[k], Ys[k], Ss[k], L, W, v,
            k == n - 1, M, r,
        )  # fmt: skip
        Xa, Xb = Xb, Xa
        Pa, Pb = Pb, Pa
        if not state_finite(Xa, Pa):
            return k
        for i in range(M):
            for c in range(q):
                xs[k, i, c] = Xa[i, c]
        if store_P:
            store_matrix(Ps, k, Pa, M)
    copy_state(X, P, Xa, Pa, M, q)
    copy_matrix(Pp_last, Pp, M)
    last[0] = lam_k
    last[1] = ll
    return -1
