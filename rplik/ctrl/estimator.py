"""An rplik estimator as a discrete-time python-control block, and the arm's regressor block.

:func:`estimator_system` wraps any estimator with the rplik protocol (``x``, ``P``,
``dim_x``, ``update(z, H)``, ``reset()``) into a :func:`control.nlsys` with sampling time
``dt``, so that online identification runs inside :func:`control.interconnect` and
:func:`control.input_output_response` like any other block. :class:`ArmRegressor` turns the
block's inputs (joint motion and efforts) into the estimator's ``(z, H)`` for the base
parameters of the RPP arm.

The block's state is the estimator's: ``x`` and the upper triangle of ``P``. An estimator whose
state is entirely ``(x, P)`` (:class:`rplik.filters.RecursiveLeastSquares` and the Kalman-filter
method) is reloaded from any state python-control hands the block; one that carries more
(:class:`rplik.filters.BatchLeastSquares`' triangular factor, the factor of
:class:`rplik.filters.SquareRootRLS`, a sliding window's samples) is
carried by the block's own copy along one forward simulation, the state mirroring its ``x``
and ``P`` (see :class:`EstimatorStep`).
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Sequence
from typing import Any, Protocol

import control
import numpy as np
from numpy.typing import NDArray

from rplik._validation import check_positive
from rplik.ctrl import _step
from rplik.ctrl.plant import vector_signals
from rplik.exceptions import ParameterError, SimulationError
from rplik.filters import DirectionalForgettingRLS, RandomWalkKalman, RecursiveLeastSquares
from rplik.manipulator import CylindricalManipulator
from rplik.manipulator import dynamics as _dyn
from rplik.manipulator.kinematics import get_geometry

__all__ = ["XP_STATE_TYPES", "ArmRegressor", "EstimatorStep", "estimator_system"]

#: Estimator classes whose whole state is ``(x, P)``: the block reloads them from any state.
#: (:class:`rplik.filters.SquareRootRLS` keeps a factor of ``P`` and is carried.)
XP_STATE_TYPES: tuple[type, ...] = (
    RecursiveLeastSquares,
    RandomWalkKalman,
    DirectionalForgettingRLS,
)


class Estimator(Protocol):
    """What :func:`estimator_system` needs of an estimator (the rplik protocol)."""

    x: NDArray[np.float64]
    P: NDArray[np.float64]
    dim_x: int

    def update(self, z: Any, H: Any = None) -> Any: ...

    def reset(self) -> None: ...


#: ``regressor(u) -> (z, H)``: the measurement and the regressor of one sample from the block's
#: input vector ``u``.
Regressor = Callable[[NDArray[np.float64]], tuple[NDArray[np.float64], NDArray[np.float64]]]


class ArmRegressor:
    """The base-parameter regressor of the RPP arm as the input map of an estimator block.

    Inputs ``q[0..2]``, ``qd[0..2]``, ``qdd[0..2]`` (rad, m; /s; /s², measured or filtered) and
    ``tau[0..2]`` (joint efforts, N·m, N, N); the sample is ``z = tau`` and
    ``H = Y_b(q, qd, qdd)`` (3, 11), so that ``z = H β`` with ``β`` the arm's
    :attr:`~rplik.manipulator.CylindricalManipulator.base_parameters`.

    Parameters
    ----------
    arm : CylindricalManipulator
        Supplies the geometry (``a2``, the ``d3`` offset) and gravity; its inertial
        parameters are what is estimated, so they are not used.

    Examples
    --------
    >>> reg = ArmRegressor(CylindricalManipulator())
    >>> z, H = reg(np.r_[0.0, 0.3, 0.4, np.zeros(6), 0.0, 357.0, 0.0])
    >>> H.shape, z.tolist(), reg.inputs[9]
    ((3, 11), [0.0, 357.0, 0.0], 'tau[0]')
    """

    #: Names of the base parameters the regressor's columns multiply.
    parameter_names = _dyn.BASE_PARAMETER_NAMES

    def __init__(self, arm: CylindricalManipulator) -> None:
        if not isinstance(arm, CylindricalManipulator):
            raise ParameterError(
                "The 'arm' argument of ArmRegressor must be a CylindricalManipulator. "
                f"Got {type(arm).__name__} instead."
            )
        self.arm = arm
        self._geo = get_geometry(arm.geometry)
        self._g = float(arm.g)
        self.inputs = [s for n in ("q", "qd", "qdd", "tau") for s in vector_signals(n)]

    def matrix(self, q: NDArray, qd: NDArray, qdd: NDArray) -> NDArray[np.float64]:
        """``Y_b`` (3, 11) at one sample (unchecked): a new array, from one compiled call.

        The law is :func:`rplik.manipulator.dynamics.base_regressor_entries`, as in
        :func:`rplik.manipulator.dynamics.base_regressor` (equal to it within rounding).
        """
        out = np.empty((3, 11))
        q, qd, qdd = (np.asarray(v, dtype=float) for v in (q, qd, qdd))
        _step.base_regressor_into(q, qd, qdd, self._geo.d3_offset, self._g, out)
        return out

    def __call__(self, u: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        return u[9:12], self.matrix(u[0:3], u[3:6], u[6:9])


class EstimatorStep:
    """One estimator driven by a state vector ``(x, upper triangle of P)``: the block's core.

    Parameters
    ----------
    estimator : estimator
        Copied (the caller's object is not touched); the copy's ``x`` and ``P`` give the
        initial state.

    Attributes
    ----------
    x_size, p_size : int
        Lengths of the two parts of the state vector.
    """

    def __init__(self, estimator: Estimator) -> None:
        for attr in ("x", "P", "dim_x", "update", "reset"):
            if not hasattr(estimator, attr):
                raise ParameterError(
                    "The 'estimator' argument of estimator_system must follow the rplik "
                    f"estimator protocol (x, P, dim_x, update, reset); {type(estimator).__name__} "
                    f"has no '{attr}'."
                )
        self._initial = copy.deepcopy(estimator)
        self.estimator = copy.deepcopy(estimator)
        x = np.asarray(estimator.x, dtype=float)
        self.x_shape = x.shape
        self.x_size = x.size
        self.M = int(np.shape(estimator.P)[0])
        self._iu = np.triu_indices(self.M)
        self.p_size = self._iu[0].size
        self.reloadable = isinstance(estimator, XP_STATE_TYPES)
        self.x0 = self.state_of(self.estimator)
        self._last = self.x0.copy()

    def state_of(self, est: Estimator) -> NDArray[np.float64]:
        """``x`` (flattened) and the upper triangle of ``P`` of ``est``, one vector."""
        P = np.asarray(est.P, dtype=float)
        return np.concatenate([np.asarray(est.x, dtype=float).ravel(), P[self._iu]])

    def theta(self, state: NDArray[np.float64]) -> NDArray[np.float64]:
        """The estimate ``x`` (flattened) in a state vector."""
        return state[: self.x_size]

    def _bring_to(self, state: NDArray[np.float64]) -> Estimator:
        """The estimator in ``state`` (the carried one, restarted, or reloaded)."""
        # equal_nan: a diffuse start has P = NaN until the regressors reach full rank
        if np.array_equal(state, self._last, equal_nan=True):
            return self.estimator
        if np.array_equal(state, self.x0, equal_nan=True):  # a new simulation from x0
            self.estimator = copy.deepcopy(self._initial)
            return self.estimator
        if not self.reloadable:
            raise SimulationError(
                f"The estimator block of a {type(self._initial).__name__} was handed a state it "
                "did not produce: its state is more than (x, P), so it runs only forward from "
                "its initial state, one sample after the other."
            )
        P = np.zeros((self.M, self.M))
        P[self._iu] = state[self.x_size :]
        P = P + np.triu(P, 1).T
        est = self.estimator
        est.x = state[: self.x_size].reshape(self.x_shape).copy()
        est.P = P
        return est

    def step(self, state: NDArray[np.float64], z: NDArray, H: NDArray) -> NDArray[np.float64]:
        """The state after updating the estimator in ``state`` with the sample ``(z, H)``."""
        est = self._bring_to(np.asarray(state, dtype=float))
        est.update(z, H)
        self._last = self.state_of(est)
        return self._last.copy()


def estimator_system(
    estimator: Estimator,
    regressor: Regressor,
    dt: float,
    *,
    inputs: Sequence[str] | None = None,
    name: str = "estimator",
) -> control.NonlinearIOSystem:
    """An rplik estimator as a discrete-time :func:`control.nlsys` block.

    At each sample ``k`` the block forms ``(z_k, H_k) = regressor(u_k)`` from its inputs,
    outputs the estimate it holds and the one-step-ahead prediction ``ẑ_k = H_k x_k`` (made
    before this sample is used, as ``update`` returns it), and moves to the estimate after
    ``estimator.update(z_k, H_k)``. Run by :func:`control.input_output_response` on the same
    samples, its states are bit for bit the estimator's ``x`` and ``P`` after each update
    offline (``batch_filter`` or a loop of ``update``).

    Parameters
    ----------
    estimator : estimator
        Any rplik estimator (``x``, ``P``, ``dim_x``, ``update(z, H)``, ``reset()``), e.g.
        :class:`rplik.filters.RecursiveLeastSquares`; copied, so the caller's object is left as
        it is. Its current ``x`` and ``P`` are the block's initial state (:attr:`x0`).
    regressor : callable
        ``regressor(u) -> (z, H)`` with ``u`` the block's input vector; an
        :class:`ArmRegressor` for the arm's base parameters. ``H`` has the shape ``update``
        takes; ``z`` has ``dim_z`` values.
    dt : float
        Sampling time, s.
    inputs : sequence of str, optional
        Input names (default ``regressor.inputs``).
    name : str, optional
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        Discrete-time (``dt``); inputs ``inputs``; outputs ``theta[0..n_x-1]`` (the estimate,
        ``x`` flattened), ``z_hat[0..dim_z-1]`` (the prediction) and ``e[0..dim_z-1]`` (the
        innovation ``z - ẑ``); states ``theta[i]`` and ``P[i,j]`` (``i <= j``). The block's
        initial state is ``sys.x0`` (pass it as ``X0``; :func:`control.input_output_response`
        starts from zeros otherwise, which is a valid RLS state only by accident).

    Raises
    ------
    ParameterError
        If ``estimator`` lacks the protocol or the input names are missing.

    Examples
    --------
    >>> from rplik.filters import DirectionalForgettingRLS, RandomWalkKalman, RecursiveLeastSquares
    >>> arm = CylindricalManipulator()
    >>> rls = RecursiveLeastSquares(11, 3, lam=0.999, P0=100.0)
    >>> blk = estimator_system(rls, ArmRegressor(arm), 1e-3)
    >>> blk.ninputs, blk.noutputs, blk.nstates, blk.dt
    (12, 17, 77, 0.001)
    """
    dt = check_positive(dt, "dt", "estimator_system")
    core = EstimatorStep(estimator)
    names = list(getattr(regressor, "inputs", []) if inputs is None else inputs)
    if not names:
        raise ParameterError(
            "estimator_system needs the input names: pass 'inputs' or a regressor with an "
            "'inputs' attribute (as ArmRegressor has)."
        )
    z_probe, _ = regressor(np.zeros(len(names)))
    dim_z = int(np.size(z_probe))
    iu = core._iu
    states = [f"theta[{i}]" for i in range(core.x_size)]
    states += [f"P[{i},{j}]" for i, j in zip(iu[0], iu[1], strict=True)]

    def updfcn(t, x, u, params):  # type: ignore[no-untyped-def]
        z, H = regressor(u)
        return core.step(x, z, H)

    def outfcn(t, x, u, params):  # type: ignore[no-untyped-def]
        z, H = regressor(u)
        theta = x[: core.x_size].reshape(core.x_shape)
        z_hat = np.reshape(np.asarray(H) @ theta, -1)
        return np.concatenate([x[: core.x_size], z_hat, np.reshape(z, -1) - z_hat])

    sys = control.nlsys(
        updfcn,
        outfcn,
        inputs=names,
        outputs=states[: core.x_size] + vector_signals("z_hat", dim_z) + vector_signals("e", dim_z),
        states=states,
        dt=dt,
        name=name,
    )
    sys.x0 = core.x0.copy()
    sys.estimator_step = core
    return sys
