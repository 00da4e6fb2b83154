"""The one estimator family: the protocol every rplik estimator shares, written once.

:class:`Estimator` owns filterpy's and MATLAB's protocol — ``update``, ``batch_filter``,
``step``, ``enable_adaptation``, ``set_params``, ``reset``, ``likelihood``, the ``repr`` and
pickling (all state is plain arrays in slots and ``__dict__``). A concrete estimator supplies
only three things:

- its **state**: ``_configure`` validates the hyper-parameters into the internal form (raising
  before anything changes), ``reset`` returns to the prior, ``_current_X`` reads the estimate;
- its **step**: ``_update_step`` (one sample), ``_missing_step`` (time passes, no sample) and,
  where it differs from "show the prior", ``predict``;
- its **kernel**: ``_run_sequence`` runs the compiled kernel over ``n`` samples and commits the
  new state only when it is finite.

The frame around them is here: argument parsing and finiteness checks (a clear error naming the
argument, the state untouched), the missing sample (``update(None)``), the paused estimator
(``enable_adaptation = False``: predictions and innovations, no learning), the last-step
attributes after a run and the :class:`~rplik.filters.base.FilterResult`. The second-generation
estimators (Kalman, directional forgetting, gradient, window) add one shared kernel driver on
top (:class:`~rplik.filters._recursive.RecursiveEstimator`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik.exceptions import ConvergenceError, NonFiniteError, ParameterError
from rplik.filters._params import HyperParameter, HyperParameters
from rplik.filters._pause import Pausable, paused_run
from rplik.filters.base import FilterResult, Layout, innovation_log_likelihood

__all__ = ["Estimator", "same_value"]

#: A float array (the histories and states the kernels fill).
Array = NDArray[np.float64]


class Estimator(Pausable, HyperParameters):
    """Base of every rplik estimator (not public): the protocol, around three hooks."""

    __slots__ = ()

    #: Hyper-parameters whose change (to another value) restarts the estimator from its prior;
    #: a change of a gain (``lam``, ``Q``, ``mu``, ...) keeps ``x`` and ``P``, so a running
    #: loop can be retuned.
    _restart: frozenset[str] = frozenset({"dim_x", "dim_z", "shared_regressor", "x0", "P0"})
    #: Gains that ``_retune`` replaces alone (a forgetting profile changes ``lam`` per sample).
    _gains: frozenset[str] = frozenset()
    #: Whether ``batch_filter`` leaves NaN/inf to the kernel (which stops at its sample) and
    #: checks the data only then, to name the bad value: one pass over the data saved.
    _kernel_finds_nonfinite = False

    _layout: Layout

    dim_x = HyperParameter("Number of parameters ``M`` (per output column).")
    dim_z = HyperParameter("Number of measured values per sample.")
    shared_regressor = HyperParameter("True when the outputs share one regressor row.")

    def __init__(self, **params: Any) -> None:
        self._adapt = True
        self._init_params(**params)

    # -- hyper-parameters -----------------------------------------------------------------------
    def _apply_params(self, changed: frozenset[str]) -> None:
        """Validate every hyper-parameter, then (only then) rebuild; restart when needed."""
        before = getattr(self, "_applied", None)
        if before is not None and changed <= self._gains:
            self._retune()
            return
        self._configure()
        restart = before is None or any(
            name in self._restart and not same_value(self._hyper[name], before[name])
            for name in changed
        )
        self._applied = dict(self._hyper)
        if restart:
            self.reset()

    def _restore_params(self, changed: frozenset[str]) -> None:
        self._configure()  # the refused change never reached the state: no reset
        self._applied = dict(self._hyper)

    def _configure(self) -> None:
        """Validate the hyper-parameters; only then set ``_layout`` and the internal form."""
        raise NotImplementedError

    def _retune(self) -> None:
        """Apply a change of :attr:`_gains` only (default: the whole validation)."""
        self._configure()

    def reset(self) -> None:
        """Return to the prior and forget the last step's quantities."""
        raise NotImplementedError

    def __repr__(self) -> str:
        parts = []
        for name in self._param_names():
            value = self._hyper[name]
            if isinstance(value, str):
                shown = repr(value)
            elif value is None or np.ndim(value) == 0:
                shown = str(value)
            else:
                shown = f"<array {np.shape(value)}>"
            parts.append(f"{name}={shown}")
        return f"{type(self).__name__}({', '.join(parts)})"

    # -- small shared pieces ----------------------------------------------------------------------
    @property
    def likelihood(self) -> float:
        """``exp(log_likelihood)`` of the last innovation."""
        return float(np.exp(self.log_likelihood))

    def step(
        self, z: ArrayLike, H: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
        """MATLAB's ``[theta, EstimatedOutput] = step(obj, y, H)``: one update, two values.

        Parameters
        ----------
        z, H
            As in :meth:`update`.

        Returns
        -------
        x : numpy.ndarray
            A copy of the estimate after the sample.
        z_pred : numpy.ndarray or None
            The prediction ``H x_prior`` made before it (what :meth:`update` returns).
        """
        z_pred = self.update(z, H)
        return np.array(self.x, copy=True), z_pred

    def _nonfinite(self, name: str) -> NonFiniteError:
        return NonFiniteError(
            f"The '{name}' argument of {type(self).__name__}.update must be finite; the state "
            "was left unchanged."
        )

    # -- one sample -------------------------------------------------------------------------------
    def update(self, z: ArrayLike | None, H: ArrayLike | None = None) -> NDArray[np.float64] | None:
        """Incorporate one sample ``z = H x + e`` and return the prediction made before it.

        Parameters
        ----------
        z : array_like or None
            Measurement, shape ``(dim_z,)`` (a scalar for one output), in the output's units.
            None marks a missing sample: time passes (the forgetting or process noise of the
            method is applied), no information arrives.
        H : array_like, optional
            Regressor of this sample: ``(M,)`` with a shared row or one output, ``(dim_z, M)``
            with several rows. Defaults to the last one given.

        Returns
        -------
        numpy.ndarray or None
            The one-step-ahead prediction ``H x_prior``, shape ``(dim_z,)``, in the output's
            units; None for a missing sample before any regressor was given. With
            :attr:`enable_adaptation` False, ``x`` and ``P`` stay as they are and only this
            prediction (and the innovation ``y``) is computed.

        Raises
        ------
        ShapeError, ParameterError
            If ``z`` or ``H`` has the wrong shape or type, or no regressor was ever given.
        NonFiniteError
            If ``z`` or ``H`` holds NaN or infinity (the state is left unchanged).
        ConvergenceError
            If the recursion stops being finite (the state is left unchanged).
        """
        lay = self._layout
        if H is None:
            if not self._has_H:
                if z is None:
                    self._missing_step()
                    self._after_missing()
                    return None
                raise ParameterError(
                    f"{type(self).__name__}.update needs a regressor 'H' on the first call."
                )
            Hm = self.H.reshape(lay.r, lay.M)
        else:
            if isinstance(H, np.ndarray) and H.dtype == np.float64 and H.shape == lay.h_shape:
                Hm = H.reshape(lay.r, lay.M)  # the fast path of a control loop
            else:
                Hm = lay.h_internal(H)
            # the kernels of some methods stop at a non-finite regressor themselves; a missing
            # sample runs no kernel. A dot product is finite when every value is (one that
            # overflowed gets the full check).
            if (z is None or not self._kernel_finds_nonfinite) and not _finite_row(Hm):
                raise self._nonfinite("H")
        if z is None:
            pred = (Hm @ self._current_X()).reshape(lay.z_shape)
            self._missing_step()
            self._after_missing()
            self.H = Hm.reshape(lay.h_shape).copy()
            self._has_H = True
            return pred
        if lay.dim_z == 1 and isinstance(z, (float, int, np.floating, np.integer)):
            if not math.isfinite(z):
                raise self._nonfinite("z")
            Z = np.array([[z]], dtype=float)
            fresh = True
        else:
            Z = lay.z_internal(z)
            fresh = False
            if not _finite_row(Z):
                raise self._nonfinite("z")
        if not self._adapt:
            return self._paused_update(Z, Hm)
        pred = self._update_step(Z, Hm)
        # never alias the caller's buffers
        self.z = Z.reshape(lay.z_shape) if fresh else Z.reshape(lay.z_shape).copy()
        self.H = Hm.reshape(lay.h_shape).copy()
        self._has_H = True
        return pred

    def _current_X(self) -> NDArray[np.float64]:
        """The estimate ``(M, q)`` the next prediction is made from (user edits adopted)."""
        raise NotImplementedError

    def _update_step(self, Z: NDArray[np.float64], H: NDArray[np.float64]) -> NDArray[np.float64]:
        """One checked sample ``Z`` (r, q), ``H`` (r, M) through the kernel; return ``H x_prior``.

        Commits the state and the last-step attributes (all but ``z`` and ``H``).
        """
        raise NotImplementedError

    def _missing_step(self) -> None:
        """A missing sample: let time pass (default: nothing changes); sets the priors."""
        self.x_prior = np.array(self.x, dtype=float, copy=True)
        if self.P is not None:
            self.P_prior = np.array(self.P, dtype=float, copy=True)

    def _after_missing(self) -> None:
        lay = self._layout
        self.z = np.full(lay.z_shape, np.nan)
        self.y = np.zeros(lay.z_shape)
        self.x_post = np.array(self.x, dtype=float, copy=True)
        if self.P is not None:
            self.P_post = np.array(self.P, dtype=float, copy=True)

    def _paused_update(self, Z: NDArray[np.float64], H: NDArray[np.float64]) -> NDArray[np.float64]:
        """``update`` with adaptation off: predict, record the innovation, keep ``x`` and ``P``."""
        self._pause_state()
        lay = self._layout
        paused_run(self, Z.reshape(1, lay.r, lay.q), H.reshape(1, lay.r, lay.M))
        return (H @ self._current_X()).reshape(lay.z_shape)

    def _pause_state(self) -> None:
        """Hook: undo a pending ``predict`` before a paused sample (it changes nothing then)."""

    # -- a whole sequence -------------------------------------------------------------------------
    def batch_filter(
        self, zs: ArrayLike, Hs: ArrayLike, *, store_covariance: bool = False
    ) -> FilterResult:
        """Run the update over a whole sequence with the compiled kernel (the state advances).

        Equivalent to ``update(zs[k], Hs[k])`` for every ``k``. With ``enable_adaptation =
        False`` the estimate stays where it is and the result holds its predictions.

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
            On a wrong shape or NaN/inf in ``zs`` or ``Hs`` (the estimator is left as it was).
        ConvergenceError
            If the recursion itself stops being finite (the estimator is left as it was).
        """
        return self._filter_sequence(zs, Hs, store_covariance)

    def _filter_sequence(
        self, zs: ArrayLike, Hs: ArrayLike, store_covariance: bool, **kw: Any
    ) -> FilterResult:
        """The frame of ``batch_filter``: parse, dispatch (paused or the kernel), commit."""
        lay = self._layout
        lazy = self._kernel_finds_nonfinite
        Zs = lay.zs_internal(zs, check_finite=not lazy)
        n = Zs.shape[0]
        Hm = lay.hs_internal(Hs, n, check_finite=not lazy)
        if lazy and not self._adapt:  # the paused run needs finite data: name a bad value now
            lay.zs_internal(zs)
            lay.hs_internal(Hs, n)
        args = self._sequence_args(n, **kw)
        if not self._adapt:
            return self._paused_sequence(Zs, Hm, store_covariance)
        try:
            res = self._run_sequence(Zs, Hm, store_covariance, *args)
        except ConvergenceError:
            if lazy:  # a NaN or inf in the data stopped the kernel: name it
                lay.zs_internal(zs)
                lay.hs_internal(Hs, n)
            raise
        self.z = lay.z_public(Zs[-1]).copy()
        self.H = Hm[-1].reshape(lay.h_shape).copy()
        self._has_H = True
        return res

    def _sequence_args(self, n: int, **kw: Any) -> tuple[Any, ...]:
        """Extra arguments of ``_run_sequence`` checked before anything runs (the weights)."""
        return ()

    def _paused_sequence(
        self, Zs: NDArray[np.float64], Hm: NDArray[np.float64], store_covariance: bool
    ) -> FilterResult:
        """``batch_filter`` with adaptation off: the samples predicted from the current ``x``."""
        self._pause_state()
        return paused_run(self, Zs, Hm, store_covariance)

    def _run_sequence(
        self, Zs: NDArray[np.float64], Hm: NDArray[np.float64], store_covariance: bool, *args: Any
    ) -> FilterResult:
        """Run the kernel over ``Zs`` (n, r, q), ``Hm`` (n, r, M); commit; return the history."""
        raise NotImplementedError

    def _commit_last(self, xs: Array, X_start: Array, Ks: Array, Ys: Array, Ss: Array) -> None:
        """The last step's ``x_prior``, ``K``, ``S`` and ``y`` from a run's histories."""
        lay = self._layout
        n = xs.shape[0]
        self.x_prior = (lay.x_public(xs[-2]) if n > 1 else X_start.reshape(lay.x_shape)).copy()
        self.K = Ks[-1].copy()
        self.S = Ss[-1].copy()
        self.y = Ys[-1].reshape(lay.z_shape).copy()

    def _last_log_likelihood(self) -> float:
        """Log-likelihood of the last innovation ``y`` under ``S`` (unit noise)."""
        return float(innovation_log_likelihood(self.y.reshape(1, -1), self.S[None])[0])

    def _history(
        self, xs: Array, X_start: Array, Ps: Array | None, Ks: Array, Ys: Array, Ss: Array,
        Zs: Array, **meta: Any,
    ) -> FilterResult:  # fmt: skip
        """The run's :class:`FilterResult` in public shapes."""
        lay = self._layout
        n = xs.shape[0]
        return FilterResult(
            x=lay.x_public(xs),
            x_start=X_start.reshape(lay.x_shape),
            P=Ps,
            K=Ks,
            y=Ys.reshape(n, lay.dim_z),
            S=Ss,
            zs=Zs.reshape(n, lay.dim_z),
            meta={"estimator": repr(self), **meta},
        )


def _finite_row(A: NDArray[np.float64]) -> bool:
    """Whether every value of a small array is finite (fast when they are)."""
    flat = A.ravel()
    return math.isfinite(flat @ flat) or bool(np.isfinite(flat).all())


def same_value(a: Any, b: Any) -> bool:
    """Whether two hyper-parameter values are equal (arrays compared by value)."""
    if a is b:
        return True
    try:
        return bool(np.array_equal(np.asarray(a), np.asarray(b)))
    except (TypeError, ValueError):
        return False
