"""Square-root recursive least squares: positive definite by construction, exact diffuse start."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from rplik.exceptions import ConvergenceError, ParameterError
from rplik.filters._forgetting import ForgettingLS
from rplik.filters._kernels import static_dims
from rplik.filters._params import HyperParameter
from rplik.filters._sqrt_kernels import sqrt_run
from rplik.filters.base import (
    FilterResult,
    Layout,
    covariance_from,
    history_arrays,
    reset_protocol_attributes,
)

__all__ = ["SquareRootRLS"]

OVERFLOW_MESSAGE = (
    "The covariance factor of {owner} overflowed at {where}: covariance wind-up (the "
    "regressors do not excite every direction and lam = {lam} inflates P by 1/lam per step, "
    "so P grows like lam**-k there whatever the numerics). Set 'max_trace' to bound trace(P), "
    "raise 'lam', or excite the system better. The state was left unchanged."
)


class SquareRootRLS(ForgettingLS):
    r"""Recursive least squares that propagates a square root of ``P``, never ``P`` itself.

    The same estimator as :class:`RecursiveLeastSquares` (forgetting factor ``lam``, unit
    measurement noise, optional ``max_trace`` anti-windup) computed from a factor ``L`` with
    ``P = C Cᵀ`` (Carlson's triangular update), so ``P`` is symmetric positive definite by
    construction at every ``lam`` and ``P0``, and an exact diffuse start ``P0="diffuse"``.

    Parameters
    ----------
    dim_x : int
        Number of parameters ``M``.
    dim_z : int, default 1
        Number of measured values per sample.
    lam : float, default 1.0
        Forgetting factor λ in (0, 1].
    P0 : float, array_like (M,) or (M, M), or "diffuse", default 1000.0
        Initial covariance in (units of x / units of z)², as in
        :class:`RecursiveLeastSquares`; ``"diffuse"`` means no prior at all: until the
        regressors seen so far have full column rank, ``x`` is the minimum-norm least-squares
        solution of the data so far and ``P``, ``K`` and ``S`` are NaN; from the first sample
        at which they do, ``x`` and ``P`` are exactly the (forgetting-weighted) least-squares
        estimate and covariance, as in statsmodels' ``RecursiveLS`` and R's
        ``lm.fit.recursive``. ``x0`` is not used then.
    x0 : array_like, optional
        Initial estimate (shape of ``x``; default zeros).
    shared_regressor : bool, default False
        Outputs share one regressor row; see :class:`RecursiveLeastSquares`.
    max_trace : float, optional
        Anti-windup bound on ``trace(P)`` (see :class:`RecursiveLeastSquares`); with a diffuse
        start it acts from the first sample with a finite ``P`` on.

    Attributes
    ----------
    x, P, x_prior, P_prior, x_post, P_post, K, y, S, z, H, log_likelihood, lam_k
        As in :class:`RecursiveLeastSquares` (``P`` is ``C Cᵀ``, NaN in the diffuse phase).
    enable_adaptation : bool
        When False, :meth:`update` returns the prediction and leaves ``x`` and ``P`` as they
        are (MATLAB's ``EnableAdaptation``). Default True.
    n_diffuse_ : int or None
        Number of samples it took the regressors to reach full rank with ``P0="diffuse"``
        (None before, and 0 with a finite ``P0``).

    Notes
    -----
    The update equations are in :mod:`rplik.filters._sqrt_kernels`. Use this class for a
    diffuse start and for a large ``P0`` at ``lam = 1``, where rounding in the explicit ``P``
    of :class:`RecursiveLeastSquares` costs accuracy (on R's reference case of
    ``docs/estimators.md`` its coefficient path is 0.27 off at ``P0 = 1e10``, this one 2.65e-5,
    the prior's own pull). It does not cure wind-up (``P`` growing like ``lam**-k`` in the
    directions the data do not excite): that is a property of the data, and without
    ``max_trace`` the estimate drifts there and the factor eventually overflows (a
    ``ConvergenceError`` then names wind-up); set ``max_trace`` with either class.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.filters import SquareRootRLS
    >>> Hs = np.column_stack([np.ones(6), np.arange(6.0)])
    >>> est = SquareRootRLS(dim_x=2, P0="diffuse")
    >>> res = est.batch_filter(Hs @ [1.0, 2.0], Hs)
    >>> est.n_diffuse_, np.round(est.x, 12)
    (2, array([1., 2.]))
    >>> bool(np.isnan(res.S[1, 0, 0])), float(np.round(res.S[2, 0, 0], 12))
    (True, 6.0)
    """

    # internal state kept out of __dict__: filterpy's Saver records every instance attribute
    __slots__ = (
        "_L",
        "_R",
        "_X",
        "__dict__",
        "__weakref__",
        "_adapt",
        "_applied",
        "_before",
        "_cfg",
        "_d",
        "_hyper",
        "_n_seen",
        "_phase",
        "_predicted",
        "_seen",
    )  # fmt: skip

    P0 = HyperParameter("Initial covariance as given by the user, or 'diffuse'.")

    # -- hyper-parameters (read-only; set_params re-validates, see rplik.filters._params) -----
    def _configure(self) -> None:
        """Validate the hyper-parameters; ``lam`` and ``max_trace`` apply from the next step."""
        self._cfg = self._validate(self._hyper)
        self._layout = self._cfg["layout"]

    def _validate(self, p: dict[str, Any]) -> dict[str, Any]:
        owner = type(self).__name__
        lay = Layout(p["dim_x"], p["dim_z"], p["shared_regressor"], owner)
        cfg: dict[str, Any] = {"layout": lay, "dims": static_dims(lay.M, lay.q)}
        cfg["lam"], cfg["max_trace"] = self._checked_gains(owner)
        P0 = p["P0"]
        if isinstance(P0, str):
            if P0 != "diffuse":
                raise ParameterError(
                    f"The 'P0' parameter of {owner} must be a positive number, a diagonal, an "
                    f"SPD matrix or 'diffuse'. Got {P0!r} instead."
                )
            cfg["P0"] = None
        else:
            cfg["P0"] = covariance_from(P0, lay.M, owner)
        if p["x0"] is None:
            cfg["x0"] = np.zeros((lay.M, lay.q))
        else:
            cfg["x0"] = lay.x_internal(p["x0"], "x0").copy()
        return cfg

    # -- state ----------------------------------------------------------------------------------
    def reset(self) -> None:
        """Return to ``x0`` and ``P0`` (or to no information at all with ``"diffuse"``)."""
        lay = self._layout
        M, q = lay.M, lay.q
        P0 = self._cfg["P0"]
        self._R = np.zeros((M, M))
        self._d = np.zeros((M, q))
        if P0 is None:
            self._phase = np.zeros(1, dtype=np.int64)
            self._L = np.zeros((M, M))
            X, P = np.zeros((M, q)), np.full((M, M), np.nan)
            self.n_diffuse_: int | None = None
        else:
            self._phase = np.ones(1, dtype=np.int64)
            self._L = _lower_factor(P0)
            X, P = self._cfg["x0"].copy(), P0.copy()
            self.n_diffuse_ = 0
        self._X = X
        self._n_seen = 0
        self._predicted = False
        self._before = ()
        reset_protocol_attributes(self, X.copy(), P)
        self.lam_k = self._cfg["lam"]
        self._seen = (self.x, self.P)

    def _sync(self) -> None:
        """Take ``x`` or ``P`` assigned by the user since the last step into the factor."""
        if self.x is self._seen[0] and self.P is self._seen[1]:
            return
        lay, owner = self._layout, type(self).__name__
        X = lay.x_internal(self.x, "x")
        P = np.asarray(self.P, dtype=float)
        if self.P is not self._seen[1] and not (self._phase[0] == 0 and np.isnan(P).all()):
            self._L = _lower_factor(covariance_from(P, lay.M, owner, "P"))
            self._phase[0] = 1
            self.n_diffuse_ = self.n_diffuse_ if self.n_diffuse_ is not None else self._n_seen
        if self._phase[0] == 0:
            self._d = self._R @ X  # the same information, centred on the new estimate
        self._X = X.copy()
        self._seen = (self.x, self.P)

    # -- the protocol ---------------------------------------------------------------------------
    def predict(self) -> None:
        """Apply the forgetting factor: ``x_prior = x`` and ``P_prior = P / λ_k`` (``R √λ``).

        ``predict(); update(z, H)`` is the same step as ``update(z, H)`` alone: an update
        right after ``predict`` does not forget again. ``x`` or ``P`` changed in between (e.g.
        process noise added to ``P``) are used as the prior.
        """
        if self._predicted:  # a second predict without an update: time passes twice
            self._predicted = False
        self._sync()
        if not self._adapt:  # paused: no forgetting either
            self.x_prior, self.P_prior = self.x.copy(), self.P.copy()
            return
        self._before = (self._phase.copy(), self._R.copy(), self._d.copy(), self._L.copy())
        self._before += (self._X.copy(),)
        self._step_time()
        self.x_prior, self.P_prior = self.x.copy(), self.P.copy()
        self._predicted = True

    def _step_time(self) -> None:
        lam, mt = self._cfg["lam"], self._cfg["max_trace"]
        if self._phase[0] == 0:
            self._R = self._R * np.sqrt(lam)
            self._d = self._d * np.sqrt(lam)
            self.lam_k = lam
        else:
            tr = float(np.sum(self._L**2))
            self.lam_k = lam if mt <= 0 else min(1.0, max(lam, tr / mt))
            if self.lam_k != 1.0:  # as the kernel scales it
                self._L = self._L * (1.0 / np.sqrt(self.lam_k))
        self._publish(self._X)

    def _publish(self, X: NDArray[np.float64]) -> None:
        lay = self._layout
        self._X = X
        self.x = X.reshape(lay.x_shape).copy()
        self.P = np.full((lay.M, lay.M), np.nan) if self._phase[0] == 0 else self._L.T @ self._L
        self._seen = (self.x, self.P)

    def _current_X(self) -> NDArray[np.float64]:
        self._sync()
        return self._X

    def _missing_step(self) -> None:
        """Time passes: the forgetting is applied (unless ``predict`` already did)."""
        self._sync()
        if self._predicted:  # the forgetting of this step is already applied
            self._predicted = False
            return
        self.x_prior, self.P_prior = self.x.copy(), self.P.copy()
        if self._adapt:
            self._step_time()

    def _update_step(self, Z: NDArray[np.float64], H: NDArray[np.float64]) -> NDArray[np.float64]:
        pred = (H @ self._current_X()).reshape(self._layout.z_shape)
        predicted, lam_k = self._predicted, self.lam_k
        self._run(Z[None], H[None], store_covariance=False, where="this update", pending=predicted)
        if predicted:
            self._predicted = False
            self.lam_k = lam_k
        return pred

    def _run_sequence(
        self, Zs: NDArray[np.float64], Hm: NDArray[np.float64], store_covariance: bool, *args: Any
    ) -> FilterResult:
        if self._predicted and self.x is self._seen[0] and self.P is self._seen[1]:
            # untouched since predict(): restart the pending step from the state before it
            self._phase, self._R, self._d, self._L, self._X = self._before
        self._predicted = False
        self._sync()
        return self._run(Zs, Hm, store_covariance=store_covariance, where=None)

    # -- implementation -------------------------------------------------------------------------
    def _run(
        self,
        Zs: NDArray[np.float64],
        Hm: NDArray[np.float64],
        *,
        store_covariance: bool,
        where: str | None,
        pending: bool = False,
    ) -> FilterResult:
        """Run the kernel on copies of the state; commit it and return the history."""
        lay, owner = self._layout, type(self).__name__
        M, r, q = lay.M, lay.r, lay.q
        n = Zs.shape[0]
        phase = self._phase.copy()
        R, d, L, X = self._R.copy(), self._d.copy(), self._L.copy(), self._X.copy()
        X_start = X.copy()
        xs, K, Y, S, lam_ks = history_arrays(n, (M, q), (M, r), (r, q), (r, r), ())
        Ps = np.empty((n if store_covariance else 0, M, M))
        status, k = sqrt_run(
            phase, R, d, L, X, 1.0 if pending else self._cfg["lam"],
            0.0 if pending else self._cfg["max_trace"],
            np.ascontiguousarray(Zs), np.ascontiguousarray(Hm), xs, K, Y, S, Ps, lam_ks,
            self._cfg["dims"],
        )  # fmt: skip
        if status:
            raise ConvergenceError(
                OVERFLOW_MESSAGE.format(
                    owner=owner, where=where or f"sample {k}", lam=self._cfg["lam"]
                )
            )
        if self._phase[0] == 0 and phase[0] == 1:
            first = int(np.flatnonzero(np.isfinite(K[:, 0, 0]))[0])
            self.n_diffuse_ = self._n_seen + first + 1
        self._phase, self._R, self._d, self._L = phase, R, d, L
        self._n_seen += n
        self.lam_k = float(lam_ks[-1])
        self._commit_last(xs, X_start, K, Y, S)
        self._publish(X)
        Kl = K[-1]
        # P_post = P_prior - K S Kᵀ, so the last prior follows without keeping it
        self.P_prior = self.P + Kl @ S[-1] @ Kl.T if np.isfinite(Kl).all() else self.P.copy()
        self.x_post, self.P_post = self.x, self.P
        # the last sample's log-likelihood only (the history's is derived when it is read)
        self.log_likelihood = self._last_log_likelihood()
        return self._history(
            xs, X_start, Ps if store_covariance else None, K, Y, S, Zs, lam_k=lam_ks
        )


def _lower_factor(P: NDArray[np.float64]) -> NDArray[np.float64]:
    """Lower-triangular ``T`` with ``P = TᵀT`` (the transpose of P's upper-lower factor).

    ``J P J = L Lᵀ`` (Cholesky, ``J`` the exchange matrix) gives ``P = C Cᵀ`` with the upper
    triangular ``C = J L J``; the kernel keeps ``T = Cᵀ``.
    """
    Lr = np.linalg.cholesky(P[::-1, ::-1])
    return np.ascontiguousarray(Lr[::-1, ::-1].T)
