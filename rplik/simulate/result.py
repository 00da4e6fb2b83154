"""The outcome of a closed-loop simulation and the header of its encoder log.

The metadata is *built* here, from the simulation's objects; :mod:`rplik.datasets` only
serialises it (:func:`rplik.datasets.save_encoder_log`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from rplik.ctrl.pid import PidGains
from rplik.ctrl.plant import JointDrives
from rplik.datasets.units import EncoderResolution
from rplik.drives.foc import FocTuning
from rplik.noise import SensorNoise, per_joint

__all__ = [
    "LOG_COLUMNS",
    "SimulationResult",
    "encoder_resolutions",
    "log_columns",
    "log_metadata",
]

_UNITS = {"R": ("rad", "rad_s", "rad_s2"), "P": ("m", "m_s", "m_s2")}


def log_columns(joint_kinds: tuple[str, ...]) -> list[str]:
    """The columns of the encoder log of a model with these joint kinds (``"R"``/``"P"``).

    Parameters
    ----------
    joint_kinds : tuple of str
        The model's :attr:`~rplik.model_protocol.RobotModel.joint_kinds`.

    Returns
    -------
    list of str
        ``enc{j}_counts``, ``qd{j}_*``, ``qdd{j}_*``, ``tau{j}_Nm`` or ``f{j}_N``, ``i{j}_A``,
        ``q{j}_ref_*``, each block one per joint.

    Examples
    --------
    >>> log_columns(("R", "P"))[-4:]
    ['i1_A', 'i2_A', 'q1_ref_rad', 'q2_ref_m']
    """
    joints = list(enumerate(joint_kinds, start=1))
    return (
        [f"enc{j}_counts" for j, _ in joints]
        + [f"qd{j}_{_UNITS[k][1]}" for j, k in joints]
        + [f"qdd{j}_{_UNITS[k][2]}" for j, k in joints]
        + [f"tau{j}_Nm" if k == "R" else f"f{j}_N" for j, k in joints]
        + [f"i{j}_A" for j, _ in joints]
        + [f"q{j}_ref_{_UNITS[k][0]}" for j, k in joints]
    )


LOG_COLUMNS = log_columns(("R", "P", "P"))
"""Columns of the written encoder log, after the time index ``t_s`` (the loader adds the
SI positions ``q1_rad, q2_m, q3_m`` from the counts)."""


def encoder_resolutions(drives: JointDrives, counts_per_rev: int) -> list[EncoderResolution]:
    """The motor-shaft encoder of each joint behind its transmission."""
    return [
        EncoderResolution(
            counts_per_rev=int(counts_per_rev), gear_ratio=tr.gear_ratio, lead_m=tr.lead_m_per_rev
        )
        for tr in drives.transmissions
    ]


def log_metadata(
    *,
    drives: JointDrives,
    gains: PidGains,
    tuning: FocTuning,
    k_t: NDArray[np.float64],
    counts_per_rev: int,
    controller: str,
    drive: str,
    controller_rate_hz: float | None,
    t: NDArray[np.float64],
    seed: int | None,
    noise: SensorNoise,
    extra: dict[str, Any] | None = None,
    robot: Any = None,
) -> dict[str, Any]:
    """The header of a simulated encoder log: robot, controller, drives, encoders, noise.

    Parameters
    ----------
    drives : JointDrives
        Motors and transmissions (per-joint entries).
    gains : PidGains
        The feedback gains.
    tuning : FocTuning
        The drive gains (current bandwidth).
    k_t : numpy.ndarray, shape (3,)
        Torque constants, N·m/A.
    counts_per_rev : int
        Encoder counts per motor revolution.
    controller, drive : str
        :func:`rplik.simulate.simulate`'s options.
    controller_rate_hz : float or None
        The sampled controller's rate, Hz.
    t : numpy.ndarray
        Log times, s.
    seed : int or None
        The noise seed.
    noise : SensorNoise
        The sensor noise.
    extra : dict, optional
        Added last (overrides).
    robot : RobotModel, optional
        The simulated model, named in ``"robot"`` (default: the RPP arm's description).

    Returns
    -------
    dict
    """
    joints: dict[int, dict[str, Any]] = {}
    for j, tr in enumerate(drives.transmissions):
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
                "efficiency_power_scale_W": float(tr.power_scale_W),
                "transmission_viscous": float(tr.viscous),
                "torque_constant_Nm_A": float(k_t[j]),
                "motor_inertia_kg_m2": float(drives.rotor_inertia[j]),
                "motor_viscous_Nms_rad": float(drives.rotor_friction[j]),
                "motor": drives.motors[j].name,
                "motor_temperature_C": drives.motors[j].resistance_temperature_C,
                "kp": float(gains.kp[j]),
                "kd": float(gains.kd[j]),
                "ki": float(gains.ki[j]),
            }
        )
        joints[j + 1] = entry
    meta: dict[str, Any] = {
        "robot": _robot_label(robot),
        "generator": "rplik.simulate",
        "controller": controller,
        "drive_model": drive,
        "controller_rate_Hz": None if controller_rate_hz is None else float(controller_rate_hz),
        # 1/dt of a linspace grid is 1000.0000000001 for 1 kHz: keep the digits that mean a rate
        "sample_rate_Hz": float(f"{1.0 / np.median(np.diff(t)):.9g}"),
        "seed": seed,
        "current_bandwidth_rad_s": float(tuning.current_bandwidth),
        "current_signal": "q-axis (torque-producing) stator current, dq amplitude, A",
        "noise_std": {  # one level per joint (the RPP arm's three unless the model has more)
            key: per_joint(np.asarray(value), len(drives.motors), key).tolist()
            for key, value in noise.as_dict().items()
        },
        "joints": joints,
    }
    meta.update(extra or {})
    return meta


def _robot_label(robot: Any) -> str:
    name = getattr(robot, "name", "")
    if robot is None or not name:
        if robot is None or tuple(robot.joint_kinds) == ("R", "P", "P"):
            return "RPP cylindrical arm (joint 1 revolute, joints 2-3 prismatic)"
        name = type(robot).__name__
    kinds = "".join(robot.joint_kinds)
    return f"{name} ({robot.n_joints} joints, {kinds})"


@dataclass(frozen=True)
class SimulationResult:
    """Outcome of :func:`rplik.simulate.simulate`; arrays time-first ``(n, nj)`` or ``(n,)`` (``nj`` joints of the model).

    Attributes
    ----------
    t : numpy.ndarray, shape (n,)
        Sample times, s.
    q, qd, qdd : numpy.ndarray, shape (n, nj)
        Simulated joint motion (rad or m per joint; /s; /s²).
    q_ref, qd_ref, qdd_ref : numpy.ndarray, shape (n, nj)
        The reference, same units.
    tau : numpy.ndarray, shape (n, nj)
        Joint torque/forces the transmissions apply to the arm (N·m or N).
    T_e, T_cmd : numpy.ndarray, shape (n, nj)
        Motor electromagnetic and commanded torques, N·m.
    i_q : numpy.ndarray, shape (n, nj)
        Torque-producing (q-axis) motor currents, A (dq amplitude).
    counts : numpy.ndarray of int64, shape (n, nj)
        Encoder counts on the motor shafts.
    q_meas, qd_meas, qdd_meas, tau_meas, i_meas : numpy.ndarray, shape (n, nj)
        The logged measurements (positions from the quantised counts; noise as configured).
    metadata : dict
        The log header (resolutions, torque constants, gains, seed, noise levels, drive model).
    system : control.InterconnectedSystem
        The closed loop that was simulated.

    Examples
    --------
    >>> from rplik.simulate import simulate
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
        """Tracking error ``q_ref - q`` (rad or m per joint), shape (n, nj)."""
        return self.q_ref - self.q

    def rms_error(self) -> NDArray[np.float64]:
        """RMS tracking error per joint (rad or m), shape (nj,)."""
        return np.sqrt(np.mean(self.error**2, axis=0))

    def to_frame(self) -> pd.DataFrame:
        """The encoder log as a DataFrame in the rplik.datasets schema.

        Indexed by ``t_s``; columns :data:`LOG_COLUMNS`: ``enc{j}_counts`` (int64, the
        positions: the loader turns them into ``q1_rad, q2_m, q3_m`` with the resolutions in
        ``attrs["joints"]``), velocities, accelerations, joint torque/forces, motor currents
        and the position reference; ``attrs`` holds the metadata.
        """
        blocks = (self.counts, self.qd_meas, self.qdd_meas, self.tau_meas, self.i_meas)
        blocks += (self.q_ref,)
        kinds = (
            tuple(
                "R" if self.metadata["joints"][j]["type"] == "revolute" else "P"
                for j in sorted(self.metadata["joints"])
            )
            if "joints" in self.metadata
            else ("R", "P", "P")
        )
        names = iter(log_columns(kinds))
        cols = {next(names): block[:, j] for block in blocks for j in range(len(kinds))}
        frame = pd.DataFrame(cols, index=pd.Index(self.t, name="t_s"))
        frame.attrs = dict(self.metadata)
        return frame

    def write_csv(self, path: str | Path) -> Path:
        """Write the encoder log with :func:`rplik.datasets.save_encoder_log`; returns the path.

        The file reads back with :func:`rplik.datasets.load_encoder_log`.
        """
        from rplik.datasets import save_encoder_log

        return save_encoder_log(self.to_frame(), path)
