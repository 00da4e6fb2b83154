"""The rotating commissioning tests: no load on the rated supply, and the machine under FOC.

* ``no_load`` starts at the model's own equilibrium on the rated supply (Newton on its
  right-hand side; the run-up is not logged) and integrates from there;
* ``speed_steps`` and ``coast_down`` run the machine under rplik's field-oriented controller
  (:func:`rplik.drives.foc_controller`, tuned on the motor: the rotating tests follow the
  standstill ones, and its tuning does not enter what is identified) with two integrators for
  the electrical and mechanical angles, integrated with LSODA piece by piece between the
  reference's corners.
"""

from __future__ import annotations

import math

import control
import numpy as np
from numpy.typing import NDArray
from scipy.optimize import fsolve

from rplik.commissioning._integration import Signals, integrate, output_times
from rplik.commissioning.nameplate import Nameplate
from rplik.commissioning.procedures import CoastDown, NoLoad, SpeedSteps
from rplik.drives import FocTuning, InductionMotorParams
from rplik.drives.foc import foc_controller, foc_drive, foc_initial_state
from rplik.drives.motor import currents_from_fluxes, induction_motor
from rplik.exceptions import SimulationError

__all__ = [
    "MOTOR_FOC_CONNECTIONS",
    "simulate_coast_down",
    "simulate_no_load",
    "simulate_speed_steps",
]

#: How the dq machine (``motor``) and the field-oriented controller (``foc``) are wired for
#: :func:`control.interconnect`: voltages and frame speed to the machine, currents back.
MOTOR_FOC_CONNECTIONS: tuple[list[str], ...] = (
    ["motor.v_sd", "foc.v_sd"],
    ["motor.v_sq", "foc.v_sq"],
    ["motor.w_frame", "foc.w_frame"],
    ["foc.i_sd", "motor.i_sd"],
    ["foc.i_sq", "motor.i_sq"],
)


def _no_load_equilibrium(params: InductionMotorParams, u: NDArray[np.float64]) -> NDArray:
    motor = induction_motor(params)
    v, w = u[0], u[2]
    psi = v / w
    guess = np.array([0.0, -psi, 0.0, -psi * params.Lm / params.Ls, w / params.pole_pairs])

    def residual(x: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray(motor.dynamics(0.0, x, u), dtype=float)

    x, _, ok, msg = fsolve(residual, guess, xtol=1e-14, full_output=True)
    scale = np.abs(residual(guess)).max()
    if ok != 1 and np.abs(residual(x)).max() > 1e-9 * scale:
        raise SimulationError(f"No no-load equilibrium found for {params.name!r}: {msg}")
    return x


def simulate_no_load(test: NoLoad, params, plate, sensors) -> tuple[Signals, list]:
    segments = test.schedule(plate)
    seg = segments[0]
    w = 2.0 * math.pi * seg["frequency_Hz"]
    u = np.array([seg["voltage_V"], 0.0, w, 0.0])
    motor = induction_motor(params)
    x0 = np.append(_no_load_equilibrium(params, u), 0.0)

    def rhs(tt: float, x: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.append(motor.dynamics(tt, x[:5], u), x[4])

    t = output_times(test.duration_s, sensors)
    x = integrate(rhs, x0, t, [])
    i_s, _ = currents_from_fluxes(params, x[:, :4])
    rot = np.exp(1j * w * t)
    i_ab = (i_s[:, 0] + 1j * i_s[:, 1]) * rot
    v_ab = seg["voltage_V"] * rot
    return (
        t,
        np.column_stack([v_ab.real, v_ab.imag]),
        np.column_stack([i_ab.real, i_ab.imag]),
        x[:, 5],
    ), segments


def _foc_loop(params: InductionMotorParams, tuning: FocTuning, mode: str):  # type: ignore[no-untyped-def]
    """Motor, field-oriented controller and the two angle integrators, interconnected."""
    motor = induction_motor(params, name="motor")
    foc = foc_controller(params, tuning, mode=mode, name="foc")
    angles = control.nlsys(
        lambda t, x, u, p: np.array([u[0], u[1]]),
        None,
        inputs=["w_frame", "omega_m"],
        states=["theta_e", "theta_m"],
        outputs=["theta_e", "theta_m"],
        name="angles",
    )
    cmd = "omega_ref" if mode == "speed" else "T_ref"
    loop = control.interconnect(
        [motor, foc, angles],
        connections=[
            *MOTOR_FOC_CONNECTIONS,
            ["foc.omega_m", "motor.omega_m"],
            ["angles.w_frame", "foc.w_frame"],
            ["angles.omega_m", "motor.omega_m"],
        ],
        inplist=[["foc." + cmd], ["motor.tau_load"]],
        inputs=[cmd, "tau_load"],
        outlist=["motor.omega_m"],
        outputs=["omega_m"],
        check_unused=False,
    )
    return loop, foc


def _steady_state(params, tuning, mode, omega_m):  # type: ignore[no-untyped-def]
    """The loop's state at steady speed ``omega_m`` (friction torque supplied), angles zero."""
    drive = foc_drive(params, tuning, mode=mode)
    x = foc_initial_state(drive, params, tuning, omega_m=omega_m, T_e=params.B * omega_m)
    return np.r_[x, 0.0, 0.0]


def _drive_tuning(plate: Nameplate) -> FocTuning:
    return FocTuning(i_max=1.2 * plate.I_peak_A)


def _foc_signals(
    params: InductionMotorParams,
    foc: control.NonlinearIOSystem,
    t: NDArray[np.float64],
    x: NDArray[np.float64],
    command: NDArray[np.float64],
) -> Signals:
    """αβ voltages and currents of a run of :func:`_foc_loop` from its states."""
    i_s, _ = currents_from_fluxes(params, x[:, :4])
    n_c = foc.nstates
    v = np.empty((t.size, 2))
    for k in range(t.size):
        u = np.array([command[k], i_s[k, 0], i_s[k, 1], x[k, 4]])
        v[k] = np.asarray(foc.output(t[k], x[k, 5 : 5 + n_c], u), dtype=float)[:2]
    rot = np.exp(1j * x[:, 5 + n_c])
    v_ab = (v[:, 0] + 1j * v[:, 1]) * rot
    i_ab = (i_s[:, 0] + 1j * i_s[:, 1]) * rot
    return (
        t,
        np.column_stack([v_ab.real, v_ab.imag]),
        np.column_stack([i_ab.real, i_ab.imag]),
        x[:, 6 + n_c],
    )


def simulate_speed_steps(test: SpeedSteps, params, plate, sensors) -> tuple[Signals, list]:
    segments = test.schedule(plate)
    tuning = _drive_tuning(plate)
    loop, foc = _foc_loop(params, tuning, "speed")
    w0 = segments[0]["speed_rad_s"]
    x0 = _steady_state(params, tuning, "speed", w0)
    knots_t, knots_w = [], []
    for k, seg in enumerate(segments):
        if k > 0:
            knots_t += [seg["ramp_start_s"], seg["ramp_start_s"] + test.ramp_s]
            knots_w += [segments[k - 1]["speed_rad_s"], seg["speed_rad_s"]]
    knots_t = [0.0, *knots_t, segments[-1]["end_s"]]
    knots_w = [w0, *knots_w, segments[-1]["speed_rad_s"]]

    def rhs(tt: float, x: NDArray[np.float64]) -> NDArray[np.float64]:
        return loop.dynamics(tt, x, np.array([np.interp(tt, knots_t, knots_w), 0.0]))

    t = output_times(segments[-1]["end_s"], sensors)
    x = integrate(rhs, x0, t, knots_t)
    return _foc_signals(params, foc, t, x, np.interp(t, knots_t, knots_w)), segments


def simulate_coast_down(test: CoastDown, params, plate, sensors) -> tuple[Signals, list]:
    segments = test.schedule(plate)
    tuning = _drive_tuning(plate)
    loop, foc = _foc_loop(params, tuning, "torque")
    w0 = segments[0]["speed_rad_s"]
    t_hold = params.B * w0
    x0 = _steady_state(params, tuning, "torque", w0)
    t_off = segments[0]["start_s"]

    def torque(tt: float) -> float:
        return t_hold if tt < t_off else 0.0

    def rhs(tt: float, x: NDArray[np.float64]) -> NDArray[np.float64]:
        return loop.dynamics(tt, x, np.array([torque(tt), 0.0]))

    t = output_times(segments[0]["end_s"], sensors)
    x = integrate(rhs, x0, t, [t_off])
    command = np.where(t < t_off, t_hold, 0.0)
    return _foc_signals(params, foc, t, x, command), segments
