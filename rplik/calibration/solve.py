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

The standard deviations are ``sqrt(diag(s² (JᵀWJ)⁻¹))`` at the solution with
``s² = rᵀWr / (N - p)`` (``scale_covariance=True``) or ``s² = 1`` (the sigmas are known).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rplik._reduce import sum_of_squares, weighted_gram
from rplik._validation import check_choice
from rplik.calibration.identifiability import (
    Identifiability,
    check_pose_set,
    default_unknowns,
    identifiable_parameters,
    resolve_unknowns,
)
from rplik.calibration.measurements import Measurements
from rplik.calibration.model import CalibrationModel
from rplik.calibration.objective import check_sigma, pose_errors, residuals
from rplik.calibration.register import Frames, register_frames
from rplik.exceptions import ConvergenceError, DataFormatError, ParameterError

__all__ = ["LOSSES", "METHODS", "CalibrationResult", "calibrate", "frame_unknowns"]

#: Solvers: Levenberg-Marquardt, and the estimators on the linearised problem.
METHODS: tuple[str, ...] = ("lm", "ls", "rls", "rlspso", "rls-sqrt")

#: Robust losses of whole poses (``"linear"``: ordinary least squares).
LOSSES: tuple[str, ...] = ("linear", "huber", "soft_l1", "cauchy")

#: A pose whose robust weight ends below this is flagged as an outlier.
OUTLIER_WEIGHT = 0.5


@dataclass(frozen=True, eq=False)
class CalibrationResult:
    """A calibration: the estimated errors, their standard deviations, and how.

    Attributes
    ----------
    model : CalibrationModel
        The model the errors are relative to (nominal joints, the registered frames).
    delta : numpy.ndarray, shape (p,)
        Estimated errors of every parameter (0 for those not estimated).
    std : numpy.ndarray, shape (p,)
        Their standard deviations (NaN for those not estimated).
    covariance : numpy.ndarray, shape (k, k)
        Covariance of the ``k`` estimated errors (in the order of ``identifiability.kept``).
    identifiability : Identifiability
        Which parameters were estimated and why the others were not.
    measurements : Measurements
        The data it was fitted to.
    pose_weights : numpy.ndarray, shape (n,)
        Robust weight of each pose (ones for ``loss="linear"``).
    outliers : tuple of int
        Rows (in ``measurements.source``) of the poses the robust loss flagged.
    variance_factor : float
        ``s²`` of the covariance.
    settings : dict
        Method, loss, sigmas, iterations, cost and the other settings.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.calibration import calibrate, simulate_measurements, CalibrationModel
    >>> ur10 = SerialManipulator.from_urdf("ur10")
    >>> model = CalibrationModel(ur10)
    >>> truth = np.zeros(len(model.names)); truth[model.index("elbow_joint.offset")] = 0.01
    >>> q = np.random.default_rng(1).uniform(-2, 2, (20, 6))
    >>> meas = simulate_measurements(model, truth, q, "pose")
    >>> res = calibrate(ur10, meas)
    >>> round(float(res.value("elbow_joint.offset")), 9)
    0.01
    """

    model: CalibrationModel
    delta: NDArray[np.float64]
    std: NDArray[np.float64]
    covariance: NDArray[np.float64]
    identifiability: Identifiability
    measurements: Measurements
    pose_weights: NDArray[np.float64]
    outliers: tuple[int, ...]
    variance_factor: float
    settings: dict[str, Any] = field(default_factory=dict)

    @property
    def names(self) -> tuple[str, ...]:
        """The model's parameter names."""
        return self.model.names

    @property
    def values(self) -> NDArray[np.float64]:
        """Calibrated values ``nominal + delta`` of every parameter."""
        return self.model.nominal + self.delta

    def value(self, name: str) -> float:
        """The estimated error of one parameter (its unit)."""
        return float(self.delta[self.model.index(name)])

    def errors(
        self, meas: Measurements | None = None
    ) -> tuple[NDArray[np.float64] | None, NDArray[np.float64] | None]:
        """Per-pose position (m) and orientation (rad) errors on ``meas`` (default: the fit's).

        See :func:`rplik.calibration.pose_errors`.
        """
        return pose_errors(self.model, self.measurements if meas is None else meas, self.delta)

    def table(self) -> list[dict[str, Any]]:
        """One row per parameter: name, group, unit, nominal, error, value, std, status."""
        ident = self.identifiability
        out = []
        for i, p in enumerate(self.model.parameters):
            if p.name in ident.kept:
                status = "estimated"
            elif p.name in ident.dropped:
                status = ident.dropped[p.name]
            else:
                status = "fixed (not asked for)"
            out.append(
                {
                    "name": p.name,
                    "group": p.group,
                    "unit": p.unit,
                    "nominal": p.nominal,
                    "error": float(self.delta[i]),
                    "value": float(p.nominal + self.delta[i]),
                    "std": float(self.std[i]),
                    "status": status,
                }
            )
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form: parameters with std, identifiability, frames, outliers, settings."""
        placements = self.model.placements(self.delta)
        return {
            "parameters": [
                {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in r.items()}
                for r in self.table()
                if r["status"] == "estimated"
            ],
            "identifiability": self.identifiability.to_dict(),
            "frames": {
                "base": placements["base"].tolist(),
                "tool": placements["tool"].tolist(),
                "markers": placements["markers"].tolist(),
            },
            "outlier_rows": list(self.outliers),
            "pose_weights": self.pose_weights.tolist(),
            "variance_factor": self.variance_factor,
            "settings": self.settings,
        }


def frame_unknowns(unknowns: Sequence[str]) -> tuple[str, ...]:
    """The frame entries of ``unknowns`` (``base``, ``tool``, ``markers``, ``planes``).

    The "before" model of a calibration: the nominal joints with these frames fitted.

    Parameters
    ----------
    unknowns : sequence of str
        A calibration's unknowns.

    Returns
    -------
    tuple of str

    Examples
    --------
    >>> frame_unknowns(["joints", "base", "tool"])
    ('base', 'tool')
    """
    words = [u.strip() for u in unknowns.split(",")] if isinstance(unknowns, str) else unknowns
    frames = ("base", "tool", "markers", "planes")
    prefixes = ("base.", "tool.", "marker", "plane")
    return tuple(w for w in words if w in frames or w.startswith(prefixes))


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
    for _round in range(max_iterations if loss != "linear" else 1):
        delta, info = _solve(
            model,
            meas,
            s,
            kept,
            delta,
            weights,
            method,
            max_iterations,
            seed,
            P0,
            pso,
            info.get("P0_tuned"),
        )
        if loss == "linear":
            break
        new = _pose_weights(model, meas, s, delta, loss, loss_scale)
        if np.max(np.abs(new - weights)) < 1e-6:
            weights = new
            break
        weights = new
    res = residuals(model, meas, delta, s)
    assert res.J is not None
    rw = np.sqrt(weights[res.pose])
    Jw = res.J[:, kept] * rw[:, None]
    dof = res.r.size - kept.size
    s2 = sum_of_squares(res.r * rw) / dof if (scale_covariance and dof > 0) else 1.0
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
        "cost": 0.5 * sum_of_squares(res.r * rw),
        "n_residuals": int(res.r.size),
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


def _solve(
    model: CalibrationModel,
    meas: Measurements,
    s: dict[str, float],
    kept: NDArray[np.intp],
    delta0: NDArray[np.float64],
    weights: NDArray[np.float64],
    method: str,
    max_iterations: int,
    seed: int,
    P0: float,
    pso: dict[str, Any] | None,
    P0_tuned: NDArray[np.float64] | None,
) -> tuple[NDArray[np.float64], dict[str, Any]]:
    if method == "lm":
        return _levenberg_marquardt(model, meas, s, kept, delta0, weights)
    return _gauss_newton(
        model, meas, s, kept, delta0, weights, method, max_iterations, seed, P0, pso, P0_tuned
    )


def _levenberg_marquardt(
    model: CalibrationModel,
    meas: Measurements,
    s: dict[str, float],
    kept: NDArray[np.intp],
    delta0: NDArray[np.float64],
    weights: NDArray[np.float64],
) -> tuple[NDArray[np.float64], dict[str, Any]]:
    from scipy.optimize import least_squares

    cache: dict[str, Any] = {}

    def full(x: NDArray[np.float64]) -> NDArray[np.float64]:
        d = delta0.copy()
        d[kept] = x
        return d

    def evaluate(x: NDArray[np.float64]) -> Any:
        key = x.tobytes()
        if cache.get("key") != key:
            res = residuals(model, meas, full(x), s)
            rw = np.sqrt(weights[res.pose])
            assert res.J is not None
            cache.update(key=key, r=res.r * rw, J=res.J[:, kept] * rw[:, None])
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
    model: CalibrationModel,
    meas: Measurements,
    s: dict[str, float],
    kept: NDArray[np.intp],
    delta0: NDArray[np.float64],
    weights: NDArray[np.float64],
    method: str,
    max_iterations: int,
    seed: int,
    P0: float,
    pso: dict[str, Any] | None,
    P0_tuned: NDArray[np.float64] | None,
) -> tuple[NDArray[np.float64], dict[str, Any]]:
    from rplik.filters import make_estimator

    delta = delta0.copy()
    tuned = P0_tuned
    info: dict[str, Any] = {}
    iterations = 0
    for _ in range(max_iterations):
        iterations += 1
        res = residuals(model, meas, delta, s)
        assert res.J is not None
        rw = np.sqrt(weights[res.pose])
        H = res.J[:, kept] * rw[:, None]
        z = -res.r * rw
        scale = np.linalg.norm(H, axis=0)
        scale[scale == 0] = 1.0
        Hs = H / scale
        if method == "ls":
            est = make_estimator("ls", kept.size).fit(z, Hs)
        elif method == "rlspso" and tuned is None:
            est = make_estimator("rlspso", kept.size, P0=P0, pso=pso, seed=seed)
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
            f"The linearised {method} iterations did not converge in {max_iterations} steps."
        )
    info.update(iterations=iterations, P0_tuned=tuned)
    return delta, info
