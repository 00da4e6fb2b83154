"""The paper's cost J = 1 - mean(R²) of RLS one-step-ahead predictions, for banks of filters.

Used by :class:`rplik.filters.PSOTunedRLS` (one bank per swarm evaluation) and by the paper's
RLS baseline, :func:`search_scalar_p0` (one bank for the whole grid).
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array, check_in_interval, check_int, check_positive
from rplik.exceptions import ParameterError, ShapeError
from rplik.filters import _kernels
from rplik.filters.base import Layout

__all__ = ["PAPER_P0_GRID", "PredictionCost", "ScalarP0Search", "search_scalar_p0"]

#: Default grid of :func:`search_scalar_p0`: 0.999, 1.999, ..., 49.999. The paper reports
#: P0 = 4.999 I (noise-free) and 8.999 I (noisy) without giving its grid; both lie on this one,
#: which also spans the PSO bounds [0.01, 50]. This is an inference, not a documented setting.
PAPER_P0_GRID = np.arange(1.0, 51.0) - 0.001


def usable_cpus() -> int:
    """Number of CPUs this process may run on (its affinity mask where the OS has one)."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)


class PredictionCost:
    """``J = 1 - mean_j R²_j`` of the a-priori predictions of RLS filters over fixed data.

    Parameters
    ----------
    zs, Hs : array_like
        Data in the estimators' shapes (see :mod:`rplik.filters.base`).
    dim_x, dim_z : int
        Sizes of the problem.
    shared_regressor : bool
        Outputs share one regressor row.
    x0 : array_like, optional
        Initial estimate of every filter (default zeros).
    max_trace : float, optional
        Anti-windup bound passed to the filters.
    owner : str
        Name used in error messages.
    threads : int, optional
        Threads that evaluate slices of a bank in parallel (the kernels release the GIL);
        default: the CPUs this process may use. Every filter is computed by the same code
        whatever the slicing, so the costs do not depend on it.
    score_from : int, default 0
        First sample whose prediction counts: every filter runs from sample 0, and ``SSE`` and
        ``SST`` are taken over samples ``score_from, ..., n-1`` only. A hold-out tail scored
        this way charges a prior for the bias it still leaves in the estimate there, not for
        the start-up transient (see :class:`~rplik.filters.PSOTunedRLS`'s ``holdout``).

    Notes
    -----
    ``R²_j = 1 - Σ_k (z_kj - ẑ_kj)² / Σ_k (z_kj - mean_j)²`` (Eq. 29) with ``ẑ_k = H_k x_{k-1}``
    the one-step-ahead prediction, so ``J = mean_j SSE_j / SST_j`` (Eq. 28). A filter whose
    recursion overflows costs ``inf``.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> Hs = rng.normal(size=(100, 2))
    >>> zs = Hs @ np.array([1.0, -1.0])
    >>> cost = PredictionCost(zs, Hs, dim_x=2, dim_z=1, shared_regressor=False)
    >>> J = cost(np.array([[0.1, 0.1], [1e3, 1e3]]), 1.0)  # two filters: P0 = diag(row)
    >>> J.shape, bool(J[1] < J[0])  # the weaker prior predicts better early on
    ((2,), True)
    """

    def __init__(
        self,
        zs: ArrayLike,
        Hs: ArrayLike,
        dim_x: int,
        dim_z: int,
        shared_regressor: bool,
        x0: ArrayLike | None = None,
        max_trace: float | None = None,
        owner: str = "PredictionCost",
        *,
        threads: int | None = None,
        score_from: int = 0,
    ) -> None:
        self.layout = lay = Layout(dim_x, dim_z, shared_regressor, owner)
        self.Zs = lay.zs_internal(zs)
        n = self.Zs.shape[0]
        self.Hs = lay.hs_internal(Hs, n)
        k0 = check_int(score_from, "score_from", owner, minimum=0)
        if k0 > n - 2:
            raise ParameterError(
                f"The 'score_from' parameter of {owner} must leave at least 2 of the {n} "
                f"samples to score. Got {k0} instead."
            )
        self.score_from = k0
        self.X0 = np.zeros((lay.M, lay.q)) if x0 is None else lay.x_internal(x0, "x0").copy()
        self.max_trace = 0.0 if max_trace is None else check_positive(max_trace, "max_trace", owner)
        flat = lay.z_public(self.Zs)[k0:]
        sst = np.sum((flat - flat.mean(axis=0)) ** 2, axis=0)
        if np.any(sst <= 0):
            j = int(np.flatnonzero(sst <= 0)[0])
            raise ParameterError(
                f"Output {j} of 'zs' is constant, so its R² (Eq. 29) is undefined; {owner} "
                "cannot score predictions of it."
            )
        self.sst = sst
        self.n_evaluations = 0
        self._dims = _kernels.static_dims(lay.M, lay.q)
        self.threads = usable_cpus() if threads is None else check_int(threads, "threads", owner)

    def sse(self, P0diag: ArrayLike, lams: ArrayLike) -> NDArray[np.float64]:
        """Per-filter, per-output sums of squared a-priori errors, shape ``(B, dim_z)``."""
        P = np.ascontiguousarray(np.atleast_2d(np.asarray(P0diag, dtype=float)))
        lam = np.ascontiguousarray(np.broadcast_to(np.asarray(lams, dtype=float), P.shape[:1]))
        B = P.shape[0]
        self.n_evaluations += B
        # a swarm held by its bounds puts many particles on the same corner: run each distinct
        # (P0, λ) once (every filter is computed alone, so the costs are the same bit for bit)
        _, first, inverse = np.unique(
            np.column_stack([P, lam]), axis=0, return_index=True, return_inverse=True
        )
        if first.size < B:
            out = self._bank(np.ascontiguousarray(P[first]), np.ascontiguousarray(lam[first]))
            return out[inverse.ravel()]
        return self._bank(P, lam)

    def _bank(self, P: NDArray[np.float64], lam: NDArray[np.float64]) -> NDArray[np.float64]:
        """:meth:`sse` of distinct filters, computed by the kernels on the thread pool."""
        B = P.shape[0]
        lay = self.layout
        M, r, q = lay.M, lay.r, lay.q
        k0 = self.score_from
        out = np.empty((B, r, q))
        if r == 1:
            Z2, H2, flat = self.Zs.reshape(-1, q), self.Hs.reshape(-1, M), out.reshape(B, q)

            def run(b0: int, b1: int) -> None:
                _kernels.rls_bank_sse_r1(
                    P, lam, self.X0, Z2, H2, self.max_trace, k0, b0, b1, flat, self._dims
                )
        else:

            def run(b0: int, b1: int) -> None:
                mq, mm, rr = (M, q), (M, M), (r, r)
                work = tuple(np.empty(s) for s in (mq, mq, mq, mm, mm, mm, (M, r), (r, q), rr, rr))
                work += (np.empty((M, r)), np.empty(r))
                _kernels.rls_bank_sse_rows(
                    P, lam, self.X0, self.Zs, self.Hs, self.max_trace, k0, b0, b1, out, work
                )

        n_threads = min(self.threads, B)
        if n_threads <= 1:
            run(0, B)
        else:  # contiguous slices: every filter costs the same (same data)
            edges = np.linspace(0, B, n_threads + 1).round().astype(int)
            with ThreadPoolExecutor(n_threads) as pool:
                list(pool.map(run, edges[:-1].tolist(), edges[1:].tolist()))
        return out.reshape(B, lay.dim_z)

    def r2(self, P0diag: ArrayLike, lams: ArrayLike) -> NDArray[np.float64]:
        """R² per filter and output (Eq. 29), shape ``(B, dim_z)``."""
        return 1.0 - self.sse(P0diag, lams) / self.sst

    def __call__(self, P0diag: ArrayLike, lams: ArrayLike) -> NDArray[np.float64]:
        """``J`` per filter, shape ``(B,)``."""
        return np.mean(self.sse(P0diag, lams) / self.sst, axis=1)


@dataclass(frozen=True)
class ScalarP0Search:
    """Result of :func:`search_scalar_p0`.

    Attributes
    ----------
    best_p0 : float
        Grid value with the lowest cost (the first one on ties).
    best_cost : float
        Its cost J (dimensionless).
    grid : numpy.ndarray
        Values tried, shape ``(G,)``.
    costs : numpy.ndarray
        Cost of each, shape ``(G,)``.
    r2 : numpy.ndarray
        R² per grid value and output, shape ``(G, dim_z)``.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> Hs = rng.normal(size=(100, 2))
    >>> res = search_scalar_p0(Hs @ np.array([1.0, -1.0]), Hs, grid=[0.1, 1.0, 10.0])
    >>> res.grid.tolist(), res.costs.shape, res.r2.shape
    ([0.1, 1.0, 10.0], (3,), (3, 1))
    >>> bool(res.best_p0 == res.grid[np.argmin(res.costs)])
    True
    """

    best_p0: float
    best_cost: float
    grid: NDArray[np.float64]
    costs: NDArray[np.float64]
    r2: NDArray[np.float64]


def search_scalar_p0(
    zs: ArrayLike,
    Hs: ArrayLike,
    grid: ArrayLike | None = None,
    *,
    lam: float = 1.0,
    x0: ArrayLike | None = None,
    shared_regressor: bool = False,
    max_trace: float | None = None,
) -> ScalarP0Search:
    """Exhaustive search of a scalar initial covariance ``P0 = p I`` (the paper's RLS baseline).

    Every grid value runs as one RLS filter of a compiled bank over the data; the cost is
    ``J = 1 - mean(R²)`` of the one-step-ahead predictions (Eq. 28-29).

    Parameters
    ----------
    zs : array_like
        Measurements ``(n, dim_z)`` (``(n,)`` for one output), in the outputs' units.
    Hs : array_like
        Regressors ``(n, M)`` (one output, or outputs sharing the row) or ``(n, dim_z, M)``.
    grid : array_like, optional
        Positive values of ``p`` to try (units of x² per unit z²); default
        :data:`PAPER_P0_GRID`.
    lam : float, default 1.0
        Forgetting factor in (0, 1].
    x0 : array_like, optional
        Initial estimate (default zeros).
    shared_regressor : bool, default False
        Outputs share one regressor row.
    max_trace : float, optional
        Anti-windup bound on trace(P).

    Returns
    -------
    ScalarP0Search

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.filters import search_scalar_p0
    >>> rng = np.random.default_rng(1)
    >>> Hs = rng.normal(size=(500, 2))
    >>> zs = Hs @ np.array([2.0, -1.0]) + 0.1 * rng.normal(size=500)
    >>> res = search_scalar_p0(zs, Hs, grid=[0.01, 1.0, 100.0])
    >>> float(res.best_p0)
    100.0
    """
    owner = "search_scalar_p0"
    lam = check_in_interval(lam, "lam", 0.0, 1.0, owner, closed="right")
    g = PAPER_P0_GRID if grid is None else as_finite_array(grid, "grid", (None,), owner)
    if g.size == 0:
        raise ShapeError("The 'grid' argument of search_scalar_p0 is empty.")
    if np.any(g <= 0):
        raise ParameterError(
            f"The 'grid' argument of search_scalar_p0 must hold positive values. Got {g.min()!r}."
        )
    zarr = np.asarray(zs, dtype=float)
    harr = np.asarray(Hs, dtype=float)
    if harr.ndim < 2:
        raise ShapeError(
            f"The 'Hs' argument of {owner} must be 2-D or 3-D. Got shape {harr.shape}."
        )
    dim_z = 1 if zarr.ndim == 1 else zarr.shape[-1]
    cost = PredictionCost(zarr, harr, harr.shape[-1], dim_z, shared_regressor, x0, max_trace, owner)
    M = cost.layout.M
    sse = cost.sse(np.repeat(g[:, None], M, axis=1), np.full(g.size, lam))
    costs = np.mean(sse / cost.sst, axis=1)
    best = int(np.argmin(costs))
    return ScalarP0Search(
        best_p0=float(g[best]),
        best_cost=float(costs[best]),
        grid=g.copy(),
        costs=costs,
        r2=1.0 - sse / cost.sst,
    )
