"""The paper's Section 5, redone: inverse-kinematics identification of the RPP arm on a helix.

For each noise case the tip positions of the helix (the inputs) and the joint
values (the outputs, as encoders would measure them) are corrupted by seeded
noise; the three joints share one regressor row and are identified together by
LS, by RLS with the scalar P0 of an exhaustive search, and by RLS with the P0
diagonal tuned by PSO (RLSPSO). Each method's identified joint trajectory is
differentiated into speeds and accelerations, and turned into torques by the
correct dynamics and, beside them, by the paper's published Eq. 17-19.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rplik.exceptions import ParameterError
from rplik.filters import (
    PAPER_P0_GRID,
    PSOTunedRLS,
    RecursiveLeastSquares,
    make_estimator,
    search_scalar_p0,
)
from rplik.manipulator import CylindricalManipulator
from rplik.metrics import r2_score
from rplik.noise import NOISE_TARGETS, PAPER_NOISE_CASES, NoiseSpec, case_seed, measure
from rplik.preprocess import savgol_derivatives
from rplik.regressors import get_regressor
from rplik.reproduce.timing import Phases
from rplik.trajectory import HelixSpec, Trajectory, helix

__all__ = [
    "CaseResult",
    "ExperimentConfig",
    "ExperimentResult",
    "MethodResult",
    "run_experiment",
]

log = logging.getLogger(__name__)

METHODS = ("LS", "RLS", "RLSPSO")


@dataclass(frozen=True)
class ExperimentConfig:
    """Settings of the reproduction; every default is stated in the report.

    Parameters
    ----------
    trajectory : {"shipped", "generated"}
        ``"shipped"`` reads the noise-free helix from the shipped dataset ``helix``
        (paper geometry only); ``"generated"`` computes the helix of ``helix``.
    helix : HelixSpec
        The Cartesian helix when generated (the paper gives none of its dimensions).
    geometry : {"paper", "table2"}
        Kinematic geometry of the arm.
    regressor : str
        Regressor of the identification (default ``"affine"``: ``[Px, Py, Pz, 1]``).
    informed_regressor : str
        The physically informed regressor also reported (``"cylindrical"``).
    cases : tuple of (str, NoiseSpec)
        Noise cases by label; ``"noise-free"`` feeds Table 3 and ``"noisy"`` Table 4.
    noise_on : {"inputs", "outputs", "both"}
        Which measurements the noise corrupts: the tip positions, the joint values, or both.
    p0_grid : tuple of float
        The exhaustive-search grid of the scalar RLS initial covariance.
    pso_preset : {"paper", "stable"}
        PSO settings of RLSPSO.
    pso_particles, pso_iterations, pso_runs : int or None
        Overrides of the preset (``--quick`` uses small ones).
    savgol_window : float
        Length of the Savitzky-Golay (cubic) window that differentiates identified
        trajectories, s. 0.5 s keeps the noisy cases' torques meaningful (RMS error 1.4 N·m
        on joint 1 against 77 N·m with 0.1 s) and costs nothing noise-free on the default helix.
    seed : int
        Seed of every random choice (noise and swarm).

    Examples
    --------
    >>> config = ExperimentConfig.quick(seed=3)
    >>> config.helix.rate_hz, config.pso_particles, config.seed
    (100.0, 12, 3)
    >>> [label for label, _ in config.cases]
    ['noise-free', 'noisy', 'snr-10db', 'outliers']
    """

    trajectory: str = "shipped"
    helix: HelixSpec = field(default_factory=HelixSpec)
    geometry: str = "paper"
    regressor: str = "affine"
    informed_regressor: str = "cylindrical"
    cases: tuple[tuple[str, NoiseSpec], ...] = PAPER_NOISE_CASES
    noise_on: str = "both"
    p0_grid: tuple[float, ...] = tuple(PAPER_P0_GRID)
    pso_preset: str = "paper"
    pso_particles: int | None = None
    pso_iterations: int | None = None
    pso_runs: int | None = None
    savgol_window: float = 0.501
    seed: int = 0

    @classmethod
    def quick(cls, **overrides: object) -> ExperimentConfig:
        """A small configuration for tests and smoke runs (about a second)."""
        settings: dict[str, object] = {
            "trajectory": "generated",
            "helix": HelixSpec(rate_hz=100.0),
            "pso_particles": 12,
            "pso_iterations": 4,
            "pso_runs": 2,
            "p0_grid": tuple(PAPER_P0_GRID[::7]),
        }
        settings.update(overrides)
        return cls(**settings)  # type: ignore[arg-type]


@dataclass
class MethodResult:
    """One method on one noise case.

    Attributes
    ----------
    method : {"LS", "RLS", "RLSPSO"}
        The method.
    theta : numpy.ndarray, shape (M, 3)
        Final identified parameters, one column per joint.
    q_hat : numpy.ndarray, shape (n, 3)
        Identified joint trajectory (rad, m, m): the batch fit for LS, the one-step-ahead
        predictions for RLS and RLSPSO.
    r2 : numpy.ndarray, shape (3,)
        R² against the measured joint values (Eq. 29), dimensionless.
    r2_truth : numpy.ndarray, shape (3,)
        R² against the noise-free joint values.
    cost_s : float
        Wall-clock time of the whole method (search or swarm included), s.
    p0 : numpy.ndarray or None
        Diagonal of the initial covariance (RLS methods).
    pso_history : numpy.ndarray or None
        Best cost per iteration of the best swarm run (RLSPSO).
    p0_search : (numpy.ndarray, numpy.ndarray) or None
        Grid and costs of the scalar-P0 search (RLS).
    qd_hat, qdd_hat : numpy.ndarray or None
        Speeds (rad/s, m/s) and accelerations (rad/s², m/s²) of ``q_hat``, shape (n, 3).
    tau, tau_paper : numpy.ndarray or None
        Efforts of ``q_hat`` by the correct dynamics and by the paper's Eq. 17-19
        (N·m, N, N), shape (n, 3).

    Examples
    --------
    >>> from rplik.noise import NoiseSpec
    >>> from rplik.reproduce import ExperimentConfig, run_experiment
    >>> config = ExperimentConfig.quick(cases=(("noise-free", NoiseSpec("none")),))
    >>> result = run_experiment(config)
    >>> ls = result.cases["noise-free"].methods["LS"]
    >>> ls.theta.shape, ls.q_hat.shape == result.trajectory.q.shape, ls.tau.shape[1]
    ((4, 3), True, 3)
    """

    method: str
    theta: NDArray[np.float64]  # final parameters, (M, 3)
    q_hat: NDArray[np.float64]  # identified joint trajectory, (n, 3)
    r2: NDArray[np.float64]  # against the measured joint values (Eq. 29)
    r2_truth: NDArray[np.float64]  # against the noise-free joint values
    cost_s: float
    p0: NDArray[np.float64] | None = None  # diagonal of P0 (RLS methods)
    pso_history: NDArray[np.float64] | None = None  # best cost per iteration, best run
    p0_search: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None  # grid, costs
    qd_hat: NDArray[np.float64] | None = None
    qdd_hat: NDArray[np.float64] | None = None
    tau: NDArray[np.float64] | None = None  # correct dynamics
    tau_paper: NDArray[np.float64] | None = None  # Eq. 17-19 as published


@dataclass
class CaseResult:
    """All methods on one noise case.

    Attributes
    ----------
    label : str
        The case's label (``"noise-free"``, ``"noisy"``, ...).
    noise : NoiseSpec
        Its noise model.
    z_measured : numpy.ndarray, shape (n, 3)
        Measured joint values (rad, m, m).
    p_measured : numpy.ndarray, shape (n, 3)
        Measured tip positions, m.
    methods : dict of str to MethodResult
        ``"LS"``, ``"RLS"``, ``"RLSPSO"`` with the configured regressor.
    informed : dict of str to MethodResult
        ``"LS"`` and ``"RLS"`` with the physically informed regressor.

    Examples
    --------
    >>> from rplik.noise import NoiseSpec
    >>> from rplik.reproduce import ExperimentConfig, run_experiment
    >>> config = ExperimentConfig.quick(cases=(("noise-free", NoiseSpec("none")),))
    >>> result = run_experiment(config)
    >>> case = result.cases["noise-free"]
    >>> list(case.methods), list(case.informed)
    (['LS', 'RLS', 'RLSPSO'], ['LS', 'RLS'])
    """

    label: str
    noise: NoiseSpec
    z_measured: NDArray[np.float64]
    p_measured: NDArray[np.float64]
    methods: dict[str, MethodResult]
    informed: dict[str, MethodResult]


@dataclass
class ExperimentResult:
    """Everything the report, the tables and the figures need.

    Attributes
    ----------
    config : ExperimentConfig
        The settings.
    arm : CylindricalManipulator
        The arm.
    trajectory : Trajectory
        The exact helix.
    tau_true, tau_paper_true : numpy.ndarray, shape (n, 3)
        Efforts of the exact trajectory by the correct dynamics and by the paper's Eq. 17-19
        (N·m, N, N).
    cases : dict of str to CaseResult
        One entry per noise case.
    wall_s : float
        Wall-clock time of the whole run, s.
    phases : dict of str to float
        Its wall-clock time by phase, s: ``load`` (arm, trajectory, regressors), ``compile``
        (the kernels' first calls), ``LS``, ``RLS`` and ``RLSPSO`` (all cases), ``informed
        regressor`` (LS and RLS with it) and ``torques`` (differentiation and dynamics).

    Examples
    --------
    >>> from rplik.noise import NoiseSpec
    >>> from rplik.reproduce import ExperimentConfig, run_experiment
    >>> config = ExperimentConfig.quick(cases=(("noise-free", NoiseSpec("none")),))
    >>> result = run_experiment(config)
    >>> list(result.cases), result.tau_true.shape == result.trajectory.q.shape
    (['noise-free'], True)
    >>> [row["method"] for row in result.table("noise-free")]
    ['LS', 'RLS', 'RLSPSO']
    """

    config: ExperimentConfig
    arm: CylindricalManipulator
    trajectory: Trajectory
    tau_true: NDArray[np.float64]
    tau_paper_true: NDArray[np.float64]
    cases: dict[str, CaseResult]
    wall_s: float = 0.0
    phases: dict[str, float] = field(default_factory=dict)

    def table(self, label: str) -> list[dict[str, float | str]]:
        """Rows ``method, r2_joint1..3, cost_s`` of one case (Tables 3 and 4)."""
        rows = []
        for name, res in self.cases[label].methods.items():
            row: dict[str, float | str] = {"method": name}
            row.update({f"r2_joint{j + 1}": float(res.r2[j]) for j in range(3)})
            row["cost_s"] = res.cost_s
            rows.append(row)
        return rows


def _differentiate(q: NDArray[np.float64], dt: float, window_s: float) -> tuple[NDArray, NDArray]:
    """Speeds and accelerations of a sampled trajectory by Savitzky-Golay (cubic) filtering."""
    longest = len(q) if len(q) % 2 else len(q) - 1  # the window must be odd and fit the log
    window = min(max(5, round(window_s / dt) | 1), longest)
    _, qd, qdd = savgol_derivatives(q, dt, window, polyorder=3)
    return qd, qdd


def _identify(
    zs: NDArray[np.float64],
    hs: NDArray[np.float64],
    truth: NDArray[np.float64],
    config: ExperimentConfig,
    methods: tuple[str, ...],
    seed: np.random.SeedSequence,
    progress: Callable[[str, int, int], None] | None,
    phases: Phases,
    prefix: str = "",
) -> dict[str, MethodResult]:
    dim_x = hs.shape[1]

    def ls() -> tuple[NDArray[np.float64], NDArray[np.float64], dict[str, Any]]:
        est = make_estimator("ls", dim_x, 3, shared_regressor=True).fit(zs, hs)
        return est.x.copy(), hs @ est.x, {}

    def rls() -> tuple[NDArray[np.float64], NDArray[np.float64], dict[str, Any]]:
        search = search_scalar_p0(zs, hs, grid=config.p0_grid, shared_regressor=True)
        est = make_estimator("rls", dim_x, 3, P0=search.best_p0, shared_regressor=True)
        res = est.batch_filter(zs, hs)
        extra = {"p0": np.full(dim_x, search.best_p0), "p0_search": (search.grid, search.costs)}
        return est.x.copy(), res.z_pred, extra

    def rlspso() -> tuple[NDArray[np.float64], NDArray[np.float64], dict[str, Any]]:
        pso = {"preset": config.pso_preset, "n_particles": config.pso_particles}
        pso.update(iters=config.pso_iterations, n_runs=config.pso_runs)
        tuner = make_estimator(
            "rlspso", dim_x, 3, shared_regressor=True, pso=pso, seed=int(seed.generate_state(1)[0])
        )
        tuning = tuner.tune(zs, hs, progress=progress)
        res = tuner.batch_filter(zs, hs)
        extra = {"p0": tuning.P0_diag.copy(), "pso_history": np.asarray(tuning.cost_history)}
        return tuner.x.copy(), res.z_pred, extra

    out: dict[str, MethodResult] = {}
    for name, fit in (("LS", ls), ("RLS", rls), ("RLSPSO", rlspso)):
        if name not in methods:
            continue
        start = time.perf_counter()
        theta, q_hat, extra = fit()
        cost = time.perf_counter() - start
        out[name] = MethodResult(
            name, theta, q_hat, r2_score(zs, q_hat), r2_score(truth, q_hat), cost, **extra
        )
        phases.add(prefix or name, time.perf_counter() - start)
    return out


def run_experiment(
    config: ExperimentConfig | None = None,
    progress: Callable[[str, int, int], None] | None = None,
    on_case: Callable[[ExperimentResult, str], None] | None = None,
) -> ExperimentResult:
    """Run the whole reproduction.

    Parameters
    ----------
    config : ExperimentConfig, optional
        The settings (default: the paper's experiment as rplik reads it).
    progress : callable, optional
        ``progress(stage, done, total)`` is called as the swarm runs (the CLI
        draws a progress bar with it).
    on_case : callable, optional
        ``on_case(result, label)`` is called as soon as case ``label`` is done, with the
        result so far (the CLI draws that case's figures while the next case runs).

    Returns
    -------
    ExperimentResult
        Tables, identified trajectories, torques and costs. Every number except
        the costs is a function of ``config`` alone (``config.seed`` included).

    Examples
    --------
    >>> from rplik.noise import NoiseSpec
    >>> from rplik.reproduce import ExperimentConfig, run_experiment
    >>> config = ExperimentConfig.quick(cases=(("noise-free", NoiseSpec("none")),))
    >>> result = run_experiment(config)
    >>> again = run_experiment(config)
    >>> row = result.table("noise-free")[0]
    >>> row["method"], bool(row["r2_joint1"] == again.table("noise-free")[0]["r2_joint1"])
    ('LS', True)
    >>> sorted(result.phases)  # wall-clock seconds by phase
    ['LS', 'RLS', 'RLSPSO', 'compile', 'informed regressor', 'load', 'torques']
    """
    config = config if config is not None else ExperimentConfig()
    if config.noise_on not in NOISE_TARGETS:
        raise ParameterError(
            f"The 'noise_on' parameter of ExperimentConfig must be one of {list(NOISE_TARGETS)}. "
            f"Got {config.noise_on!r} instead."
        )
    started = time.perf_counter()
    phases = Phases()
    with phases("load"):
        arm = CylindricalManipulator(geometry=config.geometry)
        traj = _trajectory(config, arm)
        regressor = get_regressor(config.regressor, arm)
        informed = get_regressor(config.informed_regressor, arm)
        dt = float(traj.t[1] - traj.t[0])
    with phases("compile"):
        _warm_up()
    with phases("torques"):
        tau_true = arm.inverse_dynamics(traj.q, traj.qd, traj.qdd)
        tau_paper_true = arm.paper_torques(traj.q, traj.qd, traj.qdd)
    result = ExperimentResult(config, arm, traj, tau_true, tau_paper_true, {}, 0.0, phases.seconds)
    for label, noise in config.cases:
        noise_seed, pso_seed = case_seed(config.seed, label).spawn(2)
        rng = np.random.default_rng(noise_seed)
        p_meas, z_meas = measure(traj.p, traj.q, noise, config.noise_on, rng)
        stage = progress and (
            lambda done, total, _best, _l=label: progress(f"RLSPSO {_l}", done, total)
        )
        methods = _identify(
            z_meas, regressor(p_meas), traj.q, config, METHODS, pso_seed, stage, phases
        )
        with phases("torques"):
            for res in methods.values():
                res.qd_hat, res.qdd_hat = _differentiate(res.q_hat, dt, config.savgol_window)
                res.tau = arm.inverse_dynamics(res.q_hat, res.qd_hat, res.qdd_hat)
                res.tau_paper = arm.paper_torques(res.q_hat, res.qd_hat, res.qdd_hat)
        informed_methods = _identify(
            z_meas,
            informed(p_meas),
            traj.q,
            config,
            ("LS", "RLS"),
            pso_seed,
            None,
            phases,
            "informed regressor",
        )
        result.cases[label] = CaseResult(label, noise, z_meas, p_meas, methods, informed_methods)
        result.wall_s = time.perf_counter() - started
        log.info("case %s done", label)
        if on_case is not None:
            on_case(result, label)
    result.wall_s = time.perf_counter() - started
    return result


def _trajectory(config: ExperimentConfig, arm: CylindricalManipulator) -> Trajectory:
    """The noise-free trajectory: the shipped helix log, or a generated helix."""
    if config.trajectory == "generated":
        return helix(arm, config.helix)
    if config.trajectory != "shipped":
        raise ParameterError(
            "The 'trajectory' parameter of ExperimentConfig must be 'shipped' or 'generated'. "
            f"Got {config.trajectory!r} instead."
        )
    if config.geometry != "paper":
        raise ParameterError(
            "The shipped helix log is for the paper geometry; use trajectory='generated' "
            f"with geometry={config.geometry!r}."
        )
    from rplik.datasets import load_dataset

    return Trajectory.from_frame(load_dataset("helix"), arm)


def _warm_up() -> None:
    """Compile the estimators' kernels on a tiny problem so that costs exclude JIT time."""
    rng = np.random.default_rng(0)
    hs = rng.normal(size=(20, 4))
    zs = hs @ rng.normal(size=(4, 3))
    RecursiveLeastSquares(4, 3, shared_regressor=True).batch_filter(zs, hs)
    search_scalar_p0(zs, hs, grid=(1.0, 2.0), shared_regressor=True)
    PSOTunedRLS(4, 3, shared_regressor=True, n_particles=2, iters=1, n_runs=1, seed=0).tune(zs, hs)
