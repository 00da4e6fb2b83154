"""Compiled kernels of the recursive least-squares update, split by job.

- :mod:`.step`: one step, ``step_r1`` (one regressor row) and ``step_rows`` (``r > 1`` rows):
  the only implementations of the update, inlined into every kernel below.
- :mod:`.run`: the checked single step of ``update`` and the run of ``batch_filter``.
- :mod:`.bank`: a bank of filters on the same data (the PSO swarm, the P0 grid).

One general form covers every shape rplik supports: at each sample ``k`` the measurement is
``Z_k = H_k X + noise`` with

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

Every kernel is compiled with ``nogil=True`` and ``cache=True``; none allocates.
"""

from rplik.filters._kernels.bank import rls_bank_sse_r1, rls_bank_sse_rows
from rplik.filters._kernels.run import (
    MAX_STATIC_DIM,
    rls_run_r1,
    rls_run_rows,
    rls_step_r1,
    rls_step_rows,
    static_dim,
    static_dims,
)
from rplik.filters._kernels.step import (
    STATUS_NONFINITE_H,
    STATUS_NONFINITE_STATE,
    STATUS_NONFINITE_Z,
    STATUS_OK,
    effective_lambda,
    step_r1,
    step_rows,
)

__all__ = [
    "MAX_STATIC_DIM",
    "STATUS_NONFINITE_H",
    "STATUS_NONFINITE_STATE",
    "STATUS_NONFINITE_Z",
    "STATUS_OK",
    "effective_lambda",
    "rls_bank_sse_r1",
    "rls_bank_sse_rows",
    "rls_run_r1",
    "rls_run_rows",
    "rls_step_r1",
    "rls_step_rows",
    "static_dim",
    "static_dims",
    "step_r1",
    "step_rows",
]
