"""Recursive least squares with a forgetting factor (Eq. 22-25 of the RLSPSO paper)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import check_in_interval, check_positive
from rplik.exceptions import ConvergenceError, ParameterError
from rplik.filters import _kernels
from rplik.filters._params import HyperParameter, HyperParameters
from rplik.filters._pause import Pausable, missing_sample_prediction, paused_run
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


class RecursiveLeastSquares(Pausable, HyperParameters):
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
        "_G", "_L", "_Pa", "_W", "_Xa", "__dict__", "__weakref__", "_adapt", "_dims", "_hyper",
        "_out", "_state_cache", "_v",
    )  # fmt: skip

    dim_x = HyperParameter("Number of parameters M.")
    dim_z = HyperParameter("Number of measured values per sample.")
    lam = HyperParameter("Forgetting factor in (0, 1] as given by the user.")
    P0 = HyperParameter("Initial covariance as given by the user.")
    x0 = HyperParameter("Initial estimate as given by the user (None: zeros).")
    shared_regressor = HyperParameter("Whether the outputs share one regressor row.")
    max_trace = HyperParameter("Anti-windup bound on trace(P) (None: off).")

    #: Hyper-parameters whose change resets the filter (the state belongs to the old prior or
    #: layout); the others (``lam``, ``max_trace``) apply from the next step on.
    _RESETTING = frozenset({"dim_x", "dim_z", "shared_regressor", "P0", "x0"})
    #: Hyper-parameters that only retune the running filter.
    _GAINS = frozenset({"lam", "max_trace"})

    def __init__(
        self,
        dim_x: int,
        dim_z: int = 1,
        *,
        lam: float = 1.0,
        P0: ArrayLike = 1000.0,
        x0: ArrayLike | None = None,
        shared_regressor: bool = False,
        max_trace: float | None = None,
    ) -> None:
        self._adapt = True
        self._init_params(
            dim_x=dim_x,
            dim_z=dim_z,
            lam=lam,
            P0=P0,
            x0=x0,
            shared_regressor=shared_regressor,
            max_trace=max_trace,
        )

    # -- set-up ---------------------------------------------------------------------------------
    def _apply_params(self, changed: frozenset[str]) -> None:
        """Validate the hyper-parameters, rebuild the derived state, reset when needed."""
        if changed <= self._GAINS and hasattr(self, "_layout"):
            # a running loop retuned (a forgetting profile changes lam every sample): only the
            # two gains are checked and replaced, not the layout, the prior or the workspaces
            self._lam, self._max_trace = self._checked_gains(type(self).__name__)
            return
        self._configure()
        if changed & self._RESETTING or not hasattr(self, "x"):
            self.reset()

    def _restore_params(self, changed: frozenset[str]) -> None:
        self._configure()  # the refused change never reached the state: no reset

    def _run_lam(self) -> float:
        """The forgetting factor the filter runs with (the user's ``lam`` here)."""
        return self.lam

    def _run_P0(self) -> ArrayLike:
        """The initial covariance the filter starts from (the user's ``P0`` here)."""
        return self.P0

    def _checked_gains(self, owner: str) -> tuple[float, float]:
        """``(lam, max_trace)`` validated (``max_trace`` 0 when off)."""
        lam_in = self._run_lam()
        if isinstance(lam_in, (str, bytes)):  # float("0.9") would accept it silently
            raise ParameterError(
                f"The 'lam' parameter of {owner} must be a float in (0, 1]. Got {lam_in!r} instead."
            )
        lam = check_in_interval(lam_in, "lam", 0.0, 1.0, owner, closed="right")
        max_trace = (
            0.0 if self.max_trace is None else check_positive(self.max_trace, "max_trace", owner)
        )
        return lam, max_trace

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

    def __repr__(self) -> str:
        p0 = self.P0 if np.ndim(self.P0) == 0 else f"<array {np.shape(self.P0)}>"
        return (
            f"{type(self).__name__}(dim_x={self.dim_x}, dim_z={self.dim_z}, lam={self.lam}, "
            f"P0={p0}, shared_regressor={self.shared_regressor}, max_trace={self.max_trace})"
        )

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

    def update(self, z: ArrayLike | None, H: ArrayLike | None = None) -> NDArray[np.float64] | None:
        """Incorporate one sample ``z = H x + e``; return the prediction made before it.

        Parameters
        ----------
        z : array_like or None
            Measurement, shape ``(dim_z,)`` (a scalar for one output), in the output's units.
            None marks a missing sample: ``x`` is kept and ``P`` becomes ``P_prior``.
        H : array_like, optional
            Regressor of this sample: ``(M,)`` with a shared row or one output, ``(dim_z, M)``
            with several rows. Defaults to the last one given.

        Returns
        -------
        numpy.ndarray, shape (dim_z,), or None
            The one-step-ahead prediction ``H x_prior`` (before this sample is used), in the
            output's units; None for a missing sample before any regressor was given.
            With :attr:`enable_adaptation` False, ``x`` and ``P`` stay as they are and only
            this prediction (and the innovation ``y``) is computed.

        Raises
        ------
        ShapeError
            If ``z`` or ``H`` has the wrong shape.
        NonFiniteError
            If ``z`` or ``H`` holds NaN or infinity (the state is left unchanged).
        """
        lay = self._layout
        if z is None:
            pred = missing_sample_prediction(self, H, self._state()[0])
            if self._adapt and not self._predicted:
                self.predict()
            self._predicted = False
            self.z = np.full(lay.z_shape, np.nan)
            self.y = np.zeros(lay.z_shape)
            self.x_post = np.array(self.x, dtype=float, copy=True)
            self.P_post = np.array(self.P, dtype=float, copy=True)
            return pred
        if H is None:
            if not self._has_H:
                raise ParameterError(
                    f"{type(self).__name__}.update needs a regressor 'H' on the first call."
                )
            H = self.H
        # np.asarray(dtype=float) would read "0.9" as 0.9 and drop an imaginary part: only
        # real numbers and real arrays take the fast path; the rest gets the clear error
        Z = np.asarray(z, dtype=float) if _real(z) else lay.real(z, "z", ".update")
        Hm = np.asarray(H, dtype=float) if _real(H) else lay.real(H, "H", ".update")
        if Z.shape not in lay.z_ok:
            Z = lay.z_internal(Z)  # raises the ShapeError
        if Hm.shape not in lay.h_ok:
            Hm = lay.h_internal(Hm)
        X, P = self._state()
        M, r, q = lay.M, lay.r, lay.q
        if not self._adapt:
            return self._paused_update(Z, Hm, X)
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
        Xn = empty((M, q))
        Pn = empty((M, M))
        Xp = empty((M, q))
        Pp = empty((M, M))
        K = empty((M, r))
        Y = empty((r, q))
        S = empty((r, r))
        Zp = empty((r, q))
        Hk = Hm.reshape(r, M)
        Zk = Z.reshape(r, q)
        if r == 1:
            status = _kernels.rls_step_r1(
                X, P, lam, max_trace, Zk, Hk, Xn, Pn, Xp, Pp, K, Y, S, Zp, self._G, self._out
            )
        else:
            status = _kernels.rls_step_rows(
                X, P, lam, max_trace, Zk, Hk, Xn, Pn, Xp, Pp, K, Y, S, Zp,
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
        # never alias the caller's buffers (asarray of a scalar or a list is already a new array)
        self.z = Z.reshape(lay.z_shape) if Z is not z else Z.reshape(lay.z_shape).copy()
        self.H = Hm.reshape(lay.h_shape) if Hm is not H else Hm.reshape(lay.h_shape).copy()
        self._has_H = True
        self.log_likelihood = self._out[0]
        return Zp.reshape(lay.z_shape)  # H x_prior, computed by the kernel

    def _paused_update(
        self, Z: NDArray[np.float64], Hm: NDArray[np.float64], X: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """``update`` with adaptation off: predict, record the innovation, keep ``x`` and ``P``."""
        lay = self._layout
        if not np.isfinite(Z).all():
            check_finite_or_raise(1, type(self).__name__)
        if not np.isfinite(Hm).all():
            check_finite_or_raise(2, type(self).__name__)
        if self._predicted:  # a pending predict() changes nothing while paused
            X = self._x_before
            self.x = X.reshape(lay.x_shape).copy()
            self.P = self._P_before.copy()
            self._state_cache = (self.x, X, self.P)
        self._predicted = False
        self.lam_k = 1.0
        Hk = Hm.reshape(1, lay.r, lay.M)
        paused_run(self, Z.reshape(1, lay.r, lay.q), Hk)
        return (Hk[0] @ X).reshape(lay.z_shape)

    @property
    def likelihood(self) -> float:
        """``exp(log_likelihood)`` of the last innovation."""
        return float(np.exp(self.log_likelihood))

    def batch_filter(
        self, zs: ArrayLike, Hs: ArrayLike, *, store_covariance: bool = False
    ) -> FilterResult:
        """Run the update over a whole sequence with the compiled kernel.

        Equivalent to calling ``update(zs[k], Hs[k])`` for every ``k``; the estimator's state
        advances to the end of the sequence.

        Parameters
        ----------
        zs : array_like
            Measurements ``(n, dim_z)`` (``(n,)`` for one output).
        Hs : array_like
            Regressors ``(n, M)`` (shared row / one output) or ``(n, dim_z, M)``.
        store_covariance : bool, default False
            Keep ``P`` after every sample in the result (``n M²`` floats: 3.2 GB for
            ``n = 10⁶``, ``M = 20``); off by default, so ``result.P`` is None.

        Returns
        -------
        FilterResult
            Time-first history.

        Raises
        ------
        ShapeError, NonFiniteError
            On a wrong shape or NaN/inf anywhere in ``zs`` or ``Hs`` (the estimator is left
            as it was).
        """
        lay = self._layout
        # NaN or inf in the data reaches s, x or P at its own sample, so the kernel stops
        # there; the full check runs only then, to say where (a pass over the data saved)
        Zs = lay.zs_internal(zs, check_finite=False)
        n = Zs.shape[0]
        Hm = lay.hs_internal(Hs, n, check_finite=False)
        X, P = self._state()
        if self._predicted:  # restart the pending step from the state before predict()
            X, P = self._x_before, self._P_before
        if not self._adapt:
            lay.zs_internal(zs)  # the finiteness check the kernel would have made
            lay.hs_internal(Hs, n)
            self._predicted = False
            self.lam_k = 1.0
            self.x, self.P = lay.x_public(np.array(X, dtype=float)), np.array(P, dtype=float)
            self._state_cache = (self.x, self.x.reshape(lay.M, lay.q), self.P)
            return paused_run(self, Zs, Hm, store_covariance)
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
            lay.zs_internal(zs)  # raise NonFiniteError naming the first bad value, if any
            lay.hs_internal(Hs, n)
            raise ConvergenceError(
                covariance_failure_message(type(self).__name__, f"sample {failed}", self._lam)
            )
        self._predicted = False
        self.lam_k = float(last[0])
        self.x_prior = (lay.x_public(xs[-2]) if n > 1 else X_start.reshape(lay.x_shape)).copy()
        self.P_prior = Pp_last
        self.x = X.reshape(lay.x_shape)
        self.P = P
        self._state_cache = (self.x, X, P)
        self.x_post = self.x.copy()
        self.P_post = P.copy()
        self.K = Ks[-1].copy()
        self.S = Ss[-1].copy()
        self.y = lay.z_public(Ys[-1]).copy()
        self.z = lay.z_public(Zs[-1]).copy()
        self.H = Hm[-1].reshape(lay.h_shape).copy()
        self._has_H = True
        y_pub = lay.z_public(Ys)
        self.log_likelihood = float(last[1])
        return FilterResult(
            x=lay.x_public(xs),
            x_start=X_start.reshape(lay.x_shape),
            P=Ps if store_covariance else None,
            K=Ks,
            y=y_pub,
            S=Ss,
            zs=lay.z_public(Zs),
            meta={"estimator": repr(self)},
        )


def _real(value: Any) -> bool:
    """Whether ``value`` is a real number or a real numpy array (the fast path of update)."""
    if isinstance(value, np.ndarray):
        return value.dtype.kind in "biuf"
    return isinstance(value, (float, int, np.floating, np.integer))
