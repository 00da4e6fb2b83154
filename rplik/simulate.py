"""Closed-loop simulation of the RPP arm with its three induction-motor drives.

The loop (every block a python-control system, joined by :func:`control.interconnect`)::

    reference ──► computed torque (nlsys) ──┐
        │                                   + ──► drive_j (ss or FOC nlsys) ──► arm (nlsys)
        └──────► PD/PID (ss) ◄── q, q̇ ──────┘                                      │
                                  ▲───────────────────────────────────────────────┘

The default drive is the reduced linear model of the torque-controlled field-oriented
drive (first-order lag of the closed current loop, :func:`rplik.drives.reduced_torque_drive`);
``drive="foc"`` puts the full dq machine and its field-oriented controller in each joint
(slow: electrical time constants of milliseconds).  The controller sees the exact simulated
joint state; it is continuous-time, or with ``controller_rate_hz`` sampled at that rate with
its commands held between samples (zero-order hold).  Encoder quantisation and sensor noise
are applied to the logged measurements, from a seeded generator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import control
import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from rplik._validation import as_finite_array, check_positive
from rplik.ctrl.feedforward import computed_torque, feedforward_torque
from rplik.ctrl.pid import PidGains, design_gains, pid_controller
from rplik.ctrl.plant import (
    JointDrives,
    arm_plant,
    coulomb_smoothing_correction,
    joint_accelerations,
)
from rplik.datasets.units import EncoderResolution
from rplik.drives.foc import FocTuning, foc_drive, foc_initial_state
from rplik.drives.params import load_motor
from rplik.drives.reduced import reduced_torque_drive
from rplik.drives.transmission import default_transmissions
from rplik.exceptions import ParameterError, SimulationError
from rplik.manipulator import CylindricalManipulator

__all__ = [
    "LOG_COLUMNS",
    "SensorNoise",
    "SimulationResult",
    "closed_loop",
    "default_drives",
    "demo_helix",
    "simulate",
]

CONTROLLERS = ("ff+pd", "ff+pid", "pd", "pid")
DRIVES = ("reduced", "foc")

_UNIT_Q = ("rad", "m", "m")
_UNIT_QD = ("rad_s", "m_s", "m_s")
_UNIT_QDD = ("rad_s2", "m_s2", "m_s2")
LOG_COLUMNS = (
    [f"enc{j}_counts" for j in (1, 2, 3)]
    + [f"qd{j}_{u}" for j, u in zip((1, 2, 3), _UNIT_QD, strict=True)]
    + [f"qdd{j}_{u}" for j, u in zip((1, 2, 3), _UNIT_QDD, strict=True)]
    + ["tau1_Nm", "f2_N", "f3_N"]
    + [f"i{j}_A" for j in (1, 2, 3)]
    + [f"q{j}_ref_{u}" for j, u in zip((1, 2, 3), _UNIT_Q, strict=True)]
)
"""Columns of the written encoder log, after the time index ``t_s`` (the loader adds the
SI positions ``q1_rad, q2_m, q3_m`` from the counts)."""


def default_drives(motor: str = "Imc112M04", temperature_C: float = 95.0) -> JointDrives:
    """rplik's drive trains for the paper's arm: three equal motors, gear + two lead screws.

    The rotor friction ``B`` is set from the record's friction loss at rated speed
    (``B = P_friction / ω_rated²``) when the record has rated data.

    Parameters
    ----------
    motor : str, optional
        A :func:`rplik.drives.list_motors` name (default the 4 kW ``"Imc112M04"``).
    temperature_C : float, optional
        Winding temperature, degC (records without temperature data are used as stored).

    Returns
    -------
    JointDrives

    Examples
    --------
    >>> d = default_drives()
    >>> d.motors[0].name, round(d.motors[0].B, 5)
    ('Imc112M04', 0.00267)
    """
    m = load_motor(motor)
    if m.rated is not None:
        m = m.at_temperature(temperature_C)
        w = m.rated.n_rpm * 2.0 * math.pi / 60.0
        m = _replace(m, B=m.rated.P_friction_W / w**2)
    return JointDrives((m, m, m), default_transmissions())


def _replace(obj: Any, **changes: Any) -> Any:
    import dataclasses

    return dataclasses.replace(obj, **changes)


@dataclass(frozen=True)
class SensorNoise:
    """Standard deviations of the white Gaussian sensor noise (per joint or one for all).

    Parameters
    ----------
    position : float or array_like (3,)
        Added to the joint position before encoder quantisation, rad / m.
    velocity, acceleration : float or array_like (3,)
        Added to the logged joint velocities (rad/s, m/s) and accelerations (rad/s², m/s²).
    torque : float or array_like (3,)
        Added to the logged joint torque/forces, N·m / N.
    current : float or array_like (3,)
        Added to the logged motor currents, A.

    Examples
    --------
    >>> SensorNoise(current=0.05).current.tolist()
    [0.05, 0.05, 0.05]
    """

    position: Any = 0.0
    velocity: Any = 0.0
    acceleration: Any = 0.0
    torque: Any = 0.0
    current: Any = 0.0

    def __post_init__(self) -> None:
        for key in ("position", "velocity", "acceleration", "torque", "current"):
            val = np.broadcast_to(np.asarray(getattr(self, key), dtype=float), (3,)).copy()
            val = as_finite_array(val, key, (3,), "SensorNoise")
            if np.any(val < 0):
                raise ParameterError(
                    f"The '{key}' parameter of SensorNoise must be non-negative. "
                    f"Got {val.tolist()} instead."
                )
            val.setflags(write=False)
            object.__setattr__(self, key, val)


@dataclass(frozen=True)
class SimulationResult:
    """Outcome of :func:`simulate`; all arrays time-first ``(n_steps, 3)`` or ``(n_steps,)``.

    Attributes
    ----------
    t : numpy.ndarray, shape (n,)
        Sample times, s.
    q, qd, qdd : numpy.ndarray, shape (n, 3)
        Simulated joint motion (rad, m, m; /s; /s²).
    q_ref, qd_ref, qdd_ref : numpy.ndarray, shape (n, 3)
        The reference, same units.
    tau : numpy.ndarray, shape (n, 3)
        Joint torque/forces the transmissions apply to the arm (N·m, N, N).
    T_e, T_cmd : numpy.ndarray, shape (n, 3)
        Motor electromagnetic and commanded torques, N·m.
    i_q : numpy.ndarray, shape (n, 3)
        Torque-producing (q-axis) motor currents, A (dq amplitude).
    counts : numpy.ndarray of int64, shape (n, 3)
        Encoder counts on the motor shafts.
    q_meas, qd_meas, qdd_meas, tau_meas, i_meas : numpy.ndarray, shape (n, 3)
        The logged measurements (positions from the quantised counts; noise as configured).
    metadata : dict
        The log header (resolutions, torque constants, gains, seed, noise levels, drive model).
    system : control.InterconnectedSystem
        The closed loop that was simulated.

    Examples
    --------
    >>> t = np.linspace(0.0, 0.5, 51)
    >>> q = np.column_stack([0.2 * t**2, 0.3 + 0.1 * t**2, 0.4 + 0 * t])
    >>> qd = np.column_stack([0.4 * t, 0.2 * t, 0 * t])
    >>> qdd = np.column_stack([0.4 + 0 * t, 0.2 + 0 * t, 0 * t])
    >>> res = simulate(t, q, qd, qdd, seed=1)
    >>> res.q.shape, res.counts.dtype.name, res.rms_error().shape
    ((51, 3), 'int64', (3,))
    >>> list(res.to_frame().columns[:3])
    ['enc1_counts', 'enc2_counts', 'enc3_counts']
    """

    t: NDArray[np.float64]
    q: NDArray[np.float64]
    qd: NDArray[np.float64]
    qdd: NDArray[np.float64]
    q_ref: NDArray[np.float64]
    qd_ref: NDArray[np.float64]
    qdd_ref: NDArray[np.float64]
    tau: NDArray[np.float64]
    T_e: NDArray[np.float64]
    T_cmd: NDArray[np.float64]
    i_q: NDArray[np.float64]
    counts: NDArray[np.int64]
    q_meas: NDArray[np.float64]
    qd_meas: NDArray[np.float64]
    qdd_meas: NDArray[np.float64]
    tau_meas: NDArray[np.float64]
    i_meas: NDArray[np.float64]
    metadata: dict[str, Any] = field(default_factory=dict)
    system: Any = None

    @property
    def error(self) -> NDArray[np.float64]:
        """Tracking error ``q_ref - q`` (rad, m, m), shape (n, 3)."""
        return self.q_ref - self.q

    def rms_error(self) -> NDArray[np.float64]:
        """RMS tracking error per joint (rad, m, m), shape (3,)."""
        return np.sqrt(np.mean(self.error**2, axis=0))

    def to_frame(self) -> pd.DataFrame:
        """The encoder log as a DataFrame in the rplik.datasets schema.

        Indexed by ``t_s``; columns ``enc{j}_counts`` (int64, the positions: the loader turns
        them into ``q1_rad, q2_m, q3_m`` with the resolutions in ``attrs["joints"]``),
        velocities, accelerations, joint torque/forces, motor currents and the position
        reference; ``attrs`` holds the metadata.
        """
        cols: dict[str, Any] = {}
        for j in range(3):
            cols[f"enc{j + 1}_counts"] = self.counts[:, j]
        for j, u in enumerate(_UNIT_QD):
            cols[f"qd{j + 1}_{u}"] = self.qd_meas[:, j]
        for j, u in enumerate(_UNIT_QDD):
            cols[f"qdd{j + 1}_{u}"] = self.qdd_meas[:, j]
        for j, name in enumerate(("tau1_Nm", "f2_N", "f3_N")):
            cols[name] = self.tau_meas[:, j]
        for j in range(3):
            cols[f"i{j + 1}_A"] = self.i_meas[:, j]
        for j, u in enumerate(_UNIT_Q):
            cols[f"q{j + 1}_ref_{u}"] = self.q_ref[:, j]
        frame = pd.DataFrame(cols, index=pd.Index(self.t, name="t_s"))
        frame.attrs = dict(self.metadata)
        return frame

    def write_csv(self, path: str | Path) -> Path:
        """Write the encoder log with :func:`rplik.datasets.save_encoder_log`; returns the path.

        The file reads back with :func:`rplik.datasets.load_encoder_log`.
        """
        from rplik.datasets import save_encoder_log

        return save_encoder_log(self.to_frame(), path)


def closed_loop(
    arm: CylindricalManipulator,
    drives: JointDrives,
    gains: PidGains,
    *,
    feedforward: bool = True,
    drive: str = "reduced",
    tuning: FocTuning | None = None,
    ff_arm: CylindricalManipulator | None = None,
    include_friction: bool = True,
) -> control.InterconnectedSystem:
    """Build the closed loop of arm, drives, PD/PID and (optionally) computed torque.

    Parameters
    ----------
    arm : CylindricalManipulator
        The simulated arm.
    drives : JointDrives
        Motors and transmissions.
    gains : PidGains
        Feedback gains (motor side).
    feedforward : bool, optional
        Add computed-torque feedforward.
    drive : {"reduced", "foc"}
        Reduced linear drive (default) or full dq machine with field-oriented control.
    tuning : FocTuning, optional
        Drive gains.
    ff_arm : CylindricalManipulator, optional
        Model used by the feedforward (default: ``arm``, i.e. exact).
    include_friction : bool, optional
        Feedforward includes the arm's friction.

    Returns
    -------
    control.InterconnectedSystem
        Inputs ``q_ref1..3, qd_ref1..3`` [, ``qdd_ref1..3``]; outputs ``q1..3, qd1..3``
        (rad, m; /s), ``T_e1..3`` (N·m), ``i_q1..3`` (A).

    Examples
    --------
    >>> arm = CylindricalManipulator()
    >>> d = default_drives()
    >>> sys = closed_loop(arm, d, design_gains(arm, d))
    >>> sys.ninputs, sys.noutputs
    (9, 12)
    """
    if drive not in DRIVES:
        raise ParameterError(f"The 'drive' argument must be one of {DRIVES}. Got {drive!r}.")
    tuning = FocTuning() if tuning is None else tuning
    plant = arm_plant(arm, drives, name="arm")
    pid = pid_controller(gains, name="pid")
    systems: list[Any] = [plant, pid]
    conns: list[list[str]] = []
    for j in (1, 2, 3):
        m = drives.motors[j - 1]
        name = f"drive{j}"
        if drive == "reduced":
            systems.append(reduced_torque_drive(m, tuning, name=name))
        else:
            systems.append(foc_drive(m, tuning, mechanical=False, name=name))
            conns.append([f"{name}.omega_m", f"arm.omega_m{j}"])
        ref = [f"{name}.T_ref", f"pid.T_fb{j}"] + ([f"ff.T_ff{j}"] if feedforward else [])
        conns += [
            ref,
            [f"arm.T_e{j}", f"{name}.T_e"],
            [f"pid.q{j}", f"arm.q{j}"],
            [f"pid.qd{j}", f"arm.qd{j}"],
        ]
    inplist = [[f"pid.q_ref{j}"] for j in (1, 2, 3)] + [[f"pid.qd_ref{j}"] for j in (1, 2, 3)]
    inputs = [f"q_ref{j}" for j in (1, 2, 3)] + [f"qd_ref{j}" for j in (1, 2, 3)]
    if feedforward:
        ff = computed_torque(ff_arm or arm, drives, include_friction=include_friction, name="ff")
        systems.append(ff)
        for j in (1, 2, 3):
            inplist[j - 1].append(f"ff.q_ref{j}")
            inplist[j + 2].append(f"ff.qd_ref{j}")
        inplist += [[f"ff.qdd_ref{j}"] for j in (1, 2, 3)]
        inputs += [f"qdd_ref{j}" for j in (1, 2, 3)]
    outlist = (
        [f"arm.q{j}" for j in (1, 2, 3)]
        + [f"arm.qd{j}" for j in (1, 2, 3)]
        + [f"drive{j}.T_e" for j in (1, 2, 3)]
        + [f"drive{j}.i_sq" for j in (1, 2, 3)]
    )
    outputs = (
        [f"q{j}" for j in (1, 2, 3)]
        + [f"qd{j}" for j in (1, 2, 3)]
        + [f"T_e{j}" for j in (1, 2, 3)]
        + [f"i_q{j}" for j in (1, 2, 3)]
    )
    return control.interconnect(
        systems,
        connections=conns,
        inplist=inplist,
        inputs=inputs,
        outlist=outlist,
        outputs=outputs,
        ignore_outputs=_unused_outputs(drive),
        name="closed_loop",
    )


def _unused_outputs(drive: str) -> list[str]:
    if drive == "reduced":
        return [f"arm.omega_m{j}" for j in (1, 2, 3)]
    names = ("omega_m", "i_sd", "psi_rd", "psi_rq", "T_cmd", "v_sd", "v_sq")
    return [f"drive{j}.{n}" for j in (1, 2, 3) for n in names]


def _initial_state(sys, drives, tuning, drive, q0, qd0, t0_torque) -> NDArray[np.float64]:
    values: dict[str, float] = {}
    for j in range(3):
        values[f"arm_q{j + 1}"] = q0[j]
        values[f"arm_qd{j + 1}"] = qd0[j]
        values[f"drive{j + 1}_T_e"] = t0_torque[j]
        values[f"pid_xi{j + 1}"] = 0.0
        if drive == "foc":
            m = drives.motors[j]
            d = foc_drive(m, tuning, mechanical=False)
            x = foc_initial_state(d, m, tuning, omega_m=drives.ratio[j] * qd0[j], T_e=t0_torque[j])
            for label, val in zip(d.state_labels, x, strict=True):
                values[f"drive{j + 1}_{label}"] = val
    return np.array([values[s] for s in sys.state_labels])


def simulate(
    t: ArrayLike,
    q_ref: ArrayLike,
    qd_ref: ArrayLike,
    qdd_ref: ArrayLike,
    *,
    arm: CylindricalManipulator | None = None,
    drives: JointDrives | None = None,
    controller: str = "ff+pd",
    bandwidth: float = 2.0 * math.pi * 2.0,
    gains: PidGains | None = None,
    drive: str = "reduced",
    tuning: FocTuning | None = None,
    ff_arm: CylindricalManipulator | None = None,
    controller_rate_hz: float | None = None,
    counts_per_rev: int = 8192,
    noise: SensorNoise | None = None,
    seed: int | None = None,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    extra_metadata: dict[str, Any] | None = None,
) -> SimulationResult:
    """Simulate the arm with its drives following a joint reference and log the encoders.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, s (strictly increasing; the log is written at these times).
    q_ref, qd_ref, qdd_ref : array_like, shape (n, 3)
        Joint reference (rad, m, m), its velocity (/s) and acceleration (/s²).
    arm : CylindricalManipulator, optional
        The simulated arm (default ``CylindricalManipulator()``).
    drives : JointDrives, optional
        Motors and transmissions (default :func:`default_drives`).
    controller : {"ff+pd", "ff+pid", "pd", "pid"}
        Computed-torque feedforward plus PD/PID, or feedback alone.
    bandwidth : float, optional
        Feedback design bandwidth for :func:`rplik.ctrl.design_gains`, rad/s.
    gains : PidGains, optional
        Explicit gains (overrides ``bandwidth``).
    drive : {"reduced", "foc"}
        Reduced linear drive (default, fast) or full dq motor with FOC (slow).
    tuning : FocTuning, optional
        Drive gains.
    ff_arm : CylindricalManipulator, optional
        Model used by the feedforward (default: exact, ``arm``).
    controller_rate_hz : float, optional
        Run the PD/PID and the feedforward as a sampled-data controller at this rate, Hz
        (``drive="reduced"`` only). It samples the joint state every ``1 / rate`` s from
        ``t[0]``, computes the torque commands, and holds them (zero-order hold, no computation
        delay) until the next sample. The integral term accumulates ``e_k / rate``. Default:
        a continuous-time controller.
    counts_per_rev : int, optional
        Encoder counts per MOTOR revolution (after quadrature), default 8192.
    noise : SensorNoise, optional
        Sensor noise (default none).
    seed : int, optional
        Seed of the noise generator (same seed, same log).
    rtol, atol : float, optional
        Integrator tolerances.
    extra_metadata : dict, optional
        Added to the log header.

    Returns
    -------
    SimulationResult

    Raises
    ------
    ParameterError, ShapeError, NonFiniteError
        For bad arguments.
    SimulationError
        If the integrator fails.

    Notes
    -----
    The drives start holding the arm at rest on the reference (torque = the feedforward's
    value at ``t[0]``), as after releasing a brake.  ``qd``/``qdd``/``tau``/currents in the
    log are the simulated values plus the chosen noise; positions come from the counts.

    Examples
    --------
    >>> t = np.linspace(0.0, 0.5, 51)
    >>> q = np.column_stack([0.2 * t**2, 0.3 + 0.1 * t**2, 0.4 + 0 * t])
    >>> qd = np.column_stack([0.4 * t, 0.2 * t, 0 * t])
    >>> qdd = np.column_stack([0.4 + 0 * t, 0.2 + 0 * t, 0 * t])
    >>> res = simulate(t, q, qd, qdd, seed=1)
    >>> bool(np.all(res.rms_error() < 1e-3))
    True
    """
    owner = "simulate"
    tt = as_finite_array(t, "t", (None,), owner)
    n = tt.size
    if n < 2 or np.any(np.diff(tt) <= 0):
        raise ParameterError(
            f"The 't' argument of {owner} must hold at least 2 strictly increasing times."
        )
    qr = as_finite_array(q_ref, "q_ref", (n, 3), owner)
    qdr = as_finite_array(qd_ref, "qd_ref", (n, 3), owner)
    qddr = as_finite_array(qdd_ref, "qdd_ref", (n, 3), owner)
    if controller not in CONTROLLERS:
        raise ParameterError(
            f"The 'controller' argument of {owner} must be one of {CONTROLLERS}. "
            f"Got {controller!r} instead."
        )
    if drive not in DRIVES:
        raise ParameterError(
            f"The 'drive' argument of {owner} must be one of {DRIVES}. Got {drive!r} instead."
        )
    if isinstance(counts_per_rev, bool) or not isinstance(counts_per_rev, (int, np.integer)):
        raise ParameterError(
            f"The 'counts_per_rev' argument of {owner} must be a positive int. "
            f"Got {counts_per_rev!r} instead."
        )
    check_positive(counts_per_rev, "counts_per_rev", owner)
    if controller_rate_hz is not None:
        controller_rate_hz = check_positive(controller_rate_hz, "controller_rate_hz", owner)
        if drive != "reduced":
            raise ParameterError(
                f"The 'controller_rate_hz' argument of {owner} needs drive='reduced' "
                f"(a sampled controller around the full FOC drives is not modelled). "
                f"Got drive={drive!r}."
            )
    arm = CylindricalManipulator() if arm is None else arm
    drives = default_drives() if drives is None else drives
    tuning = FocTuning() if tuning is None else tuning
    noise = SensorNoise() if noise is None else noise
    use_ff = controller.startswith("ff+")
    if gains is None:
        gains = design_gains(arm, drives, bandwidth=bandwidth, integral=controller.endswith("pid"))
    sys = closed_loop(
        arm, drives, gains, feedforward=use_ff, drive=drive, tuning=tuning, ff_arm=ff_arm
    )
    t_hold = feedforward_torque(ff_arm or arm, drives, qr[0], np.zeros(3), np.zeros(3))
    x0 = _initial_state(sys, drives, tuning, drive, qr[0], qdr[0], t_hold)
    t_ff = feedforward_torque(ff_arm or arm, drives, qr, qdr, qddr) if use_ff else np.zeros_like(qr)
    k_t = np.array([tuning.gains(m)["k_t"] for m in drives.motors])
    t_cmd = None  # the sampled controller reports its held commands
    if drive == "reduced":
        loop = _ReducedLoop(arm, drives, gains, tuning, tt, qr, qdr, t_ff)
        x_start = loop.from_interconnect_state(x0, sys.state_labels)
        if controller_rate_hz is None:
            x = _integrate_reduced(loop, tt, x_start, rtol, atol)
        else:
            x, t_cmd = _integrate_sampled(loop, tt, x_start, controller_rate_hz)
        y = np.hstack([x[:, 0:9], x[:, 6:9] / k_t])  # q, qd, T_e, i_q
    else:
        u = np.hstack([qr, qdr] + ([qddr] if use_ff else [])).T
        res = control.input_output_response(
            sys,
            tt,
            u,
            x0,
            solve_ivp_method="LSODA",
            solve_ivp_kwargs={"rtol": rtol, "atol": atol},
        )
        if not res.success:  # pragma: no cover - solver failure
            raise SimulationError(f"The closed-loop simulation failed: {res.message}")
        y = res.outputs.T
    if not np.all(np.isfinite(y)):
        raise SimulationError("The closed-loop simulation diverged (non-finite outputs).")
    q, qd, t_e, i_q = y[:, 0:3], y[:, 3:6], y[:, 6:9], y[:, 9:12]
    qdd, tau = joint_accelerations(arm, drives, q, qd, t_e)
    if t_cmd is None:
        t_fb = (gains.kp * (qr - q) + gains.kd * (qdr - qd)) + gains.ki * _cumtrapz(qr - q, tt)
        t_cmd = t_fb + t_ff

    rng = np.random.default_rng(seed)
    trs = drives.transmissions
    resolutions = [
        EncoderResolution(
            counts_per_rev=int(counts_per_rev), gear_ratio=tr.gear_ratio, lead_m=tr.lead_m_per_rev
        )
        for tr in trs
    ]
    q_noisy = q + rng.standard_normal(q.shape) * noise.position
    counts = np.column_stack(
        [np.round(q_noisy[:, j] / res.si_per_count) for j, res in enumerate(resolutions)]
    ).astype(np.int64)
    q_meas = np.column_stack([res.to_si(counts[:, j]) for j, res in enumerate(resolutions)])
    qd_meas = qd + rng.standard_normal(q.shape) * noise.velocity
    qdd_meas = qdd + rng.standard_normal(q.shape) * noise.acceleration
    tau_meas = tau + rng.standard_normal(q.shape) * noise.torque
    i_meas = i_q + rng.standard_normal(q.shape) * noise.current

    joints: dict[int, dict[str, Any]] = {}
    for j, tr in enumerate(trs):
        entry: dict[str, Any] = {
            "type": "revolute" if tr.kind == "gear" else "prismatic",
            "counts_per_rev": int(counts_per_rev),
            "gear_ratio": float(tr.gear_ratio),
        }
        if tr.lead_m_per_rev is not None:
            entry["lead_m"] = float(tr.lead_m_per_rev)
        entry.update(
            {
                "efficiency": float(tr.efficiency),
                "torque_constant_Nm_A": float(k_t[j]),
                "motor_inertia_kg_m2": float(drives.rotor_inertia[j]),
                "motor": drives.motors[j].name,
                "motor_temperature_C": drives.motors[j].resistance_temperature_C,
                "kp": float(gains.kp[j]),
                "kd": float(gains.kd[j]),
                "ki": float(gains.ki[j]),
            }
        )
        joints[j + 1] = entry
    meta: dict[str, Any] = {
        "robot": "RPP cylindrical arm (joint 1 revolute, joints 2-3 prismatic)",
        "generator": "rplik.simulate",
        "controller": controller,
        "drive_model": drive,
        "controller_rate_Hz": None if controller_rate_hz is None else float(controller_rate_hz),
        # 1/dt of a linspace grid is 1000.0000000001 for 1 kHz: keep the digits that mean a rate
        "sample_rate_Hz": float(f"{1.0 / np.median(np.diff(tt)):.9g}"),
        "seed": seed,
        "current_bandwidth_rad_s": float(tuning.current_bandwidth),
        "current_signal": "q-axis (torque-producing) stator current, dq amplitude, A",
        "noise_std": {
            "position": noise.position.tolist(),
            "velocity": noise.velocity.tolist(),
            "acceleration": noise.acceleration.tolist(),
            "torque": noise.torque.tolist(),
            "current": noise.current.tolist(),
        },
        "joints": joints,
    }
    meta.update(extra_metadata or {})
    return SimulationResult(
        t=tt,
        q=q,
        qd=qd,
        qdd=qdd,
        q_ref=qr,
        qd_ref=qdr,
        qdd_ref=qddr,
        tau=tau,
        T_e=t_e,
        T_cmd=t_cmd,
        i_q=i_q,
        counts=counts,
        q_meas=q_meas,
        qd_meas=qd_meas,
        qdd_meas=qdd_meas,
        tau_meas=tau_meas,
        i_meas=i_meas,
        metadata=meta,
        system=sys,
    )


class _ReducedLoop:
    """The closed loop with reduced drives, as one numpy right-hand side.

    Same equations as :func:`closed_loop` with ``drive="reduced"`` (tests check the two
    right-hand sides agree), without python-control's per-block bookkeeping.  States
    ``q, qd, T_e`` [, ``xi``]; the references and feedforward are interpolated between
    samples with a cubic spline (smooth, so the implicit Radau integrator takes long steps
    across the stiff current-loop lag).
    """

    def __init__(self, arm, drives, gains, tuning, tt, qr, qdr, t_ff):
        self.arm, self.drives = arm, drives
        self.kp, self.kd, self.ki = gains.kp, gains.kd, gains.ki
        self.pid = not gains.is_pd
        self.wc = tuning.current_bandwidth
        self.spline = CubicSpline(tt, np.hstack([qr, qdr, t_ff]), axis=0)
        self.r, self.jm = drives.ratio, drives.rotor_inertia
        self.bm, self.bt = drives.rotor_friction, drives.joint_viscous
        self.log_eta = np.log([tr.efficiency for tr in drives.transmissions])
        self.p0 = np.array([tr.power_scale_W for tr in drives.transmissions])

    @property
    def state_labels(self) -> list[str]:
        """State names, in the interconnect's naming."""
        names = [f"arm_q{j}" for j in (1, 2, 3)] + [f"arm_qd{j}" for j in (1, 2, 3)]
        names += [f"drive{j}_T_e" for j in (1, 2, 3)]
        return names + ([f"pid_xi{j}" for j in (1, 2, 3)] if self.pid else [])

    def from_interconnect_state(self, x, labels):
        """Reorder a state vector of :func:`closed_loop` into this loop's order."""
        index = {name: k for k, name in enumerate(labels)}
        return np.array([x[index[name]] for name in self.state_labels])

    def refs(self, t):
        return self.spline(t)

    def accelerations(self, q, qd, te):
        """Joint accelerations of the arm and its transmissions under motor torques ``te``."""
        r = self.r
        eta = np.exp(self.log_eta * np.tanh(te * r * qd / self.p0))
        m_arm, h = self.arm._inertia_and_bias(q[None], qd[None])  # trusted: skip the checks
        m = m_arm[0] + np.diag(eta * r**2 * self.jm)
        h = h[0] + coulomb_smoothing_correction(self.arm, qd)  # = bias_forces(arm, q, qd)
        rhs = eta * r * te - (eta * r**2 * self.bm + self.bt) * qd - h
        return np.linalg.solve(m, rhs)

    def command(self, q, qd, ref, xi):
        """Torque commands of the PD/PID plus feedforward for state ``q, qd``, integral ``xi``."""
        t_ref = self.kp * (ref[0:3] - q) + self.kd * (ref[3:6] - qd) + ref[6:9]
        return t_ref + self.ki * xi if self.pid else t_ref

    def rhs_at(self, x, ref):
        q, qd, te = x[0:3], x[3:6], x[6:9]
        t_ref = self.command(q, qd, ref, x[9:12] if self.pid else None)
        parts = [qd, self.accelerations(q, qd, te), self.wc * (t_ref - te)]
        if self.pid:
            parts.append(ref[0:3] - q)
        return np.concatenate(parts)

    def __call__(self, t, x):
        return self.rhs_at(x, self.refs(t))


def _integrate_reduced(loop, tt, x0, rtol, atol):  # type: ignore[no-untyped-def]
    """The continuous closed loop with reduced drives, by Radau; states at ``tt`` ``(n, 9|12)``."""
    sol = solve_ivp(loop, (tt[0], tt[-1]), x0, method="Radau", t_eval=tt, rtol=rtol, atol=atol)
    if not sol.success:  # pragma: no cover - solver failure
        raise SimulationError(f"The closed-loop simulation failed: {sol.message}")
    return sol.y.T


_SAMPLED_STEP = 0.5
"""Largest Runge-Kutta step of :func:`_integrate_sampled`, in units of ``1 / w_c``."""


def _integrate_sampled(loop, tt, x0, rate_hz):  # type: ignore[no-untyped-def]
    """The closed loop of ``loop`` with its controller sampled at ``rate_hz`` and held.

    Between two instants of the union of controller and log times the command ``u`` is
    constant, so each drive's lag ``T_e' = w_c (u - T_e)`` is solved exactly
    (``T_e = u + (T_e0 - u) exp(-w_c t)``) and only the arm, which is not stiff, is
    integrated: classical Runge-Kutta with steps of at most ``0.5 / w_c`` (0.27 ms for the
    default drives). Against scipy at rtol 1e-11 the positions then agree to better than 1e-7
    (2e-7 with ``1 / w_c`` steps, 1e-10 with ``0.1 / w_c``), while holding the commands for
    2 ms moves them by about 2e-4.
    Returns the states ``q, qd, T_e`` at ``tt`` ``(n, 9)`` and the held commands ``(n, 3)``.
    """
    q, qd, te = x0[0:3].copy(), x0[3:6].copy(), x0[6:9].copy()
    xi = np.zeros(3)  # integral of the sampled error, rad·s or m·s
    period = 1.0 / rate_hz
    snap = 1e-9 * period
    n_ctrl = int(np.floor((tt[-1] - tt[0]) / period * (1.0 + 1e-12))) + 1
    t_ctrl = tt[0] + period * np.arange(n_ctrl)
    out = np.empty((tt.size, 9))
    held = np.empty((tt.size, 3))
    i_log = 0
    for k in range(n_ctrl):
        t_k = t_ctrl[k]
        ref = loop.refs(t_k)
        if loop.pid and k > 0:
            xi = xi + (ref[0:3] - q) * period
        u = loop.command(q, qd, ref, xi)
        last = k + 1 == n_ctrl
        t_end = tt[-1] if last else t_ctrl[k + 1]
        t_now = t_k
        # log times of this hold interval [t_k, t_end) (the last one includes its end); a log
        # time within rounding of t_end (0.036 against 9 * 0.004) belongs to the next one
        while i_log < tt.size and (last or tt[i_log] < t_end - snap):
            q, qd, te = _advance_held(loop, q, qd, te, u, tt[i_log] - t_now)
            t_now = max(t_now, tt[i_log])  # a log time snapped to t_k leaves the state at t_k
            out[i_log] = np.concatenate([q, qd, te])
            held[i_log] = u
            i_log += 1
        q, qd, te = _advance_held(loop, q, qd, te, u, t_end - t_now)
    return out, held


def _advance_held(loop, q, qd, te, u, span):  # type: ignore[no-untyped-def]
    """Arm state and motor torques ``span`` seconds on, with the command ``u`` held."""
    if span <= 0.0:
        return q, qd, te
    wc = loop.wc
    steps = max(1, math.ceil(span / (_SAMPLED_STEP / wc)))
    h = span / steps

    def rhs(qq, vv, t):  # type: ignore[no-untyped-def]
        return vv, loop.accelerations(qq, vv, u + (te - u) * math.exp(-wc * t))

    for step in range(steps):
        a = step * h
        k1q, k1v = rhs(q, qd, a)
        k2q, k2v = rhs(q + 0.5 * h * k1q, qd + 0.5 * h * k1v, a + 0.5 * h)
        k3q, k3v = rhs(q + 0.5 * h * k2q, qd + 0.5 * h * k2v, a + 0.5 * h)
        k4q, k4v = rhs(q + h * k3q, qd + h * k3v, a + h)
        q = q + h / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q)
        qd = qd + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
    return q, qd, u + (te - u) * math.exp(-wc * span)


def _cumtrapz(y: NDArray[np.float64], t: NDArray[np.float64]) -> NDArray[np.float64]:
    out = np.zeros_like(y)
    out[1:] = np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t)[:, None], axis=0)
    return out


def demo_helix(
    duration: float = 15.0,
    rate_hz: float = 1000.0,
    *,
    turns: float = 1.0,
    rise: float = 0.5,
    d2_start: float = 0.1,
    d3: float = 0.45,
) -> tuple[NDArray[np.float64], ...]:
    """A helix in joint space, with a quintic time scaling (rest to rest).

    The cylindrical arm draws a helix about its own base axis when ``theta1`` turns, ``d2``
    rises and ``d3`` is constant: a quick joint-space reference for the drives. The
    reproduction's Cartesian helix (off the base axis, inside the joint limits) is
    :func:`rplik.trajectory.helix`. With ``turns = 1`` ``theta1`` runs from 0 to 2 pi,
    beyond the default joint-1 limits of ``ikine``; the dynamics do not depend on ``theta1``.

    Parameters
    ----------
    duration : float
        s.
    rate_hz : float
        Sample rate, Hz.
    turns : float
        Revolutions of joint 1.
    rise : float
        Rise of joint 2, m.
    d2_start, d3 : float
        Start height (m) and constant radial extension (m).

    Returns
    -------
    t, q, qd, qdd : numpy.ndarray
        ``(n,)`` and ``(n, 3)`` arrays (rad, m; /s; /s²).

    Examples
    --------
    >>> t, q, qd, qdd = demo_helix(10.0, 100.0)
    >>> q.shape, round(float(q[-1, 0]), 6)
    ((1001, 3), 6.283185)
    """
    dur = check_positive(duration, "duration", "demo_helix")
    rate = check_positive(rate_hz, "rate_hz", "demo_helix")
    t = np.arange(round(dur * rate) + 1) / rate
    tau = t / dur
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    sd = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / dur
    sdd = (60 * tau - 180 * tau**2 + 120 * tau**3) / dur**2
    span = np.array([2.0 * math.pi * turns, rise, 0.0])
    start = np.array([0.0, d2_start, d3])
    q = start + s[:, None] * span
    return t, q, sd[:, None] * span, sdd[:, None] * span
