"""Recursive least squares with a forgetting factor (Eq. 22-25 of the RLSPSO paper)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik.exceptions import ConvergenceError
from rplik.filters import _kernels
from rplik.filters._forgetting import ForgettingLS
from rplik.filters.base import (
    FilterResult,
    Layout,
    check_finite_or_raise,
    covariance_failure_message,
    covariance_from,
    history_arrays,
    reset_protocol_attributes,
)

__all__ = ["RecursiveLeastSquares"]


class RecursiveLeastSquares(ForgettingLS):
    r"""Recursive least squares with exponential forgetting, in filterpy's vocabulary.

    Estimates ``x`` in ``z_k = H_k x + e_k`` one sample at a time. The update is Eq. 23-25 of
    the RLSPSO paper, written as a Kalman filter with ``F = I``, ``Q = 0`` and unit
    measurement noise, and computed so that ``P`` stays exactly symmetric (see Notes; symmetric is
    not positive definite under wind-up).

    Parameters
    ----------
    dim_x : int
        Number of parameters ``M`` (length of one regressor row).
    dim_z : int, default 1
        Number of measured values per sample.
    lam : float, default 1.0
        Forgetting factor λ in (0, 1]; 1 gives ordinary (growing-memory) least squares and
        ``1 / (1 - λ)`` samples is the effective memory otherwise.
    P0 : float, array_like (M,) or (M, M), default 1000.0
        Initial covariance, in (units of x / units of z)²: a scalar ``p`` (``p I``), a diagonal
        or a full symmetric positive definite matrix. Large means a weak prior.
    x0 : array_like, optional
        Initial estimate, shape of ``x`` (default zeros).
    shared_regressor : bool, default False
        True when the ``dim_z`` outputs share one regressor row ``H`` of shape ``(M,)`` and each
        output has its own parameter column: ``x`` is ``(M, dim_z)`` and one ``P`` serves all
        columns (the paper's three joints). False when each sample brings ``dim_z`` rows ``H``
        of shape ``(dim_z, M)`` for one parameter vector ``x`` of shape ``(M,)``.
    max_trace : float, optional
        Anti-windup bound on ``trace(P)``: while ``trace(P) / λ`` would exceed it, the step's
        forgetting factor is raised (up to 1) so that it does not. None (default) disables it.

    Attributes
    ----------
    x, P : numpy.ndarray
        Current estimate and covariance.
    x_prior, P_prior, x_post, P_post : numpy.ndarray
        Values before and after the last update.
    K, y, S, z : numpy.ndarray
        Gain ``(M, r)``, innovation ``(dim_z,)``, normalised innovation covariance ``(r, r)``
        and the last measurement (NaN when there was none).
    H : numpy.ndarray
        Last regressor (zeros before the first update).
    log_likelihood : float
        Log-likelihood of the last innovation under unit measurement noise.
    lam_k : float
        Forgetting factor actually applied at the last step (differs from ``lam`` only with
        ``max_trace``).

    Notes
    -----
    One step with regressor rows ``H`` (r, M)::

        P_prior = P / λ_k ;  S = H P_prior Hᵀ + I ;  K = P_prior Hᵀ S⁻¹
        y = z - H x ;  x ← x + K y ;  P ← P_prior - K S Kᵀ

    For ``r = 1`` this is Eq. 24 (``K = P h / (λ + hᵀ P h)``) and Eq. 25. Only the upper triangle
    of ``P`` is computed and mirrored, so ``P`` is exactly symmetric. Symmetry does not keep it
    positive definite under wind-up: in a direction the regressors never excite, ``P`` grows
    like λ⁻ᵏ (in this form and the textbook one alike) and becomes indefinite once its condition
    number passes 1/eps (sample 1,311 at λ = 0.98, M = 20, one excited direction, ``P0 = 1000 I``:
    ``python benchmarks/windup_pd.py``), then overflows when ``P0 λ⁻ᵏ`` passes the largest
    double (~35,000 steps). Bound it with ``max_trace``, or use directional forgetting
    (``"rls-df"``) or the square-root filter (``"rls-sqrt"``, positive definite by
    construction). ``predict()`` applies the forgetting (``P_prior``) and ``update``
    the measurement; ``update`` alone performs the whole step, so ``predict(); update(z, H)``
    and ``update(z, H)`` are the same step. ``update(None)`` (missing sample) keeps ``x`` and
    sets ``P`` to ``P_prior``: time passes, no information arrives.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.filters import RecursiveLeastSquares
    >>> rng = np.random.default_rng(0)
    >>> Hs = rng.normal(size=(200, 2))
    >>> zs = Hs @ np.array([1.5, -0.5])
    >>> rls = RecursiveLeastSquares(dim_x=2, P0=1e6)
    >>> res = rls.batch_filter(zs, Hs)
    >>> np.round(rls.x, 6)
    array([ 1.5, -0.5])
    """

    # The internal (M, q) view of the last x, the kernels' compile-time sizes and workspaces,
    # kept out of __dict__: filterpy's Saver records every instance attribute, and these are
    # not state (nor are the hyper-parameters and the adaptation switch).
    __slots__ = (
        "_G", "_L", "_Pa", "_W", "_Xa", "__dict__", "__weakref__", "_adapt", "_applied", "_dims",
        "_hyper",
        "_out", "_state_cache", "_v",
    )  # fmt: skip

    #: NaN or inf in the data reaches s, x or P at its own sample, so the kernel stops there;
    #: the full check runs only then, to say where (a pass over the data saved).
    _kernel_finds_nonfinite = True

    # -- set-up ---------------------------------------------------------------------------------
    def _retune(self) -> None:
        self._lam, self._max_trace = self._checked_gains(type(self).__name__)

    def _run_P0(self) -> ArrayLike:
        """The initial covariance the filter starts from (the user's ``P0`` here)."""
        return self.P0

    def _configure(self) -> None:
        owner = type(self).__name__
        layout = Layout(self.dim_x, self.dim_z, self.shared_regressor, owner)
        lam, max_trace = self._checked_gains(owner)
        M = layout.M
        P0 = covariance_from(self._run_P0(), M, owner)
        if self.x0 is None:
            x0 = np.zeros(layout.x_shape)
        else:
            x0 = layout.x_internal(self.x0, "x0").reshape(layout.x_shape).copy()
        # everything validated: only now is the object changed
        self._layout, self._lam, self._max_trace = layout, lam, max_trace
        self._P0, self._x0 = P0, x0
        r, q = layout.r, layout.q
        # workspaces of the kernels, allocated once: update() and batch_filter() allocate only
        # the arrays they hand out
        self._out = np.empty(2)
        if r == 1:
            self._G = np.empty((2, M))
            self._dims = _kernels.static_dims(M, q)
        else:
            self._L = np.empty((r, r))
            self._W = np.empty((M, r))
            self._v = np.empty(r)
        self._Xa = np.empty((M, q))
        self._Pa = np.empty((M, M))

    def reset(self) -> None:
        """Return to ``x0`` and ``P0`` and forget the last step's quantities."""
        lay = self._layout
        reset_protocol_attributes(self, self._x0.copy(), self._P0.copy())
        self.lam_k = self._lam
        self._predicted = False
        self._x_before = np.zeros((lay.M, lay.q))
        self._P_before = self.P.copy()
        self._state_cache: tuple[Any, Any, Any] = (None, None, None)  # (x, X (M, q), P)

    # -- state access ---------------------------------------------------------------------------
    def _state(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(X (M, q), P (M, M))`` from the public attributes, checked (fast when unchanged)."""
        x, P = self.x, self.P
        cached = self._state_cache
        if x is cached[0] and P is cached[2]:  # the arrays the last update() set
            return cached[1], P
        lay = self._layout
        # Set by the user (or reset): checked before use, so a NaN x or a P = -I is refused
        # here instead of surfacing as "wind-up" or a wrong estimate.
        X = lay.x_internal(x, "x")
        P = covariance_from(P, lay.M, type(self).__name__, "P")
        self._state_cache = (self.x, X, self.P)
        return X, P

    # -- the protocol ---------------------------------------------------------------------------
    def predict(self) -> None:
        """Apply the forgetting factor: ``x_prior = x``, ``P_prior = P / λ_k``."""
        X, P = self._state()
        lam_k = _kernels.effective_lambda(P, self._lam, self._max_trace) if self._adapt else 1.0
        self.lam_k = lam_k
        self._x_before, self._P_before = X.copy(), P.copy()
        self.x_prior = X.reshape(self._layout.x_shape).copy()
        self.P_prior = P * (1.0 / lam_k)  # as the kernels compute it
        self.x = self.x_prior.copy()
        self.P = self.P_prior.copy()
        self._state_cache = (self.x, self.x.reshape(self._layout.M, self._layout.q), self.P)
        self._predicted = True

    def _current_X(self) -> NDArray[np.float64]:
        return self._state()[0]

    def _missing_step(self) -> None:
        """Time passes, no information arrives: ``x`` kept, ``P`` becomes ``P_prior``."""
        self._state()  # a NaN x or a P = -I set by the user is refused here
        if self._adapt and not self._predicted:
            self.predict()
        self._predicted = False

    def _update_step(self, Z: NDArray[np.float64], H: NDArray[np.float64]) -> NDArray[np.float64]:
        lay = self._layout
        X, P = self._state()
        M, r, q = lay.M, lay.r, lay.q
        if self._predicted:
            if np.array_equal(P, self.P_prior) and np.array_equal(X.ravel(), self.x_prior.ravel()):
                # untouched since predict(): run the fused step from the state before it, so
                # predict(); update() is bit-identical to update() and to batch_filter
                X, P = self._x_before, self._P_before
                lam, max_trace = self.lam_k, 0.0
            else:  # the user changed x or P after predict() (e.g. added process noise)
                lam, max_trace = 1.0, 0.0
        else:
            lam, max_trace = self._lam, self._max_trace
        empty = np.empty
        Xn, Pn, Xp, Pp = empty((M, q)), empty((M, M)), empty((M, q)), empty((M, M))
        K, Y, S, Zp = empty((M, r)), empty((r, q)), empty((r, r)), empty((r, q))
        if r == 1:
            status = _kernels.rls_step_r1(
                X, P, lam, max_trace, Z, H, Xn, Pn, Xp, Pp, K, Y, S, Zp, self._G, self._out
            )
        else:
            status = _kernels.rls_step_rows(
                X, P, lam, max_trace, Z, H, Xn, Pn, Xp, Pp, K, Y, S, Zp,
                self._L, self._W, self._v, self._out,
            )  # fmt: skip
        if status:
            check_finite_or_raise(status, type(self).__name__, self._lam)
        if self._predicted:
            self._predicted = False
        else:
            self.lam_k = self._out[1]
            self.x_prior = Xp.reshape(lay.x_shape)
            self.P_prior = Pp
        self.x = x = Xn.reshape(lay.x_shape)
        self.P = Pn
        self._state_cache = (x, Xn, Pn)
        # x_post/P_post are the same (never mutated in place) arrays as x/P, as the next
        # update allocates new ones; filterpy copies here, which is what costs it time.
        self.x_post = x
        self.P_post = Pn
        self.K = K
        self.S = S
        self.y = Y.reshape(lay.z_shape)
        self.log_likelihood = self._out[0]
        return Zp.reshape(lay.z_shape)  # H x_prior, computed by the kernel

    def _pause_state(self) -> None:
        """A pending ``predict()`` changes nothing while paused: back to the state before it."""
        lay = self._layout
        X, P = self._state()
        if self._predicted:
            X, P = self._x_before, self._P_before
            self.x = X.reshape(lay.x_shape).copy()
            self.P = P.copy()
            self._state_cache = (self.x, X, self.P)
        self._predicted = False
        self.lam_k = 1.0

    def _run_sequence(
        self, Zs: NDArray[np.float64], Hm: NDArray[np.float64], store_covariance: bool, *args: Any
    ) -> FilterResult:
        lay = self._layout
        n = Zs.shape[0]
        X, P = self._state()
        if self._predicted:  # restart the pending step from the state before predict()
            X, P = self._x_before, self._P_before
        X = np.ascontiguousarray(X, dtype=float).copy()
        P = np.ascontiguousarray(P, dtype=float).copy()
        X_start = X.copy()
        M, r, q = lay.M, lay.r, lay.q
        xs, Ks, Ys, Ss = history_arrays(n, (M, q), (M, r), (r, q), (r, r))
        Ps = np.empty((n if store_covariance else 0, M, M))
        Pp_last = np.empty((M, M))
        last = np.empty(2)  # lam_k and log-likelihood of the last sample
        if r == 1:  # the hot path, compiled per M
            failed = _kernels.rls_run_r1(
                X, P, self._lam, self._max_trace, Zs.reshape(n, q), Hm.reshape(n, M),
                xs, Ps, Ks, Ys.reshape(n, q), Ss, Pp_last, last,
                self._Xa, self._Pa, self._G, self._dims,
            )  # fmt: skip
        else:
            work = (self._Xa, np.empty((M, q)), np.empty((M, q)), self._Pa, np.empty((M, M)))
            work += (Pp_last, self._L, self._W, self._v)
            failed = _kernels.rls_run_rows(
                X, P, self._lam, self._max_trace, Zs, Hm, xs, Ps, Ks, Ys, Ss, Pp_last, last,
                work, _kernels.static_dims(M, r),
            )  # fmt: skip
        if failed >= 0:
            raise ConvergenceError(
                covariance_failure_message(type(self).__name__, f"sample {failed}", self._lam)
            )
        self._predicted = False
        self.lam_k = float(last[0])
        self._commit_last(xs, X_start, Ks, Ys, Ss)
        self.P_prior = Pp_last
        self.x = X.reshape(lay.x_shape)
        self.P = P
        self._state_cache = (self.x, X, P)
        self.x_post = self.x.copy()
        self.P_post = P.copy()
        self.log_likelihood = float(last[1])
        return self._history(xs, X_start, Ps if store_covariance else None, Ks, Ys, Ss, Zs)
