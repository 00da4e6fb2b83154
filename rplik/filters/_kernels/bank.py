"""A bank of independent RLS filters on the same data: the cost of a PSO swarm or a P0 grid.

The kernels release the GIL (``nogil=True``): :class:`~rplik.filters.search.PredictionCost`
runs slices of the bank in a pool of threads, and callers may run independent banks
(independent swarms) in their own threads. Each filter is computed by the same code whatever
the slicing, so the result does not depend on the number of threads.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from rplik.filters._kernels.frame import start_state
from rplik.filters._kernels.step import effective_lambda, state_finite, step_r1, step_rows

__all__ = ["rls_bank_sse_r1", "rls_bank_sse_rows"]

_JIT = {"cache": True, "error_model": "numpy", "nogil": True}


@njit(**_JIT)
def rls_bank_sse_r1(P0diag, lams, X0, Z2, H2, max_trace, k0, b0, b1, sse, work, dims):
    """Sums of squared one-step-ahead errors of filters ``b0 .. b1-1``, one regressor row.

    Filter ``b`` starts from ``x0 = X0`` (M, q) and ``P0 = diag(P0diag[b])`` with forgetting
    factor ``lams[b]``; all see the same data ``Z2`` (n, q), ``H2`` (n, M). Writes
    ``sse[b, c]`` (B, q): the sum over samples of the squared a-priori error
    ``(z_kc - h_kᵀ x_{k-1, c})²`` over the samples ``k >= k0`` (every filter runs from sample
    0; ``k0 > 0`` scores a hold-out tail), or ``inf`` on every channel when the filter's recursion
    produces a non-finite number. ``work`` is ``(X (M, q), P (M, M), G (2, M), e (1, q))``,
    private to this call. ``dims`` as in :func:`~rplik.filters._kernels.run.rls_run_r1`.
    """
    X, P, G, e = work
    m_static, q_static = dims
    M = len(m_static) if len(m_static) > 0 else P.shape[0]
    q = len(q_static) if len(q_static) > 0 else Z2.shape[1]
    n = Z2.shape[0]
    for b in range(b0, b1):
        lam = lams[b]
        start_state(X, P, X0, P0diag[b], M, q)
        for c in range(q):
            sse[b, c] = 0.0
        for k in range(n):
            lam_k = effective_lambda(P, lam, max_trace)
            step_r1(X, P, lam_k, Z2, H2, k, G, e, 0, M, q)
            if k >= k0:
                for c in range(q):
                    sse[b, c] += e[0, c] * e[0, c]
        ok = state_finite(X, P)
        for c in range(q):
            if not (ok and math.isfinite(sse[b, c])):
                sse[b, c] = np.inf


@njit(**_JIT)
def rls_bank_sse_rows(P0diag, lams, X0, Zs, Hs, max_trace, k0, b0, b1, sse, work):
    """:func:`rls_bank_sse_r1` for ``r > 1`` rows per sample: ``Zs`` (n, r, q), ``Hs`` (n, r, M).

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
