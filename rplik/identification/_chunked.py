"""Batch LS identification in ``O(p²)`` memory beyond the log: chunked orthogonal factors.

The stacked regressor ``W`` ``(n, r, p)`` of a long log does not fit in memory (``10⁷`` samples
of the RPP arm are 3.4 GB); it is built chunk by chunk of :data:`CHUNK_SAMPLES` samples, and the
used rows of each joint ``j``, with the efforts appended as a last column, are folded into the
triangular factor ``R_j`` ``(p + 1, p + 1)`` of a QR decomposition of ``[A_j | b_j]`` (never the
normal equations: the condition number stays that of ``A``). From the factors:

* the row weighting is free: the factor of the weighted rows ``[w_j A_j | w_j b_j]`` stacked over
  the joints is the QR factor of the stacked ``w_j R_j``;
* the leading ``p x p`` block ``R`` has the singular values of ``A`` (rank check, condition
  numbers, ``(AᵀA)⁻¹``), its column norms are those of ``A`` (the column-scaled condition
  number), and ``R x = Qᵀ b`` (its last column) gives the estimate;
* residuals are recomputed explicitly in a second pass over the chunks (Gautier's per-joint noise
  levels, then ``sigma²``), as the whole-log path computes them: the factor's corner element is
  the residual norm too, but with a cancellation error of ``eps ||b||`` on near-exact fits.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rplik._reduce import sum_of_squares, weighted_sum
from rplik.exceptions import ParameterError
from rplik.filters._srif import fold_rows
from rplik.identification._linear import LinearFit, factor_rank_check

__all__ = ["CHUNK_SAMPLES", "LogChunks", "chunks", "fit_ls_chunked"]

#: Samples per chunk: ``65 536 x 3 x 14`` regressor entries are 22 MB.
CHUNK_SAMPLES = 65_536


def chunks(n: int, size: int | None = None) -> Iterator[tuple[int, int]]:
    """``(lo, hi)`` bounds of consecutive chunks covering ``range(n)``."""
    step = int(size if size is not None else CHUNK_SAMPLES)
    for lo in range(0, n, step):
        yield lo, min(n, lo + step)


def _combine(Rj: NDArray[np.float64], w: NDArray[np.float64]) -> NDArray[np.float64]:
    """The factor of all joints' rows weighted by ``w``: QR of the stacked ``w_j R_j``."""
    return fold_rows(np.zeros(Rj.shape[1:]), (Rj * w[:, None, None]).reshape(-1, Rj.shape[2]))


@dataclass(frozen=True)
class LogChunks:
    """One log, passed over chunk by chunk (the regressor is rebuilt per chunk and pass).

    ``regressor(q, qd, qdd, start=lo)`` gives the stacked rows ``(c, r, p)`` of samples ``lo``
    to ``lo + c`` (``start`` only locates errors); ``q``, ``qd``, ``qdd``, ``tau`` are the motion
    and the measured efforts ``(n, r)``, ``mask`` ``(n, r)`` the rows to use.
    """

    regressor: Callable[..., NDArray[np.float64]]
    q: NDArray[np.float64]
    qd: NDArray[np.float64]
    qdd: NDArray[np.float64]
    tau: NDArray[np.float64]
    mask: NDArray[np.bool_]

    @property
    def r(self) -> int:
        """Number of joints (effort channels)."""
        return int(self.tau.shape[1])

    def rows(self) -> Iterator[tuple[int, NDArray[np.float64], NDArray[np.float64]]]:
        """``(j, A_j, b_j)``: the used rows of joint ``j`` in each chunk."""
        for lo, hi in chunks(self.tau.shape[0]):
            W = self.regressor(self.q[lo:hi], self.qd[lo:hi], self.qdd[lo:hi], start=lo)
            m, t = self.mask[lo:hi], self.tau[lo:hi]
            for j in range(self.r):
                yield j, W[m[:, j], j, :], t[m[:, j], j]

    def factors(self, p: int) -> tuple[NDArray[np.float64], ...]:
        """Per-joint factors ``(r, p+1, p+1)``, used rows, excited columns, ``||b_j||²``."""
        Rj = np.zeros((self.r, p + 1, p + 1))
        n_j = np.zeros(self.r, dtype=np.int64)
        excited = np.zeros((self.r, p), dtype=bool)
        tss = np.zeros(self.r)
        for j, A, b in self.rows():
            if A.shape[0] == 0:
                continue
            Rj[j] = fold_rows(Rj[j], np.column_stack([A, b]))
            n_j[j] += A.shape[0]
            excited[j] |= np.any(A != 0.0, axis=0)
            tss[j] += sum_of_squares(b)
        return Rj, n_j, excited, tss

    def residual_ss(self, beta: NDArray[np.float64]) -> NDArray[np.float64]:
        """``||b_j - A_j beta||²`` per joint ``(r,)``."""
        ss = np.zeros(self.r)
        for j, A, b in self.rows():
            res = b - A @ beta
            ss[j] += sum_of_squares(res)
        return ss


def _solve(R: NDArray[np.float64], d: NDArray[np.float64]) -> NDArray[np.float64]:
    u, s, vt = np.linalg.svd(R)
    return vt.T @ ((u.T @ d) / s)


def fit_ls_chunked(
    log: LogChunks, names: tuple[str, ...], *, weighting: str
) -> tuple[LinearFit, dict[str, Any]]:
    """Batch LS on the used rows, optionally Gautier-weighted per joint, in chunks.

    Parameters
    ----------
    log : LogChunks
        The log and the rows to use.
    names : tuple of str
        Parameter names (for messages).
    weighting : {"none", "joint"}
        Row weighting (see :func:`rplik.identification._common.joint_weights`).

    Returns
    -------
    LinearFit
        As :func:`rplik.identification._linear.fit_linear` with ``method="ls"``.
    dict
        The weighting settings (``noise_std`` and ``row_weights`` for ``"joint"``).
    """
    p = len(names)
    r = log.r
    Rj, n_j, excited, tss = log.factors(p)
    n_rows = int(n_j.sum())
    if n_rows <= p:
        raise ParameterError(
            f"Identification needs more used rows than the {p} parameters; the log gives "
            f"{n_rows} (after excluding low-velocity samples)."
        )
    dead = ~excited.any(axis=0)
    R0 = _combine(Rj, np.ones(r))
    factor_rank_check(R0[:p, :p], dead, names)
    extra: dict[str, Any] = {"weighting": weighting}
    w = np.ones(r)
    if weighting == "joint" and r > 1:
        beta0 = _solve(R0[:p, :p], R0[:p, p])
        p_j = excited.sum(axis=1)
        for j in range(r):
            if n_j[j] <= p_j[j]:
                raise ParameterError(
                    f"Joint {j + 1} has {n_j[j]} used rows for its {p_j[j]} parameters: too "
                    "few to estimate its noise level for weighting='joint'. Use "
                    "weighting='none'."
                )
        ss0 = log.residual_ss(beta0)
        sigma = np.empty(r)
        for j in range(r):
            rms = float(np.sqrt(tss[j] / n_j[j]))
            sigma[j] = max(float(np.sqrt(ss0[j] / (n_j[j] - p_j[j]))), 1e-9 * rms, 1e-300)
        w = sigma.max() / sigma
        extra["noise_std"] = sigma.tolist()
        extra["row_weights"] = w.tolist()
    R = _combine(Rj, w) if weighting == "joint" and r > 1 else R0
    cond, cond_scaled = factor_rank_check(R[:p, :p], dead, names)
    beta = _solve(R[:p, :p], R[:p, p])
    sigma2 = weighted_sum(w**2, log.residual_ss(beta)) / (n_rows - p)
    _, s, vt = np.linalg.svd(R[:p, :p])
    cov = sigma2 * (vt.T / s**2) @ vt
    cov = 0.5 * (cov + cov.T)
    fit = LinearFit(
        estimate=beta,
        std=np.sqrt(np.clip(np.diag(cov), 0.0, None)),
        covariance=cov,
        sigma2=sigma2,
        condition_number=cond,
        condition_number_scaled=cond_scaled,
        n_rows=n_rows,
        history=None,
        pso=None,
        settings={"method": "ls"},
    )
    return fit, extra
