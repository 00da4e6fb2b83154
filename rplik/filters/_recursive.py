"""The kernel driver of the second-generation estimators (Kalman, gradient, window, DF).

Each estimator in :mod:`rplik.filters.kalman`, :mod:`~rplik.filters.gradient`,
:mod:`~rplik.filters.window` and :mod:`~rplik.filters.directional` is a subclass of
:class:`RecursiveEstimator` that supplies three things: the validation of its hyper-parameters
(``_validated``), its initial state (``_initial``) and one compiled kernel that runs its
step over ``n`` samples (``_run``). The protocol (``update``, ``batch_filter``, ``step``,
``enable_adaptation``, ``set_params``) is :class:`~rplik.filters._estimator.Estimator`'s, as for
every rplik estimator; this driver adds the state ``(X, P)`` published as ``x`` and ``P``, and
runs every kernel the same way: ``update`` is the kernel run over one sample, so a loop of
``update`` equals ``batch_filter`` bit for bit.

These estimators take one regressor row per sample: one output (``dim_z = 1``), or ``dim_z``
outputs sharing one row (``shared_regressor=True``), in the kernels' ``(M, q)`` form.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rplik._validation import check_in_interval, check_positive
from rplik.exceptions import ConvergenceError, ParameterError
from rplik.filters._estimator import Estimator
from rplik.filters.base import (
    FilterResult,
    Layout,
    covariance_from,
    history_arrays,
    reset_protocol_attributes,
)

__all__ = ["RecursiveEstimator", "scalar"]

_LOG_2PI = math.log(2.0 * math.pi)


def scalar(value: Any, name: str, owner: str, low: float, high: float, closed: str) -> float:
    """A real number in an interval; strings are refused (``float("0.9")`` would accept them)."""
    if isinstance(value, (str, bytes, bool, np.bool_)):
        raise ParameterError(
            f"The '{name}' parameter of {owner} must be a float. Got {value!r} instead."
        )
    if np.isinf(high):
        return check_positive(value, name, owner, strict=closed in ("right", "neither"))
    return check_in_interval(value, name, low, high, owner, closed=closed)


#: The numpydoc entries every single-row estimator's constructor shares: a class docstring
#: names them ``%(dims)s`` and ``%(shared_regressor)s`` (filled in when the class is made).
#: Each entry is written without the docstring's indentation: it takes the indentation of the
#: line that names it (class docstrings are indented in the source, and dedented by the compiler
#: from Python 3.13 on).
SHARED_DOC = {
    "%(dims)s": """dim_x : int
    Number of parameters ``M``.
dim_z : int, default 1
    Number of outputs; several outputs must share one regressor row.""",
    "%(shared_regressor)s": """shared_regressor : bool, default False
    True when ``dim_z`` outputs share one regressor row (one ``x`` column per output).""",
}


def fill_shared_doc(doc: str) -> str:
    """``doc`` with each :data:`SHARED_DOC` name replaced by its entry, at that line's indent."""
    lines = []
    for line in doc.split("\n"):
        key = line.strip()
        if key in SHARED_DOC:
            indent = line[: len(line) - len(line.lstrip())]
            lines += [indent + entry if entry else entry for entry in SHARED_DOC[key].split("\n")]
        else:
            lines.append(line)
    return "\n".join(lines)


class RecursiveEstimator(Estimator):
    """The kernel driver of the estimators with one regressor row per sample (not public).

    The state is ``_X`` (M, q) and ``_P`` (M, M); ``x`` and ``P`` are views of it, so in-place
    edits reach it and an assigned value is checked and adopted (``_sync``). Every kernel has
    one signature, ``(X, P, Z2, H2, xs, Ps, Ks, Ys, Ss, Pp_last, ...)``, and returns -1 or the
    first sample where the state stopped being finite; this driver allocates the histories,
    runs it on copies of the state and commits them only on success.
    """

    # Internal state lives in slots, out of __dict__: filterpy's Saver records every instance
    # attribute, and these are not the protocol's.
    __slots__ = (
        "_P", "_X", "__dict__", "__weakref__", "_adapt", "_applied", "_config", "_hyper",
        "_layout", "_published", "_window",
    )  # fmt: skip

    #: Whether the method has a covariance ``P`` (the gradient methods have none).
    _has_P = True

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        doc = cls.__dict__.get("__doc__")
        if doc:
            cls.__doc__ = fill_shared_doc(doc)

    # -- hyper-parameters -----------------------------------------------------------------------
    def _configure(self) -> None:
        params = self._hyper
        owner = type(self).__name__
        layout = Layout(params["dim_x"], params["dim_z"], params["shared_regressor"], owner)
        if layout.r != 1:
            raise ParameterError(
                f"{owner} takes one regressor row per sample: dim_z=1, or "
                f"shared_regressor=True for several outputs. Got dim_z={params['dim_z']} with "
                "shared_regressor=False instead."
            )
        config = self._validated(params, layout, owner)
        self._layout = layout
        self._config = config

    def _validated(self, params: dict[str, Any], layout: Layout, owner: str) -> dict[str, Any]:
        """Validate the method's own hyper-parameters; return their internal form."""
        raise NotImplementedError

    # -- state ----------------------------------------------------------------------------------
    def _initial(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(X (M, q), P (M, M))`` at the start (override; ``P`` is ignored without one)."""
        lay = self._layout
        x0 = self._hyper.get("x0")
        X = np.zeros((lay.M, lay.q)) if x0 is None else lay.x_internal(x0, "x0").copy()
        return X, np.zeros((lay.M, lay.M))

    def reset(self) -> None:
        """Return to the prior (``x0``, ``P0``) and forget the last step's quantities."""
        X, P = self._initial()
        self._X = np.ascontiguousarray(X, dtype=float)
        self._P = np.ascontiguousarray(P, dtype=float)
        reset_protocol_attributes(self, self._X.copy(), self._P.copy())
        self._publish()
        self._reset_extra()

    def _reset_extra(self) -> None:
        """Hook: reset method-specific state (the window's buffer)."""

    def _publish(self) -> None:
        """Make ``x`` and ``P`` views of the internal state, so in-place edits reach it."""
        self.x = self._X.reshape(self._layout.x_shape)
        self.P = self._P
        if not self._has_P:
            self.P = self.P_prior = self.P_post = None
        self._published = (self.x, self.P)

    def _sync(self) -> None:
        """Adopt an ``x`` or ``P`` the user assigned (checked, as RecursiveLeastSquares does)."""
        lay = self._layout
        owner = type(self).__name__
        if self.x is not self._published[0]:
            self._X = np.ascontiguousarray(lay.x_internal(self.x, "x"), dtype=float).copy()
        if self._has_P and self.P is not self._published[1]:
            self._P = covariance_from(self.P, lay.M, owner, "P").copy()
        self._publish()

    def _current_X(self) -> NDArray[np.float64]:
        self._sync()
        return self._X

    def _prior_P(self, P: NDArray[np.float64]) -> NDArray[np.float64]:
        """``P_prior`` of the next step from ``P`` (override: the Kalman filter adds ``Q``)."""
        return P.copy()

    def _missing(self) -> None:
        """A missing sample: time passes, no information arrives (default: nothing changes)."""

    def _missing_step(self) -> None:
        self._sync()
        self._missing()
        self.x_prior = self._X.reshape(self._layout.x_shape).copy()
        self._publish()

    def _after_missing(self) -> None:
        super()._after_missing()
        self._publish()

    # -- the protocol ---------------------------------------------------------------------------
    def predict(self) -> None:
        """Show the prior of the next step (``x_prior``, ``P_prior``) without changing ``x``, ``P``.

        ``update`` performs the whole step (time update and measurement), so ``predict();
        update(z, H)`` and ``update(z, H)`` are the same step.
        """
        self._sync()
        lay = self._layout
        self.x_prior = self._X.reshape(lay.x_shape).copy()
        if self._has_P:
            self.P_prior = self._prior_P(self._P)

    def _paused_update(self, Z: NDArray[np.float64], H: NDArray[np.float64]) -> NDArray[np.float64]:
        lay = self._layout
        pred = (H @ self._current_X()).reshape(lay.z_shape)
        self.z = Z.reshape(lay.z_shape).copy()
        self.H = H.reshape(lay.h_shape).copy()
        self._has_H = True
        self.y = self.z - pred
        return pred

    def _update_step(self, Z: NDArray[np.float64], H: NDArray[np.float64]) -> NDArray[np.float64]:
        """One sample through the same kernel as ``batch_filter``, with preallocated histories."""
        lay = self._layout
        X = self._current_X()
        pred = (H @ X).reshape(lay.z_shape)
        bufs = self._config.get("_step_buffers")
        if bufs is None:
            M, q = lay.M, lay.q
            bufs = (np.empty((1, M, q)), np.empty((0, M, M)), np.empty((1, M, 1)))
            bufs += (np.empty((1, q)), np.empty((1, 1, 1)), np.empty((M, M)))
            self._config["_step_buffers"] = bufs
        xs, Ps, Ks, Ys, Ss, Pp = bufs
        X = X.copy()
        P = self._P.copy()
        if self._run(X, P, Z.reshape(1, lay.q), H, xs, Ps, Ks, Ys, Ss, Pp) >= 0:
            raise ConvergenceError(
                f"The state of {type(self).__name__} stopped being finite (or its covariance "
                "positive definite) at this update; the state was left unchanged."
            )
        self.x_prior = self.x  # the previous state's array: never written again
        self._X, self._P = X, P
        self._publish()
        self.x_post = self.x
        if self._has_P:
            self.P_post = P
            self.P_prior = Pp.copy()
        self.K = Ks[0].copy()
        self.S = Ss[0].copy()
        self.y = Ys[0].reshape(lay.z_shape).copy()
        self.log_likelihood = _log_likelihood(float(Ss[0, 0, 0]), float(Ys[0] @ Ys[0]), lay.q)
        return pred

    def _paused_sequence(
        self, Zs: NDArray[np.float64], Hm: NDArray[np.float64], store_covariance: bool
    ) -> FilterResult:
        self._sync()
        lay = self._layout
        n = Zs.shape[0]
        Hm = Hm.reshape(n, lay.M)
        X = self._X
        xs = np.broadcast_to(X, (n, lay.M, lay.q)).copy()
        P_hist = None
        if store_covariance and self._has_P:
            P_hist = np.broadcast_to(self._P, (n, lay.M, lay.M)).copy()
        Ys = Zs.reshape(n, lay.q) - Hm @ X
        return self._history(
            xs, X.copy(), P_hist, np.zeros((n, lay.M, 1)), Ys, np.full((n, 1, 1), np.nan), Zs
        )

    def _run_sequence(
        self, Zs: NDArray[np.float64], Hm: NDArray[np.float64], store_covariance: bool, *args: Any
    ) -> FilterResult:
        """Run the kernel from the current state; commit the new state only if it is finite."""
        self._sync()
        lay = self._layout
        n = Zs.shape[0]
        M, q = lay.M, lay.q
        Z2, H2 = Zs.reshape(n, q), Hm.reshape(n, M)
        xs, Ks, Ys, Ss = history_arrays(n, (M, q), (M, 1), (q,), (1, 1))
        Ps = np.empty((n if store_covariance else 0, M, M))
        X_start = self._X.copy()
        X = self._X.copy()
        P = self._P.copy()
        Pp_last = np.empty((M, M))
        failed = self._run(X, P, Z2, H2, xs, Ps, Ks, Ys, Ss, Pp_last)
        if failed >= 0:
            raise ConvergenceError(
                f"The state of {type(self).__name__} stopped being finite (or its covariance "
                f"positive definite) at sample {failed}; the state was left unchanged."
            )
        self._commit_last(xs, X_start, Ks, Ys, Ss)
        self._X, self._P = X, P
        self._publish()
        self.x_post = self.x.copy()
        if self._has_P:
            self.P_post = P.copy()
            self.P_prior = Pp_last.copy()
        self.log_likelihood = _log_likelihood(float(Ss[-1, 0, 0]), float(Ys[-1] @ Ys[-1]), q)
        P_hist = Ps if (store_covariance and self._has_P) else None
        return self._history(xs, X_start, P_hist, Ks, Ys, Ss, Zs)

    def _run(self, X, P, Z2, H2, xs, Ps, Ks, Ys, Ss, Pp_last) -> int:
        """Run the compiled step over the samples (override); -1 or the failing index."""
        raise NotImplementedError


def _log_likelihood(s: float, e2: float, q: int) -> float:
    """Gaussian log-likelihood of ``q`` innovations of variance ``s`` with ``Σ e² = e2``.

    NaN without a noise model (``s`` NaN: the gradient methods); ``-inf`` while the variance
    is infinite (a window without full rank).
    """
    if math.isnan(s) or s <= 0.0:
        return math.nan
    return -0.5 * (q * (_LOG_2PI + math.log(s)) + e2 / s)
