r"""Calibrate: estimate the identifiable kinematic errors from measurements.

:func:`calibrate` builds the model, finds the frames in closed form
(:mod:`rplik.calibration.register`), selects the identifiable parameters
(:mod:`rplik.calibration.identifiability`), checks that the poses determine them, and solves

* ``method="lm"``: Levenberg-Marquardt on the full nonlinear problem
  (:func:`scipy.optimize.least_squares` with ``method="lm"`` and the analytic Jacobian of
  :func:`rplik.calibration.objective.residuals`);
* ``method="ls"``, ``"rls"``, ``"rlspso"``, ``"rls-sqrt"``: Gauss-Newton on the linearised
  problem, each step ``J Δ = -r`` solved by the estimator
  :func:`rplik.filters.make_estimator` names (one residual row per sample, columns scaled to
  unit norm; RLSPSO tunes ``P0`` on the first linearisation and keeps it). A recursive
  estimator's prior is centred on the current estimate, so the iterations converge to the
  least-squares solution whatever ``P0``.

A robust ``loss`` (``"huber"``, ``"soft_l1"``, ``"cauchy"``) reweights whole poses by
iteratively reweighted least squares: a pose's score is the RMS of its weighted residuals
divided by the median score, ``s = (score / loss_scale)²``, its weight ``ρ'(s)`` (scipy's
definitions of ρ); a pose whose final weight is below 0.5 -- the loss gives it less than half
an inlier's say -- is flagged as an outlier.

The result is a :class:`~rplik.calibration.result.CalibrationResult`. The standard deviations
are ``sqrt(diag(s² (JᵀWJ)⁻¹))`` at the solution with ``s² = rᵀWr / (N - p)``
(``scale_covariance=True``) or ``s² = 1`` (the sigmas are known).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rplik._reduce import sum_of_squares, weighted_gram
from rplik._validation import check_choice
from rplik.calibration.identifiability import (
    Identifiability,
    check_pose_set,
    identifiable_parameters,
)
from rplik.calibration.measurements import Measurements
from rplik.calibration.model import CalibrationModel
from rplik.calibration.objective import check_sigma, residuals
from rplik.calibration.register import Frames, register_frames
from rplik.calibration.result import CalibrationResult
from rplik.calibration.unknowns import default_unknowns, resolve_unknowns
from rplik.calibration.unknowns import frame_unknowns as frame_unknowns  # its old import path
from rplik.exceptions import ConvergenceError, DataFormatError, ParameterError

__all__ = ["LOSSES", "METHODS", "calibrate"]

#: Solvers: Levenberg-Marquardt, and the estimators on the linearised problem.
METHODS: tuple[str, ...] = ("lm", "ls", "rls", "rlspso", "rls-sqrt")

#: Robust losses of whole poses (``"linear"``: ordinary least squares).
LOSSES: tuple[str, ...] = ("linear", "huber", "soft_l1", "cauchy")

#: A pose whose robust weight ends below this is flagged as an outlier.
OUTLIER_WEIGHT = 0.5


def _check_joints(model: CalibrationModel, meas: Measurements) -> None:
    if tuple(meas.joint_names) == tuple(model.joint_names):
        return
    raise DataFormatError(
        f"{meas.source}: the joint columns ({', '.join(meas.joint_names)}; "
        f"{len(meas.joint_names)}) do not match the model's joints "
        f"({', '.join(model.joint_names)}; {len(model.joint_names)})."
    )


def _initial_model(
    robot: Any,
    meas: Measurements,
    convention: str,
    frames: Frames | None,
    register: bool,
    selected: Sequence[str],
) -> CalibrationModel:
    markers = max(meas.n_markers, 1)
    model = CalibrationModel(robot, convention=convention, markers=markers, planes=meas.n_planes)
    _check_joints(model, meas)
    if frames is not None:
        return CalibrationModel(
            robot,
            convention=convention,
            base=frames.base,
            tool=frames.tool,
            markers=frames.markers,
            planes=frames.planes if len(frames.planes) else None,
        )
    if not register:
        return model
    groups = {model.groups[model.index(n)] for n in selected}
    fr = register_frames(
        model,
        meas,
        base="base" in groups,
        tool="tool" in groups,
        markers="marker" in groups,
        planes="plane" in groups,
    )
    return CalibrationModel(
        robot,
        convention=convention,
        base=fr.base,
        tool=fr.tool,
        markers=fr.markers,
        planes=fr.planes if len(fr.planes) else None,
    )


def calibrate(
    robot: Any,
    meas: Measurements,
    *,
    unknowns: Sequence[str] | None = None,
    method: str = "lm",
    sigma: Mapping[str, float] | None = None,
    loss: str = "linear",
    loss_scale: float = 3.0,
    convention: str = "auto",
    register: bool = True,
    frames: Frames | None = None,
    identifiability: Identifiability | None = None,
    tolerance: float = 1e-8,
    n_random: int = 100,
    seed: int = 0,
    scale_covariance: bool = True,
    max_iterations: int = 200,
    P0: float = 1e8,
    pso: dict[str, Any] | None = None,
) -> CalibrationResult:
    """Calibrate ``robot`` from ``meas``: the identifiable errors, their std, the outliers.

    Parameters
    ----------
    robot : SerialManipulator
        The nominal robot.
    meas : Measurements
        Poses and what was measured (its joint names must be the robot's).
    unknowns : sequence of str, optional
        What to estimate (aliases ``joints``, ``offsets``, ``geometry``, ``base``, ``tool``,
        ``markers``, ``planes``, glob patterns, names: see
        :func:`rplik.calibration.identifiability.resolve_unknowns`); default
        :func:`rplik.calibration.default_unknowns`.
    method : {"lm", "ls", "rls", "rlspso", "rls-sqrt"}, default "lm"
        Solver (module docstring).
    sigma : mapping, optional
        Standard deviation of each measurement kind: ``position`` (m), ``orientation``
        (rad), ``plane`` (m); default 1 mm, 1 mrad, 1 mm. They weight the kinds.
    loss : {"linear", "huber", "soft_l1", "cauchy"}, default "linear"
        Robust loss of whole poses.
    loss_scale : float, default 3.0
        Where the robust loss bends, in medians of the poses' RMS residuals.
    convention : {"auto", "origin", "dh"}
        Parametrisation of the joints (:class:`~rplik.calibration.CalibrationModel`).
    register : bool, default True
        Start from the frames that fit the data in closed form (the unknown ones).
    frames : Frames, optional
        Start from these frames instead (no registration).
    identifiability : Identifiability, optional
        Reuse an analysis (e.g. across the folds of a cross-validation) instead of making one.
    tolerance : float, default 1e-8
        Identifiability threshold on ``|R_kk|``.
    n_random : int, default 100
        Random configurations of the structural identifiability analysis.
    seed : int, default 0
        Seed of those configurations and of the swarm (``rlspso``).
    scale_covariance : bool, default True
        Scale the covariance by the residuals' variance factor (False: the sigmas are the
        true standard deviations).
    max_iterations : int, default 200
        Iterations of the linearised solvers and of the robust reweighting; LM gets
        ``100 (k + 1)`` evaluations.
    P0 : float, default 1e8
        Initial covariance of the recursive estimators (on unit-scaled columns).
    pso : dict, optional
        Swarm settings of ``rlspso`` (:func:`rplik.filters.make_estimator`).

    Returns
    -------
    CalibrationResult

    Raises
    ------
    DataFormatError
        If the joint names of ``meas`` are not the robot's, or the poses do not determine
        the identifiable parameters (naming the file, the parameters and constant joints).
    ParameterError
        If a parameter named in ``unknowns`` cannot be identified, or a setting is invalid.
    ConvergenceError
        If the solver does not converge.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.calibration import CalibrationModel, calibrate, simulate_measurements
    >>> ur10 = SerialManipulator.from_urdf("ur10")
    >>> model = CalibrationModel(ur10)
    >>> truth = np.zeros(len(model.names)); truth[model.index("wrist_1_joint.offset")] = 2e-3
    >>> q = np.random.default_rng(0).uniform(-2, 2, (30, 6))
    >>> res = calibrate(ur10, simulate_measurements(model, truth, q, "pose"))
    >>> len(res.identifiability.kept), abs(res.value("wrist_1_joint.offset") - 2e-3) < 1e-9
    (30, True)
    """
    owner = "calibrate"
    check_choice(method, "method", METHODS, owner)
    check_choice(loss, "loss", LOSSES, owner)
    if not (loss_scale > 0 and math.isfinite(loss_scale)):
        raise ParameterError(f"The 'loss_scale' parameter of {owner} must be positive.")
    s = check_sigma(sigma, owner)
    words = default_unknowns(meas) if unknowns is None else unknowns
    probe = CalibrationModel(
        robot, convention=convention, markers=max(meas.n_markers, 1), planes=meas.n_planes
    )
    _check_joints(probe, meas)
    selected_idx, _ = resolve_unknowns(probe, words)
    model = _initial_model(
        robot, meas, convention, frames, register, [probe.names[i] for i in selected_idx]
    )
    if identifiability is None:
        identifiability = identifiable_parameters(
            model, meas, words, sigma=s, n_random=n_random, seed=seed, tolerance=tolerance
        )
    ident = identifiability
    check_pose_set(model, meas, ident, sigma=s)
    kept = np.array([model.index(n) for n in ident.kept], dtype=np.intp)
    p = len(model.names)
    weights = np.ones(meas.n_poses)
    delta = np.zeros(p)
    info: dict[str, Any] = {}
    solver = _Linearised(method, max_iterations, seed, P0, pso)
    for _round in range(max_iterations if loss != "linear" else 1):
        delta, info = _solve(
            _Problem(model, meas, s, kept, weights), delta, solver, info.get("P0_tuned")
        )
        if loss == "linear":
            break
        new = _pose_weights(model, meas, s, delta, loss, loss_scale)
        if np.max(np.abs(new - weights)) < 1e-6:
            weights = new
            break
        weights = new
    rw_r, Jw = _Problem(model, meas, s, kept, weights).weighted(delta)
    dof = rw_r.size - kept.size
    s2 = sum_of_squares(rw_r) / dof if (scale_covariance and dof > 0) else 1.0
    gram = weighted_gram(Jw, np.ones(Jw.shape[0]))
    try:
        cov = s2 * np.linalg.inv(gram)
    except np.linalg.LinAlgError as exc:  # pragma: no cover - excluded by check_pose_set
        raise ConvergenceError(f"The normal matrix is singular at the solution: {exc}") from exc
    std = np.full(p, np.nan)
    std[kept] = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    outliers = tuple(int(r) for r in meas.rows[weights < OUTLIER_WEIGHT])
    settings = {
        "method": method,
        "loss": loss,
        "loss_scale": loss_scale,
        "sigma": s,
        "unknowns": list(words) if not isinstance(words, str) else [words],
        "convention": model.convention,
        "register": register and frames is None,
        "tolerance": tolerance,
        "scale_covariance": scale_covariance,
        "cost": 0.5 * sum_of_squares(rw_r),
        "n_residuals": int(rw_r.size),
        "n_poses": meas.n_poses,
        "source": meas.source,
        **{k: v for k, v in info.items() if k != "P0_tuned"},
    }
    return CalibrationResult(
        model=model,
        delta=delta,
        std=std,
        covariance=cov,
        identifiability=ident,
        measurements=meas,
        pose_weights=weights,
        outliers=outliers,
        variance_factor=float(s2),
        settings=settings,
    )


def _pose_weights(
    model: CalibrationModel,
    meas: Measurements,
    s: dict[str, float],
    delta: NDArray[np.float64],
    loss: str,
    scale: float,
) -> NDArray[np.float64]:
    """IRLS weights ``ρ'((score / (scale * median score))²)`` of the poses."""
    r = residuals(model, meas, delta, s, jacobian=False)
    n = meas.n_poses
    ss = np.bincount(r.pose, weights=r.r**2, minlength=n)
    cnt = np.bincount(r.pose, minlength=n)
    score = np.sqrt(ss / np.maximum(cnt, 1))
    med = float(np.median(score))
    if med <= 0:
        return np.ones(n)
    z = (score / (scale * med)) ** 2
    if loss == "huber":
        return np.where(z <= 1, 1.0, 1.0 / np.sqrt(np.maximum(z, 1.0)))
    if loss == "soft_l1":
        return 1.0 / np.sqrt(1.0 + z)
    return 1.0 / (1.0 + z)


@dataclass(frozen=True)
class _Problem:
    """One weighted least-squares round: the residuals of ``meas`` in the kept unknowns."""

    model: CalibrationModel
    meas: Measurements
    s: dict[str, float]
    kept: NDArray[np.intp]
    weights: NDArray[np.float64]

    def weighted(
        self, delta: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The residuals and their Jacobian in the kept unknowns, each row times ``√w`` of its pose."""
        res = residuals(self.model, self.meas, delta, self.s)
        assert res.J is not None
        rw = np.sqrt(self.weights[res.pose])
        return res.r * rw, res.J[:, self.kept] * rw[:, None]


@dataclass(frozen=True)
class _Linearised:
    """The settings of the Gauss-Newton iterations on the linearised problem."""

    method: str
    max_iterations: int
    seed: int
    P0: float
    pso: dict[str, Any] | None


def _solve(
    problem: _Problem,
    delta0: NDArray[np.float64],
    solver: _Linearised,
    P0_tuned: NDArray[np.float64] | None,
) -> tuple[NDArray[np.float64], dict[str, Any]]:
    if solver.method == "lm":
        return _levenberg_marquardt(problem, delta0)
    return _gauss_newton(problem, delta0, solver, P0_tuned)


def _levenberg_marquardt(
    problem: _Problem, delta0: NDArray[np.float64]
) -> tuple[NDArray[np.float64], dict[str, Any]]:
    from scipy.optimize import least_squares

    kept = problem.kept
    cache: dict[str, Any] = {}

    def full(x: NDArray[np.float64]) -> NDArray[np.float64]:
        d = delta0.copy()
        d[kept] = x
        return d

    def evaluate(x: NDArray[np.float64]) -> Any:
        key = x.tobytes()
        if cache.get("key") != key:
            r, J = problem.weighted(full(x))
            cache.update(key=key, r=r, J=J)
        return cache

    sol = least_squares(
        lambda x: evaluate(x)["r"],
        delta0[kept],
        jac=lambda x: evaluate(x)["J"],
        method="lm",
        x_scale="jac",
        ftol=1e-15,
        xtol=1e-15,
        gtol=1e-15,
        max_nfev=100 * (kept.size + 1),
    )
    if sol.status <= 0:
        raise ConvergenceError(f"Levenberg-Marquardt did not converge: {sol.message}")
    return full(sol.x), {"iterations": int(sol.nfev), "solver_message": str(sol.message)}


def _gauss_newton(
    problem: _Problem,
    delta0: NDArray[np.float64],
    solver: _Linearised,
    P0_tuned: NDArray[np.float64] | None,
) -> tuple[NDArray[np.float64], dict[str, Any]]:
    from rplik.filters import make_estimator

    kept = problem.kept
    method, P0 = solver.method, solver.P0
    delta = delta0.copy()
    tuned = P0_tuned
    info: dict[str, Any] = {}
    iterations = 0
    for _ in range(solver.max_iterations):
        iterations += 1
        r, H = problem.weighted(delta)
        z = -r
        scale = np.linalg.norm(H, axis=0)
        scale[scale == 0] = 1.0
        Hs = H / scale
        if method == "ls":
            est = make_estimator("ls", kept.size).fit(z, Hs)
        elif method == "rlspso" and tuned is None:
            est = make_estimator("rlspso", kept.size, P0=P0, pso=solver.pso, seed=solver.seed)
            tuning = est.tune(z, Hs)
            tuned = np.asarray(tuning.P0_diag, dtype=float)
            info["P0_diag"] = tuned.tolist()
            est.batch_filter(z, Hs)
        else:
            name = "rls" if method == "rlspso" else method
            est = make_estimator(name, kept.size, P0=tuned if tuned is not None else P0)
            est.batch_filter(z, Hs)
        step = np.asarray(est.x, dtype=float).reshape(-1) / scale
        delta[kept] += step
        if np.max(np.abs(step * scale)) < 1e-12 * max(
            1.0, float(np.abs(delta[kept] * scale).max())
        ):
            break
    else:
        raise ConvergenceError(
            f"The linearised {method} iterations did not converge in {solver.max_iterations} steps."
        )
    info.update(iterations=iterations, P0_tuned=tuned)
    return delta, info
