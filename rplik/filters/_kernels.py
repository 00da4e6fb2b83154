"""Compiled kernels of the recursive least-squares update.

All estimators, the PSO tuner, the scalar-P0 search and the tests share these pure
functions. One general form covers every shape rplik supports: at each sample ``k``
the measurement is ``Z_k = H_k X + noise`` with

- ``X`` of shape ``(M, q)``: ``q`` parameter columns sharing one covariance ``P`` (M, M),
- ``H_k`` of shape ``(r, M)``: ``r`` regressor rows,
- ``Z_k`` of shape ``(r, q)``.

A single output is ``r = q = 1``; several outputs sharing one regressor row (the paper's three
joints) is ``r = 1, q > 1``; several rows per sample for one parameter vector
(``tau = Y(q, qd, qdd) pi``) is ``r > 1, q = 1``.

One step, with forgetting factor ``lam_k`` (Eq. 22-25 of the paper written as a Kalman filter
with ``F = I``, ``Q = 0``, ``R = I``)::

    P_prior = P / lam_k                         x_prior = X
    S       = H P_prior H^T + I                 (r, r)
    K       = P_prior H^T S^-1                  (M, r)
    Y       = Z - H x_prior                     (r, q)  innovation, one-step-ahead error
    X       = x_prior + K Y
    P       = P_prior - K S K^T                 only the upper triangle is computed and
                                                mirrored, so P is exactly symmetric

``lam_k = lam`` unless a trace bound ``max_trace > 0`` is given, in which case
``lam_k = min(1, max(lam, trace(P) / max_trace))`` so that ``trace(P_prior)`` never exceeds
``max(max_trace, trace(P))``: forgetting is switched off while the covariance is already large
(anti-windup for poorly exciting data).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

__all__ = [
    "STATUS_NONFINITE_H",
    "STATUS_NONFINITE_STATE",
    "STATUS_NONFINITE_Z",
    "STATUS_OK",
    "rls_bank_sse",
    "rls_run",
    "rls_run_r1",
    "rls_step",
    "static_dim",
    "static_dims",
    "textbook_rls_run",
]

STATUS_OK = 0
STATUS_NONFINITE_Z = 1
STATUS_NONFINITE_H = 2
STATUS_NONFINITE_STATE = 3
_LOG_2PI = math.log(2.0 * math.pi)
MAX_STATIC_DIM = 16
"""Largest number of parameters for which the batch kernel is compiled with ``M`` fixed."""


def static_dims(M: int, r: int) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """The ``dims_static`` argument of :func:`rls_run`: :func:`static_dim` of ``M`` and ``r``.

    Both are fixed at compile time only when both are at most 16 (one compilation per pair).
    """
    if M <= MAX_STATIC_DIM and r <= MAX_STATIC_DIM:
        return static_dim(M), static_dim(r)
    return (), ()


def static_dim(M: int) -> tuple[int, ...]:
    """The ``m_static`` argument of :func:`rls_run_r1`: ``M`` zeros, or ``()`` above 16.

    A tuple's length is part of its numba type, so passing ``static_dim(M)`` makes numba
    compile (and cache on disk) one specialisation of the kernel per ``M`` with ``M`` a
    constant; larger problems share one generic compilation, where unrolling gains nothing.
    """
    return (0,) * M if M <= MAX_STATIC_DIM else ()


@njit(cache=True, error_model="numpy", inline="always")
def _effective_lambda(P, lam, max_trace):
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


@njit(cache=True, error_model="numpy", inline="always")
def _step_r1(X, P, lam_k, Z2, H2, k, Ph, E2, ke):
    """One in-place step for a single regressor row ``H2[k]`` (M,) and outputs ``Z2[k]`` (q,).

    Same algebra as :func:`_core` with ``r = 1`` (``s = λ S``, ``K = P h / s``,
    ``P <- P / λ - K (P h / λ)^T``, upper triangle mirrored) with no temporary prior matrix.
    ``P h / λ`` is formed before the division by ``s``, so only two operations (a product and
    a difference) separate ``1 / s`` from the new ``P``: a shorter chain of dependent
    operations from one sample to the next than ``(P - K (P h)^T) / λ`` (about 10 % faster),
    with the same operation count and no product of two large numbers.
    Rows are addressed by index, not sliced, so no array views (and their reference counts)
    are created in the inner loop. ``Ph`` (2, M) is workspace: on return ``Ph[0]`` holds
    ``P_old h`` and ``Ph[1]`` holds ``P_old h / λ``; ``E2[ke]`` holds the innovation. Returns
    ``s = λ + hᵀ P_old h``.
    """
    M = P.shape[0]
    q = X.shape[1]
    inv_lam = 1.0 / lam_k
    s = lam_k
    for i in range(M):
        a = 0.0
        for j in range(M):
            a += P[i, j] * H2[k, j]
        Ph[0, i] = a
        Ph[1, i] = a * inv_lam
        s += H2[k, i] * a
    inv_s = 1.0 / s
    for c in range(q):
        a = Z2[k, c]
        for j in range(M):
            a -= H2[k, j] * X[j, c]
        E2[ke, c] = a
    for i in range(M):
        ki = Ph[0, i] * inv_s
        for c in range(q):
            X[i, c] += ki * E2[ke, c]
        for j in range(i, M):
            v = P[i, j] * inv_lam - ki * Ph[1, j]
            P[i, j] = v
            P[j, i] = v
    return s


@njit(cache=True, error_model="numpy", inline="always")
def _loglik_r1(s, lam_k, E2, k):
    """Log-likelihood of innovations ``E2[k]`` (q,) with variance ``S = s / λ`` each."""
    return _loglik_S(s / lam_k, E2, k)


@njit(cache=True, error_model="numpy", inline="always")
def _loglik_S(S, E2, k):
    """Log-likelihood of innovations ``E2[k]`` (q,) with variance ``S`` each."""
    m = 0.0
    q = E2.shape[1]
    for c in range(q):
        m += E2[k, c] * E2[k, c]
    return -0.5 * (q * (_LOG_2PI + math.log(S)) + m / S)


@njit(cache=True, error_model="numpy", inline="always")
def _core(X, P, lam_k, Z, H, Xn, Pn, Xp, Pp, K, Y, S, L, W, v, want_ll, M, r):
    """One RLS step from (X, P) into the output arrays; returns the log-likelihood.

    ``L`` (r, r) receives the Cholesky factor of ``S``; ``W`` (M, r) is workspace for
    ``P_prior H^T`` and ``v`` (r,) for the Mahalanobis term. Inputs are not modified (outputs
    may not alias inputs). With ``want_ll`` False the log-likelihood is skipped (returns 0).
    ``M`` and ``r`` are ``P.shape[0]`` and ``H.shape[0]``, passed in so that a caller that
    knows them at compile time (see :func:`rls_run`) gets this function inlined and unrolled.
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
    if r == 1:
        s = S[0, 0]
        inv_s = 1.0 / s
        for i in range(M):
            K[i, 0] = W[i, 0] * inv_s
        for c in range(q):
            yc = Y[0, c]
            for i in range(M):
                Xn[i, c] = Xp[i, c] + K[i, 0] * yc
        for i in range(M):
            ki = K[i, 0]
            for j in range(i, M):
                v = Pp[i, j] - ki * W[j, 0]
                Pn[i, j] = v
                Pn[j, i] = v
        maha = 0.0
        for c in range(q):
            maha += Y[0, c] * Y[0, c]
        return -0.5 * (q * (_LOG_2PI + math.log(s)) + maha * inv_s)
    # Cholesky S = L L^T
    for a in range(r):
        for b in range(r):
            L[a, b] = 0.0
    for a in range(r):
        for b in range(a + 1):
            acc = S[a, b]
            for t in range(b):
                acc -= L[a, t] * L[b, t]
            if a == b:
                L[a, a] = math.sqrt(acc)
            else:
                L[a, b] = acc / L[b, b]
    logdet = 0.0
    for a in range(r):
        logdet += 2.0 * math.log(L[a, a])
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
    # Mahalanobis term: sum_c y_c^T S^-1 y_c via forward substitution with L
    maha = 0.0
    for c in range(q):
        maha += _maha_col(L, Y, c, v)
    return -0.5 * (q * (r * _LOG_2PI + logdet) + maha)


@njit(cache=True, error_model="numpy")
def _maha_col(L, Y, c, v):
    """``y^T S^-1 y`` for column ``c`` of ``Y`` with ``S = L L^T``; ``v`` (r,) is workspace."""
    r = L.shape[0]
    total = 0.0
    for a in range(r):
        acc = Y[a, c]
        for t in range(a):
            acc -= L[a, t] * v[t]
        v[a] = acc / L[a, a]
        total += v[a] * v[a]
    return total


@njit(cache=True, error_model="numpy")
def _all_finite(A):
    for v in A.flat:
        if not math.isfinite(v):
            return False
    return True


@njit(cache=True, error_model="numpy")
def _state_finite(X, P):
    for i in range(P.shape[0]):
        if not math.isfinite(P[i, i]):
            return False
        for c in range(X.shape[1]):
            if not math.isfinite(X[i, c]):
                return False
    return True


@njit(cache=True, error_model="numpy")
def rls_step(X, P, lam, max_trace, Z, H, Xn, Pn, Xp, Pp, K, Y, S, L, W, out):
    """One checked RLS step; writes the log-likelihood to ``out[0]`` and ``lam_k`` to ``out[1]``.

    Returns a status code: ``STATUS_OK``, or ``STATUS_NONFINITE_Z`` / ``STATUS_NONFINITE_H``
    when ``Z`` or ``H`` holds NaN or infinity, in which case no output is written, or
    ``STATUS_NONFINITE_STATE`` when the new ``x`` or ``P`` is not finite (covariance wind-up).
    """
    if not _all_finite(Z):
        return STATUS_NONFINITE_Z
    if not _all_finite(H):
        return STATUS_NONFINITE_H
    lam_k = _effective_lambda(P, lam, max_trace)
    if H.shape[0] == 1:
        M = P.shape[0]
        inv_lam = 1.0 / lam_k
        for i in range(M):
            for c in range(X.shape[1]):
                Xp[i, c] = X[i, c]
                Xn[i, c] = X[i, c]
            for j in range(M):
                Pp[i, j] = P[i, j] * inv_lam
                Pn[i, j] = P[i, j]
        Ph = np.empty((2, M))
        sval = _step_r1(Xn, Pn, lam_k, Z, H, 0, Ph, Y, 0)
        inv_s = 1.0 / sval
        for i in range(M):
            K[i, 0] = Ph[0, i] * inv_s  # the gain _step_r1 applied
        S[0, 0] = sval / lam_k
        out[0] = _loglik_r1(sval, lam_k, Y, 0)
    else:
        r = H.shape[0]
        out[0] = _core(
            X, P, lam_k, Z, H, Xn, Pn, Xp, Pp, K, Y, S, L, W, np.empty(r), True, P.shape[0], r
        )
    out[1] = lam_k
    if not _state_finite(Xn, Pn):
        return STATUS_NONFINITE_STATE
    return STATUS_OK


@njit(cache=True, error_model="numpy")
def rls_run_r1(X, P, lam, max_trace, Z2, H2, xs, Ps, Ks, Y2, Ss, Pp_last, last, m_static):
    """:func:`rls_run` for one regressor row per sample (2-D ``Z2`` (n, q), ``H2`` (n, M), ``Y2``
    (n, q)), compiled once per ``M`` (``RecursiveLeastSquares.batch_filter`` calls it directly).

    The same arithmetic as :func:`_step_r1`, in the same order (so the results are
    bit-identical to ``update``), written out flat: this loop is the hot path of
    ``batch_filter`` and every benchmark. ``m_static`` is :func:`static_dim` of ``M``: when it
    is a non-empty tuple, its length (part of its numba type) is ``M`` as a compile-time
    constant, so this function is compiled once per ``M`` and every loop over the parameters is
    unrolled (20 instead of 35 ns per sample at ``M = 4``).
    """
    n = Z2.shape[0]
    M = len(m_static) if len(m_static) > 0 else P.shape[0]
    q = X.shape[1]
    store_P = Ps.shape[0] == n
    Xa = X.copy()
    Pa = P.copy()
    Ph = np.empty(M)
    Phl = np.empty(M)  # P h / λ
    lam_k = lam
    for k in range(n):
        if max_trace > 0.0:
            lam_k = _effective_lambda(Pa, lam, max_trace)
        inv_lam = 1.0 / lam_k
        if k == n - 1:
            for i in range(M):
                for j in range(M):
                    Pp_last[i, j] = Pa[i, j] * inv_lam
        s = lam_k
        for i in range(M):
            a = 0.0
            for j in range(M):
                a += Pa[i, j] * H2[k, j]
            Ph[i] = a
            Phl[i] = a * inv_lam
            s += H2[k, i] * a
        inv_s = 1.0 / s
        # inf and NaN propagate through a sum: one test per sample covers s, x and diag(P)
        check = s
        if q == 1:  # one output: scalar innovation, no inner loop over outputs
            e = Z2[k, 0]
            for j in range(M):
                e -= H2[k, j] * Xa[j, 0]
            Y2[k, 0] = e
            for i in range(M):
                ki = Ph[i] * inv_s
                Ks[k, i, 0] = ki
                v = Xa[i, 0] + ki * e
                Xa[i, 0] = v
                xs[k, i, 0] = v
                for j in range(i, M):
                    w = Pa[i, j] * inv_lam - ki * Phl[j]
                    Pa[i, j] = w
                    Pa[j, i] = w
                check += v + Pa[i, i]
        else:
            for c in range(q):
                e = Z2[k, c]
                for j in range(M):
                    e -= H2[k, j] * Xa[j, c]
                Y2[k, c] = e
            for i in range(M):
                ki = Ph[i] * inv_s
                Ks[k, i, 0] = ki
                for c in range(q):
                    v = Xa[i, c] + ki * Y2[k, c]
                    Xa[i, c] = v
                    xs[k, i, c] = v
                    check += v
                for j in range(i, M):
                    w = Pa[i, j] * inv_lam - ki * Phl[j]
                    Pa[i, j] = w
                    Pa[j, i] = w
                check += Pa[i, i]
        Ss[k, 0, 0] = s / lam_k
        if not math.isfinite(check):
            return k
        if store_P:
            for i in range(M):
                for j in range(M):
                    Ps[k, i, j] = Pa[i, j]
    for i in range(M):
        for c in range(q):
            X[i, c] = Xa[i, c]
        for j in range(M):
            P[i, j] = Pa[i, j]
    last[0] = lam_k
    last[1] = _loglik_S(Ss[n - 1, 0, 0], Y2, n - 1)
    return -1


@njit(cache=True, error_model="numpy")
def rls_run(X, P, lam, max_trace, Zs, Hs, xs, Ps, Ks, Ys, Ss, Pp_last, last, dims_static):
    """Run the RLS recursion over ``n`` samples, updating ``X`` and ``P`` in place.

    ``Zs`` (n, r, q) and ``Hs`` (n, r, M) are the data: a NaN or infinity in them reaches
    ``s``, ``x`` or ``P`` at its own sample, so the run stops there as it does for wind-up (the
    caller then tells the two apart). The history
    arrays ``xs`` (n, M, q) (a-posteriori; the priors are ``X`` then ``xs[:-1]``),
    ``Ks`` (n, M, r), ``Ys`` (n, r, q), ``Ss`` (n, r, r) are always filled (the
    log-likelihood is derived from ``Ys`` and ``Ss`` afterwards, outside the loop);
    ``Ps`` (n, M, M) is filled only when its first dimension is ``n`` (pass ``(0, M, M)`` to
    skip storing covariances).
    ``Pp_last`` (M, M) receives the last step's ``P_prior``, ``last`` (2,) its ``lam_k`` and
    log-likelihood (computed as :func:`rls_step` does, so ``update`` and ``batch_filter``
    leave the same value on the estimator). ``dims_static`` is :func:`static_dims` of
    ``(M, r)``: with non-empty tuples, ``M`` and ``r`` are compile-time constants of this
    compilation (as in :func:`rls_run_r1`).
    Returns -1, or the index of the first sample after which ``x`` or ``P`` was not finite
    (then ``X`` and ``P`` are left as they were).
    """
    n = Zs.shape[0]
    m_static, r_static = dims_static
    M = len(m_static) if len(m_static) > 0 else P.shape[0]
    r = len(r_static) if len(r_static) > 0 else Hs.shape[1]
    q = X.shape[1]
    store_P = Ps.shape[0] == n
    Xa = X.copy()
    Pa = P.copy()
    Xb = np.empty_like(Xa)
    Pb = np.empty_like(Pa)
    Pp = np.empty((M, M))
    Xp = np.empty_like(Xa)
    L = np.empty((r, r))
    W = np.empty((M, r))
    v = np.empty(r)
    lam_k = lam
    if r == 1:
        return rls_run_r1(
            X,
            P,
            lam,
            max_trace,
            Zs.reshape((n, q)),
            Hs.reshape((n, M)),
            xs,
            Ps,
            Ks,
            Ys.reshape((n, q)),
            Ss,
            Pp_last,
            last,
            (),  # one generic compilation here; see rls_run_r1 for the per-M one
        )
    ll = 0.0
    for k in range(n):
        lam_k = _effective_lambda(Pa, lam, max_trace)
        ll = _core(
            Xa,
            Pa,
            lam_k,
            Zs[k],
            Hs[k],
            Xb,
            Pb,
            Xp,
            Pp,
            Ks[k],
            Ys[k],
            Ss[k],
            L,
            W,
            v,
            k == n - 1,
            M,
            r,
        )
        Xa, Xb = Xb, Xa
        Pa, Pb = Pb, Pa
        if not _state_finite(Xa, Pa):
            return k
        for i in range(M):
            for c in range(q):
                xs[k, i, c] = Xa[i, c]
        if store_P:
            for i in range(M):
                for j in range(M):
                    Ps[k, i, j] = Pa[i, j]
    for i in range(M):
        for c in range(q):
            X[i, c] = Xa[i, c]
        for j in range(M):
            P[i, j] = Pa[i, j]
            Pp_last[i, j] = Pp[i, j]
    last[0] = lam_k
    last[1] = ll
    return -1


@njit(cache=True, error_model="numpy")
def _bank_one_r1(p0, lam, X0, Z2, H2, max_trace, out):
    """SSE of one filter, single regressor row per sample; ``out`` (q,)."""
    M = p0.shape[0]
    n, q = Z2.shape
    X = X0.copy()
    P = np.zeros((M, M))
    for i in range(M):
        P[i, i] = p0[i]
    Ph = np.empty((2, M))
    e = np.empty((1, q))
    acc = np.zeros(q)
    for k in range(n):
        lam_k = _effective_lambda(P, lam, max_trace)
        _step_r1(X, P, lam_k, Z2, H2, k, Ph, e, 0)
        for c in range(q):
            acc[c] += e[0, c] * e[0, c]
    ok = _state_finite(X, P)
    for c in range(q):
        out[c] = acc[c] if ok and math.isfinite(acc[c]) else np.inf


@njit(cache=True, error_model="numpy")
def _bank_one_general(p0, lam, X0, Zs, Hs, max_trace, out):
    """SSE of one filter, several regressor rows per sample; ``out`` (r, q)."""
    M = p0.shape[0]
    n = Zs.shape[0]
    r = Hs.shape[1]
    q = X0.shape[1]
    Xa = X0.copy()
    Pa = np.zeros((M, M))
    for i in range(M):
        Pa[i, i] = p0[i]
    Xb = np.empty_like(Xa)
    Pb = np.empty_like(Pa)
    Xp = np.empty_like(Xa)
    Pp = np.empty((M, M))
    K = np.empty((M, r))
    Y = np.empty((r, q))
    S = np.empty((r, r))
    L = np.empty((r, r))
    W = np.empty((M, r))
    v = np.empty(r)
    acc = np.zeros((r, q))
    for k in range(n):
        lam_k = _effective_lambda(Pa, lam, max_trace)
        _core(Xa, Pa, lam_k, Zs[k], Hs[k], Xb, Pb, Xp, Pp, K, Y, S, L, W, v, False, M, r)
        Xa, Xb = Xb, Xa
        Pa, Pb = Pb, Pa
        for a in range(r):
            for c in range(q):
                acc[a, c] += Y[a, c] * Y[a, c]
    ok = _state_finite(Xa, Pa)
    for a in range(r):
        for c in range(q):
            out[a, c] = acc[a, c] if ok and math.isfinite(acc[a, c]) else np.inf


@njit(cache=True, error_model="numpy", parallel=True)
def rls_bank_sse(P0diag, lams, X0, Zs, Hs, max_trace):
    """Sum of squared one-step-ahead errors of a bank of RLS filters.

    Filter ``b`` starts from ``x0 = X0`` and ``P0 = diag(P0diag[b])`` with forgetting factor
    ``lams[b]``; all filters see the same data ``Zs`` (n, r, q), ``Hs`` (n, r, M) (C-contiguous).
    Returns ``sse`` of shape ``(B, r, q)``: per filter and output channel, the sum over samples of
    the squared a-priori error ``(Z_k - H_k x_{k-1})^2``. A filter whose recursion produces a
    non-finite number gets ``inf`` on every channel. Filters run in parallel threads.
    """
    B = P0diag.shape[0]
    M = P0diag.shape[1]
    n = Zs.shape[0]
    r = Hs.shape[1]
    q = X0.shape[1]
    sse = np.empty((B, r, q))
    if r == 1:
        Z2 = Zs.reshape((n, q))
        H2 = Hs.reshape((n, M))
        for b in prange(B):
            _bank_one_r1(P0diag[b], lams[b], X0, Z2, H2, max_trace, sse[b, 0])
    else:
        for b in prange(B):
            _bank_one_general(P0diag[b], lams[b], X0, Zs, Hs, max_trace, sse[b])
    return sse


@njit(cache=True, error_model="numpy")
def textbook_rls_run(x, P, lam, zs, Hs):
    """The textbook update of Eq. 23-25 for one output, with no symmetrisation.

    Used only by tests and benchmarks to show why rplik does not use it. Returns the number
    of steps completed before ``P`` stopped being finite (``n`` when it stayed finite).
    """
    n = zs.shape[0]
    M = x.shape[0]
    for k in range(n):
        h = Hs[k]
        Ph = P @ h
        den = lam + h @ Ph
        Lg = Ph / den
        x = x + Lg * (zs[k] - h @ x)
        P = (P - np.outer(Lg, h @ P)) / lam
        for i in range(M):
            for j in range(M):
                if not math.isfinite(P[i, j]):
                    return k
    return n
