"""A bank of independent RLS filters on the same data: the cost of a PSO swarm or a P0 grid.

The kernels release the GIL (``nogil=True``): :class:`~rplik.filters.search.PredictionCost`
runs slices of the bank in a pool of threads, and callers may run independent banks
(independent swarms) in their own threads. Each filter is computed by the same code whatever
the slicing, so the result does not depend on the number of threads.

With one regressor row (the paper's swarm and grid), the filters of a slice run in lock-step:
the state of filter ``w`` is ``X[:, :, w]``, ``P[:, :, w]`` with the filter index last and
contiguous, so every scalar operation of
:func:`~rplik.filters._kernels.step.step_r1` becomes a loop over the filters, which LLVM turns
into SIMD instructions (about 1.5x the throughput of one filter after the other at ``M = 4``,
``q = 3``: ``benchmarks/bench_estimators.py``, row "PSO bank"). This is the one place outside
:mod:`.step` that writes the update: a lane performs exactly the operations of ``step_r1`` in
the same order (numba's default floating-point model neither fuses nor reassociates), so each
filter's sums are the same bit for bit as one filter run alone by
:class:`~rplik.filters.RecursiveLeastSquares`; ``tests/filters/test_bank_lockstep.py`` holds
the two to that. Only the upper triangle of each ``P`` is stored, read by symmetry.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from rplik.filters._kernels.frame import start_state
from rplik.filters._kernels.step import effective_lambda, state_finite, step_rows

__all__ = ["rls_bank_sse_r1", "rls_bank_sse_rows"]

_JIT = {"cache": True, "error_model": "numpy", "nogil": True}


@njit(**_JIT)
def rls_bank_sse_r1(P0diag, lams, X0, Z2, H2, max_trace, k0, b0, b1, sse, dims):
    """Sums of squared one-step-ahead errors of filters ``b0 .. b1-1``, one regressor row.

    ``sse[b, c]`` (B, q) is the sum over samples ``k >= k0`` of the squared a-priori
    error of output ``c`` of the filter started from ``x0 = X0`` (M, q) and
    ``P0 = diag(P0diag[b])`` with forgetting factor ``lams[b]``, or ``inf`` on every channel
    when that filter's recursion produces a non-finite number. ``Z2`` (n, q), ``H2`` (n, M).
    ``dims`` as in :func:`~rplik.filters._kernels.run.rls_run_r1` (sizes fixed at compile time
    up to 16). The filters run side by side in lock-step (module docstring); the workspace
    (about ``(M² + 2 M q) (b1 - b0)`` doubles) is allocated once per call.
    """
    m_static, q_static = dims
    M = len(m_static) if len(m_static) > 0 else X0.shape[0]
    q = len(q_static) if len(q_static) > 0 else X0.shape[1]
    n = Z2.shape[0]
    W = b1 - b0
    if W <= 0:
        return
    X = np.empty((M, q, W))
    P = np.empty((M, M, W))
    G0 = np.empty((M, W))
    G1 = np.empty((M, W))
    E = np.empty((q, W))
    acc = np.empty(W)
    lam = np.empty(W)
    lam_k = np.empty(W)
    inv_lam = np.empty(W)
    s = np.empty(W)
    inv_s = np.empty(W)
    tot = np.empty((q, W))
    for w in range(W):
        b = b0 + w
        lam[w] = lams[b]
        for i in range(M):
            for c in range(q):
                X[i, c, w] = X0[i, c]
            for j in range(M):
                P[i, j, w] = 0.0
            P[i, i, w] = P0diag[b, i]
        for c in range(q):
            tot[c, w] = 0.0
    for k in range(n):
        if max_trace <= 0.0:
            for w in range(W):
                lam_k[w] = lam[w]
        else:
            for w in range(W):
                acc[w] = 0.0
            for i in range(M):
                for w in range(W):
                    acc[w] += P[i, i, w]
            for w in range(W):
                v = acc[w] / max_trace
                if v < lam[w]:
                    v = lam[w]
                if v > 1.0:
                    v = 1.0
                lam_k[w] = v
        for w in range(W):
            inv_lam[w] = 1.0 / lam_k[w]
            s[w] = lam_k[w]
        for i in range(M):
            for w in range(W):
                acc[w] = 0.0
            for j in range(M):  # P[i, j] from the upper triangle (P is symmetric)
                h = H2[k, j]
                lo, hi = (j, i) if j < i else (i, j)
                for w in range(W):
                    acc[w] += P[lo, hi, w] * h
            h = H2[k, i]
            for w in range(W):
                G0[i, w] = acc[w]
                G1[i, w] = acc[w] * inv_lam[w]
                s[w] += h * acc[w]
        for w in range(W):
            inv_s[w] = 1.0 / s[w]
        for c in range(q):
            z = Z2[k, c]
            for w in range(W):
                E[c, w] = z
            for j in range(M):
                h = H2[k, j]
                for w in range(W):
                    E[c, w] -= h * X[j, c, w]
        for i in range(M):
            for w in range(W):
                G0[i, w] *= inv_s[w]  # the gain K_i
            for c in range(q):
                for w in range(W):
                    X[i, c, w] += G0[i, w] * E[c, w]
            for j in range(i, M):
                for w in range(W):
                    v = P[i, j, w] * inv_lam[w] - G0[i, w] * G1[j, w]
                    P[i, j, w] = v
        if k >= k0:
            for c in range(q):
                for w in range(W):
                    tot[c, w] += E[c, w] * E[c, w]
    for w in range(W):
        ok = True
        for i in range(M):
            if not math.isfinite(P[i, i, w]):
                ok = False
            for c in range(q):
                if not math.isfinite(X[i, c, w]):
                    ok = False
        for c in range(q):
            t = tot[c, w]
            sse[b0 + w, c] = t if (ok and math.isfinite(t)) else np.inf


@njit(**_JIT)
def rls_bank_sse_rows(P0diag, lams, X0, Zs, Hs, max_trace, k0, b0, b1, sse, work):
    """:func:`rls_bank_sse_r1` for ``r > 1`` rows per sample: ``Zs`` (n, r, q), ``Hs`` (n, r, M),
    one filter after the other with :func:`~rplik.filters._kernels.step.step_rows`.

    Writes ``sse[b, a, c]`` (B, r, q). ``work`` is
    ``(Xa, Xb, Xp (M, q), Pa, Pb, Pp (M, M), K (M, r), Y (r, q), S, L (r, r), W (M, r), v (r,))``.
    """
    Xa, Xb, Xp, Pa, Pb, Pp, K, Y, S, L, W, v = work
    M = Pa.shape[0]
    n = Zs.shape[0]
    r = Hs.shape[1]
    q = X0.shape[1]
    for b in range(b0, b1):
        lam = lams[b]
        start_state(Xa, Pa, X0, P0diag[b], M, q)
        for a in range(r):
            for c in range(q):
                sse[b, a, c] = 0.0
        for k in range(n):
            lam_k = effective_lambda(Pa, lam, max_trace)
            step_rows(Xa, Pa, lam_k, Zs[k], Hs[k], Xb, Pb, Xp, Pp, K, Y, S, L, W, v, False, M, r)
            Xa, Xb = Xb, Xa
            Pa, Pb = Pb, Pa
            if k >= k0:
                for a in range(r):
                    for c in range(q):
                        sse[b, a, c] += Y[a, c] * Y[a, c]
        ok = state_finite(Xa, Pa)
        for a in range(r):
            for c in range(q):
                if not (ok and math.isfinite(sse[b, a, c])):
                    sse[b, a, c] = np.inf
