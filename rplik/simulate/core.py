"""Closed-loop simulation of the RPP arm with its three induction-motor drives.

:func:`simulate` validates its arguments, builds the loop (:func:`rplik.ctrl.closed_loop`),
integrates it, applies the sensor model (:func:`rplik.noise.sensor_readings`) and builds the
log's header (:func:`rplik.simulate.result.log_metadata`). The default drive is the reduced
linear model of the torque-controlled field-oriented drive (first-order lag of the closed
current loop, :func:`rplik.drives.reduced_torque_drive`), integrated by the fast
:mod:`rplik.ctrl.integrate`; ``drive="foc"`` puts the full dq machine and its field-oriented
controller in each joint, integrated by :func:`control.input_output_response` (slow:
electrical time constants of milliseconds). The controller sees the exact simulated joint
state; it is continuous-time, or with ``controller_rate_hz`` sampled at that rate with its
commands held between samples (zero-order hold). Encoder quantisation and sensor noise are
applied to the logged measurements, from a seeded generator.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import control
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import cumulative_trapezoid

from rplik._validation import as_finite_array, check_choice, check_int, check_positive
from rplik.ctrl.feedforward import feedforward_torque
from rplik.ctrl.integrate import ReducedLoop, SampledPid, integrate_continuous, integrate_sampled
from rplik.ctrl.loop import DRIVES, closed_loop, initial_state
from rplik.ctrl.pid import PidGains, design_gains
from rplik.ctrl.plant import JointDrives, PlantModel, default_drives
from rplik.drives.foc import FocTuning
from rplik.exceptions import ParameterError, SimulationError
from rplik.manipulator import CylindricalManipulator
from rplik.model_protocol import RobotModel
from rplik.noise import SensorNoise, per_joint, sensor_readings
from rplik.simulate.result import SimulationResult, encoder_resolutions, log_metadata

__all__ = ["CONTROLLERS", "FEEDBACK", "simulate"]

#: Controllers :func:`simulate` runs: computed-torque feedforward plus PD/PID, or feedback alone.
CONTROLLERS = ("ff+pd", "ff+pid", "pd", "pid")

#: What the sampled controller of :func:`simulate` feeds back: the exact state or the encoders.
FEEDBACK = ("exact", "encoder")


def _sampled_pid(
    loop: ReducedLoop,
    rate_hz: float,
    t: NDArray[np.float64],
    feedback: str,
    disturbance: Callable[[float], ArrayLike] | None,
    resolutions: list[Any],
    noise: SensorNoise,
    seed: int | None,
) -> SampledPid:
    """The sampled PD/PID of :func:`simulate`, reading the encoders and disturbed if asked."""
    nj = loop.nj
    period = 1.0 / rate_hz  # the controller instants of integrate_sampled, computed alike
    n_ctrl = int(np.floor((t[-1] - t[0]) / period * (1.0 + 1e-12))) + 1
    t_ctrl = t[0] + period * np.arange(n_ctrl)
    kwargs: dict[str, Any] = {}
    if feedback == "encoder":
        # its own stream, so that the log's draws (np.random.default_rng(seed)) stay as they were
        rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])
        sigma = per_joint(noise.position, nj, "noise.position")
        kwargs["resolution"] = np.array([r.si_per_count for r in resolutions])
        kwargs["position_noise"] = rng.standard_normal((n_ctrl, nj)) * sigma
    if disturbance is not None:
        d = np.array([np.broadcast_to(disturbance(float(tk)), (nj,)) for tk in t_ctrl], float)
        kwargs["disturbance"] = as_finite_array(d, "disturbance", (n_ctrl, nj), "simulate")
    return SampledPid(loop, rate_hz, **kwargs)


def simulate(
    t: ArrayLike,
    q_ref: ArrayLike,
    qd_ref: ArrayLike,
    qdd_ref: ArrayLike,
    *,
    arm: RobotModel | None = None,
    drives: JointDrives | None = None,
    controller: str = "ff+pd",
    bandwidth: float = 2.0 * math.pi * 2.0,
    gains: PidGains | None = None,
    drive: str = "reduced",
    tuning: FocTuning | None = None,
    ff_arm: RobotModel | None = None,
    controller_rate_hz: float | None = None,
    counts_per_rev: int = 8192,
    noise: SensorNoise | None = None,
    seed: int | None = None,
    feedback: str = "exact",
    disturbance: Callable[[float], ArrayLike] | None = None,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    extra_metadata: dict[str, Any] | None = None,
) -> SimulationResult:
    """Simulate the arm with its drives following a joint reference and log the encoders.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, s (strictly increasing; the log is written at these times).
    q_ref, qd_ref, qdd_ref : array_like, shape (n, nj)
        Joint reference (rad or m per joint), its velocity (/s) and acceleration (/s²).
    arm : RobotModel, optional
        The simulated robot (:class:`rplik.model_protocol.RobotModel`, ``nj`` joints): the RPP
        arm (default ``CylindricalManipulator()``) or any
        :class:`~rplik.robots.SerialManipulator`.
    drives : JointDrives, optional
        Motors and transmissions (default :func:`rplik.ctrl.default_drives` for the model's
        joint kinds).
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
    ff_arm : RobotModel, optional
        Model used by the feedforward (default: exact, ``arm``).
    controller_rate_hz : float, optional
        Run the PD/PID and the feedforward as a sampled-data controller at this rate, Hz
        (``drive="reduced"`` only). It samples the joint state every ``1 / rate`` s from
        ``t[0]``, computes the torque commands, and holds them (zero-order hold, no computation
        delay) until the next sample. The integral term accumulates ``e_k / rate``. Default:
        a continuous-time controller.
    counts_per_rev : int, optional
        Encoder counts per MOTOR revolution (after quadrature), default 8192.
    noise : rplik.noise.SensorNoise, optional
        Sensor noise (default none).
    seed : int, optional
        Seed of the noise generators (same seed, same log).
    feedback : {"exact", "encoder"}
        What the sampled controller feeds back: the exact joint state (default), or the
        encoders: the position plus ``noise.position`` (drawn at each controller sample from a
        generator seeded by ``seed``, apart from the log's), quantised to the counts, and the
        velocity as the backward difference of those readings. Needs ``controller_rate_hz``.
        The readings are in ``metadata["feedback"]``.
    disturbance : callable, optional
        ``disturbance(t) -> (nj,)``: a torque added to the motor commands at each controller
        sample and held with them (N·m at the motors), which the feedback must reject. Needs
        ``controller_rate_hz``.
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
    arm = CylindricalManipulator() if arm is None else arm
    if not isinstance(arm, RobotModel):
        raise ParameterError(
            f"The 'arm' argument of {owner} must be a robot model (rplik.model_protocol."
            f"RobotModel). Got {type(arm).__name__} instead."
        )
    nj = arm.n_joints
    qr = as_finite_array(q_ref, "q_ref", (n, nj), owner)
    qdr = as_finite_array(qd_ref, "qd_ref", (n, nj), owner)
    qddr = as_finite_array(qdd_ref, "qdd_ref", (n, nj), owner)
    check_choice(controller, "controller", CONTROLLERS, owner)
    check_choice(drive, "drive", DRIVES, owner)
    check_choice(feedback, "feedback", FEEDBACK, owner)
    counts_per_rev = check_int(counts_per_rev, "counts_per_rev", owner, minimum=1)
    if controller_rate_hz is not None:
        controller_rate_hz = check_positive(controller_rate_hz, "controller_rate_hz", owner)
        if drive != "reduced":
            raise ParameterError(
                f"The 'controller_rate_hz' argument of {owner} needs drive='reduced' "
                f"(a sampled controller around the full FOC drives is not modelled). "
                f"Got drive={drive!r}."
            )
    elif feedback != "exact" or disturbance is not None:
        raise ParameterError(
            f"The 'feedback' and 'disturbance' arguments of {owner} act on the sampled "
            f"controller: pass controller_rate_hz. Got feedback={feedback!r}, "
            f"disturbance={disturbance!r}."
        )
    if disturbance is not None and not callable(disturbance):
        raise ParameterError(
            f"The 'disturbance' argument of {owner} must be a callable t -> ({nj},) torques, N·m. "
            f"Got {type(disturbance).__name__} instead."
        )
    drives = default_drives(joint_kinds=tuple(arm.joint_kinds)) if drives is None else drives
    tuning = FocTuning() if tuning is None else tuning
    noise = SensorNoise() if noise is None else noise
    use_ff = controller.startswith("ff+")
    if gains is None:
        gains = design_gains(arm, drives, bandwidth=bandwidth, integral=controller.endswith("pid"))
    sys = closed_loop(
        arm, drives, gains, feedforward=use_ff, drive=drive, tuning=tuning, ff_arm=ff_arm
    )
    zeros = np.zeros(nj)
    t_hold = feedforward_torque(ff_arm or arm, drives, qr[0], zeros, zeros)
    x0 = initial_state(sys, drives, tuning, drive, qr[0], qdr[0], t_hold)
    t_ff = feedforward_torque(ff_arm or arm, drives, qr, qdr, qddr) if use_ff else np.zeros_like(qr)
    k_t = np.array([tuning.gains(m)["k_t"] for m in drives.motors])
    plant = PlantModel(arm, drives)
    resolutions = encoder_resolutions(drives, counts_per_rev)
    t_cmd = None  # the sampled controller reports its held commands
    read: dict[str, Any] | None = None
    if drive == "reduced":
        loop = ReducedLoop(plant, gains, tuning.current_bandwidth, tt, qr, qdr, t_ff)
        x_start = loop.from_interconnect_state(x0, sys.state_labels)
        if controller_rate_hz is None:
            x = integrate_continuous(loop, tt, x_start, rtol, atol)
        else:
            pid = _sampled_pid(
                loop, controller_rate_hz, tt, feedback, disturbance, resolutions, noise, seed
            )
            x, t_cmd = integrate_sampled(loop, pid, tt, x_start, controller_rate_hz)
            if feedback == "encoder":
                read = {"kind": "encoder", "q": np.array(pid.q_read).tolist()}
        y = np.hstack([x[:, 0 : 3 * nj], x[:, 2 * nj : 3 * nj] / k_t])  # q, qd, T_e, i_q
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
    q, qd, t_e, i_q = (y[:, k * nj : (k + 1) * nj] for k in range(4))
    qdd, tau = plant.accelerations_and_torques(q, qd, t_e)
    if t_cmd is None:
        xi = cumulative_trapezoid(qr - q, tt, axis=0, initial=0.0)
        t_cmd = gains.command(qr - q, qdr - qd, t_ff, xi=xi)

    readings = sensor_readings(
        q,
        qd,
        qdd,
        tau,
        i_q,
        resolutions,
        noise,
        np.random.default_rng(seed),
    )
    meta = log_metadata(
        drives=drives,
        gains=gains,
        tuning=tuning,
        k_t=k_t,
        counts_per_rev=counts_per_rev,
        controller=controller,
        drive=drive,
        controller_rate_hz=controller_rate_hz,
        t=tt,
        seed=seed,
        noise=noise,
        extra=extra_metadata,
        robot=arm,
    )
    if read is not None:
        meta["feedback"] = read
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
        counts=readings.counts,
        q_meas=readings.q,
        qd_meas=readings.qd,
        qdd_meas=readings.qdd,
        tau_meas=readings.tau,
        i_meas=readings.current,
        metadata=meta,
        system=sys,
    )
