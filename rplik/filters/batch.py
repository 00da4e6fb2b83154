"""Batch (weighted, optionally regularised) least squares: Eq. 20-21 of the RLSPSO paper."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array
from rplik.exceptions import ParameterError
from rplik.filters.base import (
    FilterResult,
    Layout,
    covariance_from,
    innovation_log_likelihood,
    reset_protocol_attributes,
)

__all__ = ["BatchLeastSquares"]


class BatchLeastSquares:
    r"""Least squares over all samples seen so far, with the estimators' common protocol.

    Minimises ``Σ_k w_k ||z_k - H_k x||² + (x - x0)ᵀ P0⁻¹ (x - x0)`` (the prior term only when
    ``P0`` is given). :meth:`fit` is the paper's one-shot Eq. 21, ``x = Φ* y`` with an SVD-based
    pseudo-inverse; :meth:`update` and :meth:`batch_filter` keep the information matrix
    ``Λ = P0⁻¹ + Σ w HᵀH`` and give, after every sample, the least-squares answer of the data so
    far. With the same prior this is exactly :class:`RecursiveLeastSquares` at ``lam = 1``.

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

    def __init__(
        self,
        dim_x: int,
        dim_z: int = 1,
        *,
        P0: ArrayLike | None = None,
        x0: ArrayLike | None = None,
        shared_regressor: bool = False,
    ) -> None:
        self.dim_x = dim_x
        self.dim_z = dim_z
        self.P0 = P0
        self.x0 = x0
        self.shared_regressor = shared_regressor
        owner = type(self).__name__
        self._layout = Layout(dim_x, dim_z, shared_regressor, owner)
        M = self._layout.M
        self._P0 = None if P0 is None else covariance_from(P0, M, owner)
        if x0 is None:
            self._x0 = np.zeros((M, self._layout.q))
        else:
            self._x0 = self._layout.x_internal(x0, "x0").copy()
        self.reset()

    def reset(self) -> None:
        """Forget every sample; return to the prior."""
        lay = self._layout
        M, q = lay.M, lay.q
        if self._P0 is None:
            self._info = np.zeros((M, M))
            self._eta = np.zeros((M, q))
            X = np.zeros((M, q))
            P = np.full((M, M), np.nan)
        else:
            self._info = np.linalg.inv(self._P0)
            self._info = 0.5 * (self._info + self._info.T)
            self._eta = self._info @ self._x0
            X = self._x0.copy()
            P = self._P0.copy()
        reset_protocol_attributes(self, X, P)
        self.n_samples_ = 0

    def get_params(self) -> dict[str, Any]:
        """Return the constructor parameters, unchanged, by name."""
        return {
            "dim_x": self.dim_x,
            "dim_z": self.dim_z,
            "P0": self.P0,
            "x0": self.x0,
            "shared_regressor": self.shared_regressor,
        }

    def __repr__(self) -> str:
        p0 = self.P0 if self.P0 is None or np.ndim(self.P0) == 0 else "<array>"
        return (
            f"{type(self).__name__}(dim_x={self.dim_x}, dim_z={self.dim_z}, P0={p0}, "
            f"shared_regressor={self.shared_regressor})"
        )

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

    @staticmethod
    def _solve(
        info: NDArray[np.float64], eta: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Min-norm solution of ``info X = eta`` (stacked) and ``info⁻¹`` (NaN when singular)."""
        evals, evecs = np.linalg.eigh(info)
        top = np.max(np.abs(evals), axis=-1, keepdims=True)
        tol = info.shape[-1] * np.finfo(float).eps * top
        keep = evals > tol
        inv_e = np.where(keep, 1.0 / np.where(keep, evals, 1.0), 0.0)
        vt = np.swapaxes(evecs, -1, -2)
        X = evecs @ (inv_e[..., :, None] * (vt @ eta))
        P = evecs @ (inv_e[..., :, None] * vt)
        P = 0.5 * (P + np.swapaxes(P, -1, -2))
        full = np.all(keep, axis=-1)
        P = np.where(full[..., None, None], P, np.nan)
        return X, P

    # -- the protocol ---------------------------------------------------------------------------
    def predict(self) -> None:
        """No dynamics: ``x_prior = x`` and ``P_prior = P``."""
        self.x_prior = np.array(self.x, dtype=float, copy=True)
        self.P_prior = np.array(self.P, dtype=float, copy=True)

    def update(self, z: ArrayLike | None, H: ArrayLike | None = None, weight: float = 1.0) -> None:
        """Add one sample (weight ``weight`` > 0) and re-solve; ``z=None`` adds nothing.

        Raises
        ------
        ShapeError, NonFiniteError, ParameterError
            On a wrong shape, NaN/inf in ``z`` or ``H``, or a non-positive weight; the state
            is left unchanged.
        """
        lay = self._layout
        self.x_prior = np.array(self.x, dtype=float, copy=True)
        self.P_prior = np.array(self.P, dtype=float, copy=True)
        if z is None:
            self.z = np.full(lay.z_shape, np.nan)
            self.y = np.zeros(lay.z_shape)
            self.x_post, self.P_post = self.x_prior.copy(), self.P_prior.copy()
            return
        if H is None:
            if not self._has_H:
                raise ValueError(
                    f"{type(self).__name__}.update needs a regressor 'H' on the first call."
                )
            H = self.H
        Z = lay.zs_internal(lay.z_internal(z).reshape(1, lay.dim_z), "z")[0]
        Hm = lay.hs_internal(lay.h_internal(H)[None], 1, "H")[0]
        w = float(self._weights([weight], 1)[0])
        res = self._run(Z[None], Hm[None], np.array([w]), True)
        self._commit(res, Z, Hm)

    def batch_filter(
        self,
        zs: ArrayLike,
        Hs: ArrayLike,
        weights: ArrayLike | None = None,
        *,
        store_covariance: bool = False,
    ) -> FilterResult:
        """Least-squares answer after every sample of a sequence (the state advances).

        Parameters
        ----------
        zs, Hs : array_like
            As in :meth:`RecursiveLeastSquares.batch_filter`.
        weights : array_like (n,), optional
            Positive weight of each sample (inverse noise variance); default ones.
        store_covariance : bool, default False
            Keep ``P`` after every sample in the result (``n M²`` floats: 3.2 GB for
            ``n = 10⁶``, ``M = 20``); off by default, so ``result.P`` is None.

        Returns
        -------
        FilterResult
        """
        lay = self._layout
        Zs = lay.zs_internal(zs)
        n = Zs.shape[0]
        Hm = lay.hs_internal(Hs, n)
        w = self._weights(weights, n)
        res = self._run(Zs, Hm, w, store_covariance)
        self._commit(res, Zs[-1], Hm[-1])
        return res

    def fit(
        self, zs: ArrayLike, Hs: ArrayLike, weights: ArrayLike | None = None
    ) -> BatchLeastSquares:
        """Solve Eq. 21 in one shot over ``zs``, ``Hs`` (after :meth:`reset`).

        The stacked (weighted) regressor, with the prior's square-root rows appended when
        ``P0`` is given, is solved with an SVD pseudo-inverse (rank-deficient problems get the
        minimum-norm solution and a NaN ``P``).

        Returns
        -------
        BatchLeastSquares
            ``self``, with ``x`` and ``P`` set.
        """
        lay = self._layout
        Zs = lay.zs_internal(zs)
        n = Zs.shape[0]
        Hm = lay.hs_internal(Hs, n)
        w = self._weights(weights, n)
        self.reset()
        sw = np.sqrt(w)[:, None, None]
        A = (Hm * sw).reshape(n * lay.r, lay.M)
        B = (Zs * sw).reshape(n * lay.r, lay.q)
        if self._P0 is not None:
            C = np.linalg.cholesky(self._info)  # info = C Cᵀ
            A = np.vstack([A, C.T])
            B = np.vstack([B, C.T @ self._x0])
        U, s, Vt = np.linalg.svd(A, full_matrices=False)
        keep = s > max(A.shape) * np.finfo(float).eps * (s[0] if s.size else 0.0)
        inv_s = np.where(keep, 1.0 / np.where(keep, s, 1.0), 0.0)
        X = Vt.T @ (inv_s[:, None] * (U.T @ B))
        if np.all(keep) and keep.size == lay.M:
            P = Vt.T @ (inv_s[:, None] ** 2 * Vt)
            P = 0.5 * (P + P.T)
        else:
            P = np.full((lay.M, lay.M), np.nan)
        self._info = self._info + np.einsum("nri,nrj->ij", Hm * w[:, None, None], Hm)
        self._eta = self._eta + np.einsum("nri,nrc->ic", Hm * w[:, None, None], Zs)
        self.x = X.reshape(lay.x_shape)
        self.P = P
        self.x_post, self.P_post = self.x.copy(), P.copy()
        self.n_samples_ = n
        return self

    # -- implementation -------------------------------------------------------------------------
    def _run(
        self,
        Zs: NDArray[np.float64],
        Hm: NDArray[np.float64],
        w: NDArray[np.float64],
        store_covariance: bool,
    ) -> FilterResult:
        lay = self._layout
        r, q = lay.r, lay.q
        Hw = Hm * w[:, None, None]
        info = self._info + np.cumsum(np.einsum("nri,nrj->nij", Hw, Hm), axis=0)
        eta = self._eta + np.cumsum(np.einsum("nri,nrc->nic", Hw, Zs), axis=0)
        X, P = self._solve(info, eta)
        X0, P0 = self.x_prior.reshape(lay.M, q), self.P_prior
        Xp = np.concatenate([X0[None], X[:-1]])
        Pp = np.concatenate([P0[None], P[:-1]])
        Y = Zs - Hm @ Xp
        Ht = np.swapaxes(Hm, -1, -2)
        S = Hm @ Pp @ Ht + np.eye(r)[None] / w[:, None, None]
        K = P @ Ht * w[:, None, None]
        y_pub = lay.z_public(Y)
        return FilterResult(
            x=lay.x_public(X),
            x_start=lay.x_public(X0),
            P=P if store_covariance else None,
            K=K,
            y=y_pub,
            S=S,
            zs=lay.z_public(Zs),
            meta={
                "estimator": repr(self),
                "_P_last": P[-1],
                "_P_prev": Pp[-1],
                "_info": info[-1],
                "_eta": eta[-1],
            },
        )

    def _commit(self, res: FilterResult, Z: NDArray[np.float64], Hm: NDArray[np.float64]) -> None:
        lay = self._layout
        self._info = res.meta.pop("_info")
        self._eta = res.meta.pop("_eta")
        P = res.meta.pop("_P_last")
        self.P_prior = res.meta.pop("_P_prev").copy()
        self.x_prior = res.x_prior[-1].copy()
        self.x = res.x[-1].copy()
        self.P = P.copy()
        self.x_post, self.P_post = self.x.copy(), self.P.copy()
        self.K = res.K[-1].copy()
        self.S = res.S[-1].copy()
        self.y = res.y[-1].copy()
        self.z = lay.z_public(Z).copy()
        self.H = Hm.reshape(lay.h_shape).copy()
        self._has_H = True
        self.log_likelihood = float(innovation_log_likelihood(res.y[-1:], res.S[-1:])[0])
        self.n_samples_ += res.n_steps
