"""Batch (weighted, optionally regularised) least squares: Eq. 20-21 of the RLSPSO paper."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array
from rplik.exceptions import ConvergenceError, NonFiniteError, ParameterError
from rplik.filters._estimator import Estimator
from rplik.filters._params import HyperParameter
from rplik.filters._srif import covariance as _covariance
from rplik.filters._srif import fold_rows, srif_run
from rplik.filters._srif import min_norm as _min_norm
from rplik.filters.base import (
    FilterResult,
    Layout,
    covariance_from,
    history_arrays,
    reset_protocol_attributes,
)

__all__ = ["BatchLeastSquares"]

#: Rows per chunk of :meth:`BatchLeastSquares.fit`'s QR accumulation (memory ~ chunk x M floats).
FIT_CHUNK_ROWS = 65536


class BatchLeastSquares(Estimator):
    r"""Least squares over all samples seen so far, with the estimators' common protocol.

    Minimises ``Σ_k w_k ||z_k - H_k x||² + (x - x0)ᵀ P0⁻¹ (x - x0)`` (the prior term only when
    ``P0`` is given). :meth:`fit` is the paper's one-shot Eq. 21: the rows are folded chunk by
    chunk into the triangular factor of a QR decomposition and solved with an SVD pseudo-inverse.
    :meth:`update` and :meth:`batch_filter` fold the samples one by one into the same factor by
    Givens rotations (a square-root information filter, :mod:`rplik.filters._srif`) and give,
    after every sample, the least-squares answer of the data so far. Both are orthogonal: the
    condition number of the regressor is not squared (as the normal equations
    ``Λ = P0⁻¹ + Σ w HᵀH`` would square it), and the memory is ``O(M²)`` beyond the inputs and
    the per-sample results (covariances per sample only with ``store_covariance=True``). With
    the same prior this is exactly :class:`RecursiveLeastSquares` at ``lam = 1``.

    Parameters
    ----------
    dim_x : int
        Number of parameters ``M``.
    dim_z : int, default 1
        Number of measured values per sample.
    P0 : float, array_like (M,) or (M, M), optional
        Prior covariance of ``x`` (units of x²); None (default) means no prior (plain LS).
    x0 : array_like, optional
        Prior mean (shape of ``x``, default zeros); used only with ``P0``.
    shared_regressor : bool, default False
        Outputs share one regressor row (``x`` is ``(M, dim_z)``); see
        :class:`RecursiveLeastSquares`.

    Attributes
    ----------
    x, P, x_prior, P_prior, x_post, P_post, K, y, S, z, H, log_likelihood
        As in :class:`RecursiveLeastSquares`. Without a prior, ``P`` is NaN until the
        regressors seen so far have full column rank (the covariance is unbounded before) and
        ``x`` is the minimum-norm solution meanwhile.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.filters import BatchLeastSquares
    >>> Hs = np.column_stack([np.linspace(0.0, 1.0, 11), np.ones(11)])
    >>> zs = 2.0 * Hs[:, 0] + 1.0
    >>> np.round(BatchLeastSquares(dim_x=2).fit(zs, Hs).x, 12)
    array([2., 1.])
    """

    P0 = HyperParameter("Prior covariance as given by the user (None: no prior).")
    x0 = HyperParameter("Prior mean as given by the user (None: zeros).")

    def __init__(
        self,
        dim_x: int,
        dim_z: int = 1,
        *,
        P0: ArrayLike | None = None,
        x0: ArrayLike | None = None,
        shared_regressor: bool = False,
    ) -> None:
        self._weight = 1.0
        super().__init__(dim_x=dim_x, dim_z=dim_z, P0=P0, x0=x0, shared_regressor=shared_regressor)

    def _configure(self) -> None:
        """Validate the hyper-parameters; only then set the layout and the prior."""
        owner = type(self).__name__
        layout = Layout(self.dim_x, self.dim_z, self.shared_regressor, owner)
        M = layout.M
        P0 = None if self.P0 is None else covariance_from(self.P0, M, owner)
        if self.x0 is None:
            x0 = np.zeros((M, layout.q))
        else:
            x0 = layout.x_internal(self.x0, "x0").copy()
        self._layout, self._P0, self._x0 = layout, P0, x0

    def reset(self) -> None:
        """Forget every sample; return to the prior."""
        lay = self._layout
        M, q = lay.M, lay.q
        if self._P0 is None:
            self._R = np.zeros((M, M))
            self._d = np.zeros((M, q))
            X = np.zeros((M, q))
            P = np.full((M, M), np.nan)
        else:
            info = np.linalg.inv(self._P0)
            info = 0.5 * (info + info.T)
            self._R = np.ascontiguousarray(np.linalg.cholesky(info).T)  # info = RᵀR
            self._d = self._R @ self._x0
            X = self._x0.copy()
            P = self._P0.copy()
        reset_protocol_attributes(self, X, P)
        self.n_samples_ = 0

    # -- helpers --------------------------------------------------------------------------------
    def _weights(self, weights: ArrayLike | None, n: int) -> NDArray[np.float64]:
        if weights is None:
            return np.ones(n)
        w = as_finite_array(weights, "weights", (n,), type(self).__name__)
        if np.any(w <= 0):
            raise ParameterError(
                f"The 'weights' argument of {type(self).__name__} must be positive. "
                f"Got {int(np.sum(w <= 0))} value(s) <= 0."
            )
        return w

    # -- the protocol ---------------------------------------------------------------------------
    def predict(self) -> None:
        """No dynamics: ``x_prior = x`` and ``P_prior = P``."""
        self.x_prior = np.array(self.x, dtype=float, copy=True)
        self.P_prior = np.array(self.P, dtype=float, copy=True)

    def update(
        self, z: ArrayLike | None, H: ArrayLike | None = None, weight: float = 1.0
    ) -> NDArray[np.float64] | None:
        """Add one sample (weight ``weight`` > 0) and re-solve; ``z=None`` adds nothing.

        Returns
        -------
        numpy.ndarray, shape (dim_z,), or None
            The prediction ``H x_prior`` made before this sample is used (None for a missing
            sample before any regressor); with :attr:`enable_adaptation` False the sample is
            not added.

        Raises
        ------
        ShapeError, NonFiniteError, ParameterError
            On a wrong shape, NaN/inf in ``z`` or ``H``, or a non-positive weight; the state
            (``x_prior`` and ``P_prior`` included) is left unchanged.
        """
        self._weight = 1.0 if z is None else float(self._weights([weight], 1)[0])
        return super().update(z, H)

    def _current_X(self) -> NDArray[np.float64]:
        lay = self._layout
        return np.asarray(self.x, dtype=float).reshape(lay.M, lay.q)

    def _update_step(self, Z: NDArray[np.float64], H: NDArray[np.float64]) -> NDArray[np.float64]:
        pred = (H @ self._current_X()).reshape(self._layout.z_shape)
        self._run_sequence(Z[None], H[None], False, np.array([self._weight]))
        return pred

    def batch_filter(
        self,
        zs: ArrayLike,
        Hs: ArrayLike,
        weights: ArrayLike | None = None,
        *,
        store_covariance: bool = False,
    ) -> FilterResult:
        """Least-squares answer after every sample of a sequence (the state advances).

        The samples are folded one by one into the triangular factor ``R`` of the (weighted)
        regressor by Givens rotations (a square-root information filter), so the memory is
        ``O(M²)`` beyond the inputs and the per-sample results, and the condition number is
        not squared as it is by the normal equations.

        Parameters
        ----------
        zs, Hs : array_like
            As in :meth:`RecursiveLeastSquares.batch_filter`.
        weights : array_like (n,), optional
            Positive weight of each sample (inverse noise variance); default ones.
        store_covariance : bool, default False
            As in :meth:`RecursiveLeastSquares.batch_filter`.

        Returns
        -------
        FilterResult
        """
        return self._filter_sequence(zs, Hs, store_covariance, weights=weights)

    def _sequence_args(self, n: int, **kw: Any) -> tuple[Any, ...]:
        return (self._weights(kw.get("weights"), n),)

    def fit(
        self, zs: ArrayLike, Hs: ArrayLike, weights: ArrayLike | None = None
    ) -> BatchLeastSquares:
        """Solve Eq. 21 in one shot over ``zs``, ``Hs`` (after :meth:`reset`).

        The (weighted) rows, after the prior's square-root rows when ``P0`` is given, are
        folded chunk by chunk into the triangular factor of a QR decomposition (``O(M²)``
        memory beyond the inputs), which is then solved with an SVD pseudo-inverse:
        rank-deficient problems get the minimum-norm solution and a NaN ``P``.

        Returns
        -------
        BatchLeastSquares
            ``self``, with ``x`` and ``P`` set.
        """
        lay = self._layout
        # finiteness is checked chunk by chunk below (a whole-array check costs O(n) memory)
        Zs = lay.zs_internal(zs, check_finite=False)
        n = Zs.shape[0]
        Hm = lay.hs_internal(Hs, n, check_finite=False)
        w = self._weights(weights, n)
        self.reset()
        M, q = lay.M, lay.q
        Rd = np.hstack([self._R, self._d])  # [R | d]: the factor of the augmented [A | b]
        step = max(1, FIT_CHUNK_ROWS // lay.r)
        for lo in range(0, n, step):
            sw = np.sqrt(w[lo : lo + step])[:, None, None]
            rows = np.concatenate([Hm[lo : lo + step] * sw, Zs[lo : lo + step] * sw], axis=2)
            if not np.isfinite(rows).all():
                lay.zs_internal(zs)  # raises the NonFiniteError naming the first bad value
                lay.hs_internal(Hs, n)
                raise NonFiniteError(
                    f"The weighted rows of {type(self).__name__}.fit overflow float64 from "
                    f"sample {lo} on (weights times values too large); nothing was fitted."
                )
            Rd = fold_rows(Rd, rows.reshape(-1, M + q))
        R, d = np.triu(Rd[:M, :M]), Rd[:M, M:]
        X, P = _min_norm(R, d, max(n * lay.r + (M if self._P0 is not None else 0), M))
        self._R, self._d = np.ascontiguousarray(R), np.ascontiguousarray(d)
        self.x = X.reshape(lay.x_shape)
        self.P = P
        self.x_post, self.P_post = self.x.copy(), P.copy()
        self.n_samples_ = n
        return self

    # -- implementation -------------------------------------------------------------------------
    def _run_sequence(
        self, Zs: NDArray[np.float64], Hm: NDArray[np.float64], store_covariance: bool, *args: Any
    ) -> FilterResult:
        (w,) = args
        lay = self._layout
        M, r, q = lay.M, lay.r, lay.q
        n = Zs.shape[0]
        R = np.ascontiguousarray(self._R, dtype=np.float64).copy()
        d = np.ascontiguousarray(self._d, dtype=np.float64).copy()
        X0 = self._current_X().copy()
        xs, K, Y, S = history_arrays(n, (M, q), (M, r), (r, q), (r, r))
        Ps = np.empty((n if store_covariance else 0, M, M))
        R_prev = np.empty((M, M))
        Zc = np.ascontiguousarray(Zs, dtype=np.float64)
        Hc = np.ascontiguousarray(Hm, dtype=np.float64)
        srif_run(R, d, X0.copy(), Zc, Hc, np.sqrt(w), xs, K, Y, S, Ps, R_prev)
        bad = ~np.isfinite(xs.reshape(n, -1)).all(axis=1)
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise ConvergenceError(
                f"The estimate of {type(self).__name__} is not finite at sample {k}: the "
                "regressor or measurement values overflow float64 (rescale them); the state "
                "was left unchanged."
            )
        self.P_prior = np.array(self.P, dtype=float, copy=True) if n == 1 else _covariance(R_prev)
        self._commit_last(xs, X0, K, Y, S)
        self._R, self._d = R, d
        self.x = lay.x_public(xs[-1]).copy()
        self.P = _covariance(R)
        self.x_post, self.P_post = self.x.copy(), self.P.copy()
        self.log_likelihood = self._last_log_likelihood()
        self.n_samples_ += n
        return self._history(xs, X0, Ps if store_covariance else None, K, Y, S, Zs)
