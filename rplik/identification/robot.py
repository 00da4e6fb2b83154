r"""Whole-robot identification of the base parameters (IDIM-LS) from joint logs.

The recipe (Gautier's inverse dynamic identification model with least squares):

1. positions onto a uniform grid, zero-phase Butterworth low-pass (``cutoff_hz``), central
   differences for velocities and accelerations (:func:`~rplik.identification.robot_log.idim_signals`);
2. the base regressor ``W = Y_b(q, qd, qdd)`` of the model (:class:`rplik.robots.SerialManipulator`);
3. parallel filtering and decimation: the same low-pass on every column of ``W`` and on
   ``tau``, one sample in ``decimate`` kept;
4. ``tau = W beta`` solved by LS (rows weighted per joint by the inverse of the joint's noise
   level, Gautier's weighting), RLS or PSO-tuned RLS, with the standard deviations
   ``sigma² (WᵀW)⁻¹`` of :mod:`rplik.identification._linear`.

Errors compare the model's torques at the (low-passed) states, ``Y_b(q, qd, qdd) beta``
without the parallel filter, with the *measured* torques at the kept samples:
``||tau_j - tau_hat_j|| / ||tau_j||`` per joint.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik.exceptions import ParameterError, RplikWarning
from rplik.identification._common import WEIGHTINGS, check_threshold, joint_weights
from rplik.identification._linear import fit_linear, friction_mask, relative_errors
from rplik.identification.consistent import _plain_problems
from rplik.identification.results import IdentificationResult, ValidationResult
from rplik.identification.robot_log import RobotLog, idim_signals, parallel_decimate

__all__ = ["RobotModel", "identify_robot", "robot_units", "validate_robot"]

_UNITS = {
    "XX": "kg m^2", "XY": "kg m^2", "XZ": "kg m^2", "YY": "kg m^2", "YZ": "kg m^2",
    "ZZ": "kg m^2", "MX": "kg m", "MY": "kg m", "MZ": "kg m", "M": "kg",
    "FV": "N m s/rad", "FC": "N m", "FO": "N m", "IA": "kg m^2", "FT": "N m", "FS": "N m",
}  # fmt: skip


def robot_units(robot: Any) -> tuple[str, ...]:
    """Unit of each base parameter: that of the standard parameter it is pivoted on."""
    base = robot.base
    out = []
    for c in base.columns:
        name = base.parameter_names[c]
        out.append(_UNITS[name.rstrip("0123456789")])
    return tuple(out)


@dataclass(frozen=True, eq=False)
class RobotModel:
    """An identified robot: the model and its base parameters ``beta``.

    ``predict(q, qd, qdd) = Y_b(q, qd, qdd) @ beta``; :attr:`base` says what each base
    parameter stands for.

    Parameters
    ----------
    robot : rplik.robots.SerialManipulator
        The model whose base regressor is used.
    beta : numpy.ndarray
        Base parameters, in the order of ``robot.base_parameter_names``.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.robots.tables import panda_dh
    >>> panda = SerialManipulator.from_dh(panda_dh(), "modified")
    >>> model = RobotModel(panda, panda.base_parameters)
    >>> q = np.full((1, 7), 0.2)
    >>> bool(np.allclose(model.predict(q, q, q), panda.inverse_dynamics(q, q, q)))
    True
    """

    robot: Any
    beta: NDArray[np.float64]

    @property
    def names(self) -> tuple[str, ...]:
        """Base parameter names ``B1 ..``."""
        return tuple(self.robot.base_parameter_names)

    @property
    def joint_labels(self) -> tuple[str, ...]:
        """Joint names."""
        return tuple(self.robot.joint_names)

    @property
    def base(self) -> Any:
        """:class:`rplik.robots.BaseParameters` of the model."""
        return self.robot.base

    def regressor(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Base regressor ``(n, nj, b)``."""
        return self.robot.base_regressor(np.atleast_2d(q), np.atleast_2d(qd), np.atleast_2d(qdd))

    def predict(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Computed joint torques ``(n, nj)``."""
        return self.regressor(q, qd, qdd) @ self.beta


def _rows(robot: Any, log: RobotLog, cfg: dict[str, Any]) -> tuple[NDArray[np.float64], ...]:
    log.check_joints(robot.joint_names)
    t, q, qd, qdd, tau = idim_signals(log, cfg["cutoff_hz"], cfg["order"], cfg["dt_s"])
    dt = float(t[1] - t[0])
    W = robot.base_regressor(q, qd, qdd)
    Wf, tau_f = parallel_decimate([W, tau], dt, cfg["decimate"], cfg["cutoff_hz"], cfg["order"])
    k = cfg["decimate"]
    return Wf, tau_f, W[::k], tau[::k], qd[::k], dt


def _validation(
    W: NDArray[np.float64],
    tau: NDArray[np.float64],
    beta: NDArray[np.float64],
    used: NDArray[np.bool_],
) -> ValidationResult:
    pred = W @ beta
    d = np.where(used, tau - pred, 0.0)
    n_used = used.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        rmse = np.sqrt(np.sum(d**2, axis=0) / n_used)
    return ValidationResult(
        rel_error=relative_errors(tau, pred, used),
        rmse=rmse,
        n_used=n_used.astype(np.int64),
        n_excluded=(used.shape[0] - n_used).astype(np.int64),
        tau=tau,
        tau_pred=pred,
        used=used,
    )


def identify_robot(
    robot: Any,
    log: RobotLog,
    *,
    method: str = "ls",
    cutoff_hz: float | None = 10.0,
    decimate: int = 10,
    order: int = 4,
    dt_s: float | None = None,
    weighting: str = "joint",
    velocity_threshold: float | ArrayLike = 0.0,
    lam: float = 1.0,
    P0: float = 1e8,
    pso: dict[str, Any] | None = None,
    seed: int | None = 0,
) -> IdentificationResult:
    """Identify the base parameters of ``robot`` from one joint log (IDIM-LS recipe).

    Parameters
    ----------
    robot : rplik.robots.SerialManipulator
        The model: kinematics, friction/drive terms (its inertial values are not used).
    log : RobotLog
        Joint positions and link-side torques; its joint count (and names, when it has
        them) must match the model's.
    method : {"ls", "rls", "rlspso", "rls-sqrt"}
        Estimator (see :func:`rplik.identification._linear.fit_linear`).
    cutoff_hz : float or None, default 10
        Low-pass cut-off of the positions and of the parallel filter, Hz. ``None``: the log's
        own ``qd``, ``qdd`` are used unfiltered (simulated logs).
    decimate : int, default 10
        Keep one sample in ``decimate`` after the parallel filter (1: no filtering).
    order : int, default 4
        Butterworth order.
    dt_s : float, optional
        Uniform grid interval, s (default: the log's median interval).
    weighting : {"joint", "none"}, default "joint"
        Per-joint weighting by the inverse noise level of a first LS pass, or none.
    velocity_threshold : float or array_like, default 0
        Rows with ``|qd_j|`` below it are left out (``sign`` ill-defined); 0 keeps all.
    lam, P0, pso, seed
        Settings of the recursive estimators.

    Returns
    -------
    IdentificationResult
        ``model`` is a :class:`RobotModel`; ``settings`` holds the recipe (reused by
        :func:`validate_robot`) and ``settings["base_parameters"]`` each base parameter's
        expression.

    Warns
    -----
    RplikWarning
        When a friction or rotor-inertia base parameter comes out negative, naming it with
        its standard deviation (:func:`identify_consistent` checks the link inertias too).

    Raises
    ------
    ShapeError
        If the log's joints do not match the model's (the message names the column).
    IdentifiabilityError
        If the log does not excite every base parameter (rank-deficient excitation).

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.identification import RobotLog, identify_robot, validate_robot
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.robots.tables import panda_dh
    >>> panda = SerialManipulator.from_dh(panda_dh(), "modified", drive_parameters=np.ones(21))
    >>> t = np.arange(0.0, 10.0, 0.01)
    >>> w = 2 * np.pi * 0.1 * np.arange(1, 8)  # one frequency per joint, rad/s
    >>> q, qd, qdd = np.sin(w * t[:, None]), w * np.cos(w * t[:, None]), -w**2 * np.sin(w * t[:, None])
    >>> log = RobotLog(t, q, panda.inverse_dynamics(q, qd, qdd), qd, qdd, source="sim")
    >>> res = identify_robot(panda, log, cutoff_hz=None, decimate=1, weighting="none")
    >>> bool(np.allclose(res.estimate, panda.base_parameters, atol=1e-8))
    True
    >>> bool(validate_robot(res, log).rel_error.max() < 1e-6)
    True
    """
    if weighting not in WEIGHTINGS:
        raise ParameterError(
            f"The 'weighting' parameter must be one of {list(WEIGHTINGS)}. Got {weighting!r}."
        )
    cfg = {
        "cutoff_hz": None if cutoff_hz is None else float(cutoff_hz),
        "decimate": int(decimate),
        "order": int(order),
        "dt_s": dt_s,
    }
    W, tau_f, W_raw, tau_raw, qd, dt = _rows(robot, log, cfg)
    names = tuple(robot.base_parameter_names)
    threshold = check_threshold(velocity_threshold, robot.n_joints, "identify_robot")
    mask = friction_mask(qd, threshold)
    extra: dict[str, Any] = {"weighting": weighting}
    weights = np.ones(robot.n_joints)
    if weighting == "joint":
        noise_std, weights = joint_weights(W, tau_f, mask, names)
        extra["noise_std"] = noise_std.tolist()
        extra["row_weights"] = weights.tolist()
    fit = fit_linear(
        W * weights[None, :, None],
        tau_f * weights,
        mask,
        names,
        method=method,
        lam=lam,
        P0=P0,
        pso=pso,
        seed=seed,
    )
    model = RobotModel(robot, fit.estimate)
    negative = _plain_problems(robot, fit.estimate, fit.std)
    if negative:
        warnings.warn(
            "Physically impossible estimate: " + "; ".join(negative) + ". Check its standard "
            "deviation, or use identify_consistent (which also checks every link's inertia).",
            RplikWarning,
            stacklevel=2,
        )
    settings = {
        "model": "serial",
        "robot": robot.name,
        "joints": list(robot.joint_names),
        "friction": list(robot.drive.terms),
        "source": log.source,
        **{k: v for k, v in cfg.items()},
        "dt_grid_s": dt,
        "base_parameters": dict(zip(names, robot.base.expressions, strict=True)),
        "rank_tolerance": robot.base.tolerance,
        **extra,
        **fit.settings,
    }
    return IdentificationResult.from_fit(
        fit,
        model=model,
        method=method,
        names=names,
        units=robot_units(robot),
        identification=_validation(W_raw, tau_raw, fit.estimate, mask),
        velocity_threshold=threshold,
        settings=settings,
    )


def validate_robot(
    result: IdentificationResult, log: RobotLog, beta: ArrayLike | None = None
) -> ValidationResult:
    """Errors of an identified robot on another log, with the identification's recipe.

    Parameters
    ----------
    result : IdentificationResult
        From :func:`identify_robot`.
    log : RobotLog
        The validation run.
    beta : array_like, optional
        Base parameters to use instead of ``result.estimate`` (e.g. consistent ones).

    Returns
    -------
    ValidationResult
        Per-joint relative errors and RMSE against the measured torques.

    Examples
    --------
    See :func:`identify_robot`:

    >>> from rplik.identification import validate_robot
    >>> callable(validate_robot)
    True
    """
    model = result.model
    cfg = {k: result.settings[k] for k in ("cutoff_hz", "decimate", "order", "dt_s")}
    _, _, W_raw, tau_raw, qd, _ = _rows(model.robot, log, cfg)
    mask = friction_mask(qd, result.velocity_threshold)
    b = model.beta if beta is None else np.asarray(beta, dtype=float)
    return _validation(W_raw, tau_raw, b, mask)
