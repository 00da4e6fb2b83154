"""The arm under adaptive computed torque: online identification inside the sampled loop.

:func:`simulate_adaptive` runs the reduced-drive plant (:mod:`rplik.ctrl.integrate`) under a
sampled-data controller of :mod:`rplik.ctrl.adaptive` that reads quantised encoders and filters
its own derivatives, in a :class:`~rplik.simulate.scenarios.Scenario` (payload pick-up,
friction drift, wrong initial model). ``adapt`` chooses the law:

- ``"rls"``: indirect adaptive computed torque, the base parameters identified online by an
  :class:`rplik.filters.RecursiveLeastSquares` with forgetting ``lam`` (or any estimator with
  the protocol, ``estimator=``), a change detector on its innovations;
- ``"slotine-li"``: the direct adaptive law of Slotine and Li;
- ``"none"``: the fixed model, same sensors and filters (the baseline).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._atomic import atomic_write, check_output_file
from rplik._validation import as_finite_array, check_choice, check_int, check_positive
from rplik.ctrl.adaptive import AdaptiveComputedTorque, AlarmEvent, SlotineLi
from rplik.ctrl.detect import ThresholdDetector
from rplik.ctrl.feedforward import feedforward_torque
from rplik.ctrl.integrate import ReducedLoop, integrate_sampled
from rplik.ctrl.pid import PidGains, design_gains
from rplik.ctrl.plant import JointDrives, PlantModel, default_drives
from rplik.ctrl.reference import ReferenceSpline
from rplik.ctrl.sensing import Sensing
from rplik.drives.foc import FocTuning
from rplik.exceptions import ParameterError, SimulationError
from rplik.filters import RecursiveLeastSquares
from rplik.manipulator import BASE_PARAMETER_NAMES, CylindricalManipulator
from rplik.noise import SensorNoise, sensor_readings
from rplik.simulate.result import SimulationResult, encoder_resolutions, log_metadata
from rplik.simulate.scenarios import Scenario

__all__ = ["ADAPT_LAWS", "AdaptiveResult", "default_detector", "rls_prior", "simulate_adaptive"]

#: Laws of :func:`simulate_adaptive`.
ADAPT_LAWS = ("rls", "slotine-li", "none")

ADAPTIVE_RK_STEP = 2.0
"""Largest Runge-Kutta step of the adaptive loop's plant, in units of ``1 / w_c``: one step
per hold at 1 kHz. On the 10 s helix it moves the positions by about 1.0e-7 rad or m from the
default ``0.5 / w_c`` integration, about 1 % of an encoder count (``tests/test_integrate_step.py``
bounds it at a tenth), for a fourth of the plant evaluations of the simulator's default
``0.5 / w_c``."""


def rls_prior(beta: NDArray[np.float64]) -> NDArray[np.float64]:
    """Diagonal ``P0`` of the online RLS: ``0.1 (0.5 |β| + floor)²`` per base parameter.

    The floors (``1`` for ZZR, MX3R, MZ3 in kg·m², kg·m; ``2`` kg for the masses; ``5`` and
    ``1`` for the viscous and Coulomb coefficients) let a parameter that the model says is zero
    move; the RLS weighs the efforts with unit noise, so ``P0`` is in (parameter / N)². It is
    also the covariance an alarm resets to (``docs/scripts/adaptive_study.py --p0-scale``
    compares scales).

    Parameters
    ----------
    beta : numpy.ndarray, shape (11,)
        The initial base parameters (SI units).

    Returns
    -------
    numpy.ndarray, shape (11,)
        The diagonal of ``P0``.

    Examples
    --------
    >>> rls_prior(np.zeros(11))[:4].tolist()
    [0.1, 0.1, 0.1, 0.4]
    """
    floor = np.array([1.0, 1.0, 1.0, 2.0, 2.0, 5.0, 5.0, 5.0, 1.0, 1.0, 1.0])
    return (0.5 * np.abs(beta) + floor) ** 2 * 0.1


def default_detector() -> ThresholdDetector:
    """The loop's change detector: ``ν > 25`` on 40 consecutive samples (40 ms at 1 kHz).

    For white innovations (3 degrees of freedom) ``P(χ²_3 > 25) = 1.6e-5`` per sample, so the
    white-noise ARL0 (:meth:`ThresholdDetector.arl0`) is beyond 10¹⁹⁰ samples; the filtered
    innovations of the loop are correlated over ~10 ms, and the 40-sample run is what keeps
    them from alarming (tests: no alarm in 10 seeded runs without a change).
    """
    return ThresholdDetector(25.0, count=40)


@dataclass(frozen=True)
class AdaptiveResult:
    """Outcome of :func:`simulate_adaptive`.

    Attributes
    ----------
    log : SimulationResult
        The encoder log and the true simulated signals (as :func:`rplik.simulate.simulate`).
    t_ctrl : numpy.ndarray, shape (m,)
        Controller sample times, s.
    theta : numpy.ndarray, shape (m, 11)
        The feedforward's base parameters at each controller sample (the estimate history).
    innovations : numpy.ndarray, shape (m, 3)
        The estimator's innovations (NaN without one), N·m, N, N.
    statistic : numpy.ndarray, shape (m,)
        The detector's statistic (NaN while it is not armed).
    events : list of AlarmEvent
        Alarms raised in the loop.
    true_theta : numpy.ndarray, shape (m, 11)
        The simulated arm's base parameters at each controller sample.
    metadata : dict
        The log's header (also in ``log.metadata``), with the law and the scenario.

    Examples
    --------
    >>> from rplik.trajectory import helix
    >>> tr = helix(duration=2.0, rate_hz=500.0, ramp=0.5)
    >>> res = simulate_adaptive(tr.t, tr.q, tr.qd, tr.qdd, adapt="none", rate_hz=500.0)
    >>> res.theta.shape, res.events, list(res.estimates_frame().columns[:2])
    ((1001, 11), [], ['ZZR_hat', 'MX3R_hat'])
    """

    log: SimulationResult
    t_ctrl: NDArray[np.float64]
    theta: NDArray[np.float64]
    innovations: NDArray[np.float64]
    statistic: NDArray[np.float64]
    events: list[AlarmEvent]
    true_theta: NDArray[np.float64]
    metadata: dict[str, Any] = field(default_factory=dict)

    def rms_error(self, t_from: float = -math.inf, t_to: float = math.inf) -> NDArray:
        """RMS tracking error per joint over ``t_from <= t <= t_to`` (rad, m, m)."""
        t = self.log.t
        sel = (t >= t_from) & (t <= t_to)
        return np.sqrt(np.mean(self.log.error[sel] ** 2, axis=0))

    def estimates_frame(self):  # type: ignore[no-untyped-def]
        """The estimate history as a DataFrame indexed by ``t_s`` (pandas imported here)."""
        import pandas as pd

        cols: dict[str, Any] = {
            f"{n}_hat": self.theta[:, i] for i, n in enumerate(BASE_PARAMETER_NAMES)
        }
        cols.update(
            {f"{n}_true": self.true_theta[:, i] for i, n in enumerate(BASE_PARAMETER_NAMES)}
        )
        for j in range(3):
            cols[f"innovation{j + 1}"] = self.innovations[:, j]
        cols["statistic"] = self.statistic
        alarm = np.zeros(self.t_ctrl.size, dtype=np.int64)
        for ev in self.events:
            alarm[ev.k] = 1
        cols["alarm"] = alarm
        return pd.DataFrame(cols, index=pd.Index(self.t_ctrl, name="t_s"))


def simulate_adaptive(
    t: ArrayLike,
    q_ref: ArrayLike,
    qd_ref: ArrayLike,
    qdd_ref: ArrayLike,
    *,
    adapt: str = "rls",
    scenario: Scenario | None = None,
    arm: CylindricalManipulator | None = None,
    drives: JointDrives | None = None,
    rate_hz: float = 1000.0,
    bandwidth: float = 2.0 * math.pi * 2.0,
    gains: PidGains | None = None,
    lam: float = 0.9995,
    P0: ArrayLike | None = None,
    estimator: object | None = None,
    detector: object | None = None,
    on_alarm: str = "reset",
    gamma: ArrayLike | None = None,
    filter_hz: float = 20.0,
    counts_per_rev: int = 8192,
    position_noise: float = 0.0,
    log_noise: SensorNoise | None = None,
    seed: int | None = None,
    extra_metadata: dict[str, Any] | None = None,
) -> AdaptiveResult:
    """Simulate the arm under adaptive (or fixed-model) computed torque, sampled at ``rate_hz``.

    Parameters
    ----------
    t : array_like, shape (n,)
        Log times, s (strictly increasing).
    q_ref, qd_ref, qdd_ref : array_like, shape (n, 3)
        Reference (rad, m; /s; /s²).
    adapt : {"rls", "slotine-li", "none"}
        The law (see the module's description).
    scenario : Scenario, optional
        What changes (default: nothing, exact model).
    arm : CylindricalManipulator, optional
        The simulated arm before any change (default ``CylindricalManipulator()``).
    drives : JointDrives, optional
        Motors and transmissions (known to the controller).
    rate_hz : float, default 1000
        Controller rate, Hz.
    bandwidth : float, optional
        PD design bandwidth, rad/s (:func:`rplik.ctrl.design_gains`).
    gains : PidGains, optional
        Explicit PD gains.
    lam : float, default 0.9995
        Forgetting factor of the RLS (memory ``1 / (1 - λ)`` samples: 2 s at 1 kHz).
    P0 : array_like, optional
        Initial covariance of the RLS (default :func:`rls_prior` of the initial model).
    estimator : estimator, optional
        Any rplik estimator for ``dim_x=11, dim_z=3`` instead of the RLS (``adapt="rls"``).
    detector : detector, optional
        Change detector (default :func:`default_detector`); ``adapt="rls"`` only.
    on_alarm : {"log", "reset", "forget"}, default "reset"
        What an alarm does to the estimator.
    gamma : array_like (11,) or float, optional
        Slotine-Li adaptation gains (default ``2 P0`` of :func:`rls_prior`, per second).
    filter_hz : float, default 20
        Bandwidth of the derivative filters, Hz.
    counts_per_rev : int, default 8192
        Encoder counts per motor revolution.
    position_noise : float, default 0
        Standard deviation of the position noise before quantisation, in counts.
    log_noise : rplik.noise.SensorNoise, optional
        Noise of the logged measurements (as in :func:`rplik.simulate.simulate`; default
        none). The controller's own encoders are ``counts_per_rev`` and ``position_noise``.
    seed : int, optional
        Seed of the position noise (and of the log's sensor model).
    extra_metadata : dict, optional
        Added to the log header.

    Returns
    -------
    AdaptiveResult

    Examples
    --------
    >>> from rplik.trajectory import helix
    >>> from rplik.simulate.scenarios import make_scenario
    >>> tr = helix(duration=2.0, rate_hz=500.0, ramp=0.5)
    >>> res = simulate_adaptive(tr.t, tr.q, tr.qd, tr.qdd, adapt="rls", rate_hz=500.0, seed=0,
    ...                         scenario=make_scenario("payload", duration=2.0))
    >>> res.theta.shape, res.log.metadata["scenario"]["kind"], res.log.metadata["adaptive"]["law"]
    ((1001, 11), 'payload', 'rls')
    """
    owner = "simulate_adaptive"
    tt = as_finite_array(t, "t", (None,), owner)
    n = tt.size
    if n < 2 or np.any(np.diff(tt) <= 0):
        raise ParameterError(f"The 't' argument of {owner} must hold at least 2 increasing times.")
    qr = as_finite_array(q_ref, "q_ref", (n, 3), owner)
    qdr = as_finite_array(qd_ref, "qd_ref", (n, 3), owner)
    qddr = as_finite_array(qdd_ref, "qdd_ref", (n, 3), owner)
    check_choice(adapt, "adapt", ADAPT_LAWS, owner)
    rate = check_positive(rate_hz, "rate_hz", owner)
    counts_per_rev = check_int(counts_per_rev, "counts_per_rev", owner, minimum=1)
    pos_noise = check_positive(position_noise, "position_noise", owner, strict=False)
    w_f = 2.0 * math.pi * check_positive(filter_hz, "filter_hz", owner)
    arm = CylindricalManipulator() if arm is None else arm
    drives = default_drives() if drives is None else drives
    scenario = Scenario("none") if scenario is None else scenario
    log_noise = SensorNoise() if log_noise is None else log_noise
    tuning = FocTuning()
    gains = design_gains(arm, drives, bandwidth=bandwidth) if gains is None else gains
    period = 1.0 / rate
    m = int(np.floor((tt[-1] - tt[0]) / period * (1.0 + 1e-12))) + 1
    t_ctrl = tt[0] + period * np.arange(m)
    ref_c = ReferenceSpline(tt, np.hstack([qr, qdr, qddr]))(t_ctrl)  # the samples at knots
    refs = (ref_c[:, 0:3], ref_c[:, 3:6], ref_c[:, 6:9])
    resolution = np.array([r.si_per_count for r in encoder_resolutions(drives, counts_per_rev)])
    rng = np.random.default_rng(seed)
    noise = rng.standard_normal((m, 3)) * pos_noise * resolution
    sensing = Sensing(resolution, noise, w_f, rate, qr[0])
    u0 = feedforward_torque(arm, drives, qr[0], np.zeros(3), np.zeros(3))
    theta0 = scenario.initial_model(arm)
    model = PlantModel(arm, drives)  # the controller's drives and geometry
    if adapt == "slotine-li":
        g = 2.0 * rls_prior(theta0) if gamma is None else gamma
        law: Any = SlotineLi(model, gains, sensing, refs, rate, theta0, u0, gamma=g)
    else:
        est = None
        if adapt == "rls":
            p0 = np.diag(rls_prior(theta0)) if P0 is None else P0
            est = estimator or RecursiveLeastSquares(11, 3, lam=lam, P0=p0)
        law = AdaptiveComputedTorque(
            model, gains, sensing, refs, rate, theta0, u0,
            estimator=est,
            detector=(detector or default_detector()) if est is not None else None,
            on_alarm=on_alarm,
        )  # fmt: skip
    loop = ReducedLoop(
        PlantModel(arm, drives), gains, tuning.current_bandwidth, tt, qr, qdr, 0 * qr
    )
    arms = _ScenarioPlants(scenario, arm, drives)

    def controller(k: int, t_k: float, q: NDArray, qd: NDArray) -> NDArray:
        loop.plant = arms.plant_at(t_k)
        return law(k, t_k, q, qd)

    x0 = np.concatenate([qr[0], qdr[0], u0])
    x, held = integrate_sampled(loop, controller, tt, x0, rate, ADAPTIVE_RK_STEP)
    if not np.all(np.isfinite(x)):
        raise SimulationError("The adaptive closed loop diverged (non-finite states).")
    q, qd, t_e = x[:, 0:3], x[:, 3:6], x[:, 6:9]
    qdd, tau = np.empty_like(q), np.empty_like(q)
    for plant, rows in arms.segments(tt):  # the plant that acted at each log time
        qdd[rows], tau[rows] = plant.accelerations_and_torques(q[rows], qd[rows], t_e[rows])
    k_t = np.array([tuning.gains(mm)["k_t"] for mm in drives.motors])
    i_q = t_e / k_t
    readings = sensor_readings(
        q, qd, qdd, tau, i_q, encoder_resolutions(drives, counts_per_rev), log_noise,
        np.random.default_rng(seed),
    )  # fmt: skip
    true_theta = np.stack([arms.arm_at(tk).base_parameters for tk in t_ctrl])
    extra = {
        "adaptive": {
            "law": adapt,
            "lam": lam if adapt == "rls" and estimator is None else None,
            "estimator": repr(law.estimator) if adapt == "rls" else None,
            "detector": repr(getattr(law, "detector", None)),
            "on_alarm": on_alarm if adapt == "rls" else None,
            "filter_hz": filter_hz,
            "position_noise_counts": pos_noise,
            "alarms_s": [ev.t for ev in getattr(law, "events", [])],
        },
        "scenario": scenario.describe(),
        **(extra_metadata or {}),
    }
    meta = log_metadata(
        drives=drives, gains=gains, tuning=tuning, k_t=k_t, counts_per_rev=counts_per_rev,
        controller=f"adaptive computed torque ({adapt}) + pd", drive="reduced",
        controller_rate_hz=rate, t=tt, seed=seed, noise=log_noise, extra=extra,
    )  # fmt: skip
    log = SimulationResult(
        t=tt, q=q, qd=qd, qdd=qdd, q_ref=qr, qd_ref=qdr, qdd_ref=qddr, tau=tau, T_e=t_e,
        T_cmd=held, i_q=i_q, counts=readings.counts, q_meas=readings.q, qd_meas=readings.qd,
        qdd_meas=readings.qdd, tau_meas=readings.tau, i_meas=readings.current, metadata=meta,
    )  # fmt: skip
    nan3 = np.full((m, 3), np.nan)
    return AdaptiveResult(
        log=log,
        t_ctrl=t_ctrl,
        theta=law.theta_history,
        innovations=getattr(law, "innovations", nan3),
        statistic=getattr(law, "statistic", np.full(m, np.nan)),
        events=list(getattr(law, "events", [])),
        true_theta=true_theta,
        metadata=meta,
    )


class _ScenarioPlants:
    """The simulated arm and its plant model at each time, built once per change."""

    def __init__(self, scenario: Scenario, arm: CylindricalManipulator, drives: JointDrives):
        self.scenario, self.arm, self.drives = scenario, arm, drives
        self._plants: dict[int, PlantModel] = {}

    def arm_at(self, t: float) -> CylindricalManipulator:
        return self.scenario.arm_at(self.arm, t)

    def plant_at(self, t: float) -> PlantModel:
        a = self.arm_at(t)
        key = id(a)
        if key not in self._plants:
            self._plants[key] = PlantModel(a, self.drives)
        return self._plants[key]

    def segments(self, t: NDArray[np.float64]) -> list[tuple[PlantModel, slice]]:
        """``(plant, rows)`` of each run of times ``t`` under one plant (the arm is piecewise
        constant in time), in order."""
        plants = [self.plant_at(tk) for tk in t]
        out, start = [], 0
        for i in range(1, len(plants) + 1):
            if i == len(plants) or plants[i] is not plants[start]:
                out.append((plants[start], slice(start, i)))
                start = i
        return out


def write_outputs(result: AdaptiveResult, log_path: Path, *, overwrite: bool = False) -> list[Path]:
    """Write the encoder log, the estimate history (``*_estimates.csv``) and two figures.

    Parameters
    ----------
    result : AdaptiveResult
        What :func:`simulate_adaptive` returned.
    log_path : pathlib.Path
        The encoder log's CSV; the other files take its stem.
    overwrite : bool, default False
        Replace existing files.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    from rplik.datasets import save_encoder_log

    log_path = Path(log_path)
    stem = log_path.with_suffix("")
    paths = [
        log_path,
        Path(f"{stem}_estimates.csv"),
        Path(f"{stem}_tracking.png"),
        Path(f"{stem}_estimates.png"),
    ]
    for p in paths:
        check_output_file(p, overwrite=overwrite, flag="--force")
    save_encoder_log(result.log.to_frame(), log_path, overwrite=overwrite)
    atomic_write(paths[1], result.estimates_frame().to_csv(), overwrite=overwrite)
    _plots(result, paths[2], paths[3], overwrite)
    return paths


def _plots(result: AdaptiveResult, tracking: Path, estimates: Path, overwrite: bool) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    units = ("rad", "m", "m")
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 6))
    for j, ax in enumerate(axes):
        ax.plot(result.log.t, result.log.error[:, j], lw=0.8)
        ax.set_ylabel(f"e{j + 1} [{units[j]}]")
        for ev in result.events:
            ax.axvline(ev.t, color="r", ls="--", lw=0.8)
    axes[0].set_title("tracking error (dashed: alarms)")
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    atomic_write(tracking, lambda fh: fig.savefig(fh, format="png", dpi=100), overwrite=overwrite)
    plt.close(fig)
    fig, axes = plt.subplots(5, 1, sharex=True, figsize=(8, 8))
    for i, ax in enumerate(axes):
        ax.plot(result.t_ctrl, result.theta[:, i], lw=0.8, label="estimate")
        ax.plot(result.t_ctrl, result.true_theta[:, i], "k--", lw=0.8, label="true")
        ax.set_ylabel(BASE_PARAMETER_NAMES[i])
    axes[0].legend(loc="upper right")
    axes[0].set_title("rigid-body base parameters")
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    atomic_write(estimates, lambda fh: fig.savefig(fh, format="png", dpi=100), overwrite=overwrite)
    plt.close(fig)
