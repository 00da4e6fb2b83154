"""The standstill commissioning tests: the exact linear machine at rest and its current regulator.

At standstill (``dc_injection``, ``standstill_ac``) the dq model is linear in its fluxes, so
its own right-hand side evaluated at the unit vectors is its state-space model, exactly
(:func:`standstill_system`); a PI current regulator in the stationary frame, tuned from the
nameplate alone (a drive does not know the motor yet, :func:`current_regulator`), closes the
loop with :func:`control.interconnect`, and the loop is integrated piece by piece between the
reference's corners.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import control
import numpy as np
from numpy.typing import NDArray

from rplik.commissioning._integration import Signals, integrate, output_times
from rplik.commissioning.nameplate import Nameplate
from rplik.commissioning.procedures import DcInjection, StandstillAc
from rplik.drives import InductionMotorParams
from rplik.drives.motor import MOTOR_STATES, induction_motor

__all__ = ["current_regulator", "simulate_ac", "simulate_dc", "standstill_system"]


def standstill_system(params: InductionMotorParams) -> control.StateSpace:
    """The machine at rest in the stationary frame, as a :func:`control.ss`, exactly.

    At zero speed and frame speed the dq model is linear in its four fluxes and two voltages,
    so the columns of its state and input matrices are its right-hand side at the unit
    vectors (and the output matrix its stator currents there).

    Parameters
    ----------
    params : InductionMotorParams
        The machine.

    Returns
    -------
    control.StateSpace
        Inputs ``v_a, v_b`` (the αβ voltages, V), outputs ``i_a, i_b`` (A), states the four
        fluxes (Wb).

    Examples
    --------
    >>> from rplik.drives import load_motor
    >>> m = load_motor("Imc112M04")
    >>> sys = standstill_system(m)
    >>> bool(abs(control.dcgain(sys)[0, 0] - 1.0 / m.Rs) < 1e-9)
    True
    """
    motor = induction_motor(params, mechanical=False)

    def rates(x: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray(motor.dynamics(0.0, x, np.array([v[0], v[1], 0.0, 0.0])), dtype=float)

    def currents(x: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray(motor.output(0.0, x, np.zeros(4)), dtype=float)[2:4]

    eye4, eye2, z4, z2 = np.eye(4), np.eye(2), np.zeros(4), np.zeros(2)
    A = np.column_stack([rates(eye4[j], z2) for j in range(4)])
    B = np.column_stack([rates(z4, eye2[k]) for k in range(2)])
    C = np.vstack([currents(eye4[j]) for j in range(4)]).T
    return control.ss(
        A,
        B,
        C,
        np.zeros((2, 2)),
        inputs=["v_a", "v_b"],
        outputs=["i_a", "i_b"],
        states=list(MOTOR_STATES[:4]),
        name="motor",
    )


def current_regulator(plate: Nameplate, bandwidth_Hz: float = 200.0) -> control.StateSpace:
    """The drive's stationary-frame PI current regulator for the standstill tests.

    Tuned from the nameplate alone, as a drive must before it knows the motor: a transient
    inductance guessed at 0.12 per unit and a resistance at 0.03 per unit of the base
    impedance, ``Kp = ω_c L``, ``Ki = ω_c R``.

    Parameters
    ----------
    plate : Nameplate
        The motor's nameplate.
    bandwidth_Hz : float, optional
        Intended current-loop bandwidth, Hz (default 200).

    Returns
    -------
    control.StateSpace
        Inputs ``i_ref_a, i_ref_b, i_a, i_b`` (A), outputs ``v_a, v_b`` (V), states the two
        integrals (A·s).

    Examples
    --------
    >>> from rplik.commissioning import nameplate_of
    >>> from rplik.drives import load_motor
    >>> pi = current_regulator(nameplate_of(load_motor("Imc112M04")))
    >>> pi.input_labels, pi.output_labels
    (['i_ref_a', 'i_ref_b', 'i_a', 'i_b'], ['v_a', 'v_b'])
    """
    w_c = 2.0 * math.pi * bandwidth_Hz
    z_b = plate.base_impedance
    kp, ki = w_c * 0.12 * z_b / plate.omega_s, w_c * 0.03 * z_b
    eye = np.eye(2)
    return control.ss(
        np.zeros((2, 2)),
        np.hstack([eye, -eye]),
        ki * eye,
        np.hstack([kp * eye, -kp * eye]),
        inputs=["i_ref_a", "i_ref_b", "i_a", "i_b"],
        outputs=["v_a", "v_b"],
        states=["xi_a", "xi_b"],
        name="pi",
    )


def _standstill_run(
    params: InductionMotorParams,
    plate: Nameplate,
    t: NDArray[np.float64],
    i_ref: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    corners: list[float],
) -> Signals:
    """The regulated machine at rest following the phase-a current reference ``i_ref(t)``.

    The loop is the :func:`control.interconnect` of :func:`standstill_system` and
    :func:`current_regulator`; its state-space matrices are integrated with the reference as
    the continuous function it is (a drive's reference is not a staircase of the log's
    samples), piece by piece between the reference's ``corners``.
    """
    loop = control.interconnect(
        [standstill_system(params), current_regulator(plate)],
        connections=[
            ["motor.v_a", "pi.v_a"],
            ["motor.v_b", "pi.v_b"],
            ["pi.i_a", "motor.i_a"],
            ["pi.i_b", "motor.i_b"],
        ],
        inplist=["pi.i_ref_a", "pi.i_ref_b"],
        inputs=["i_ref_a", "i_ref_b"],
        outlist=["pi.v_a", "pi.v_b", "motor.i_a", "motor.i_b"],
        outputs=["v_a", "v_b", "i_a", "i_b"],
    )
    A, B, C, D = (np.asarray(m, dtype=float) for m in (loop.A, loop.B, loop.C, loop.D))
    b_a, d_a = B[:, 0], D[:, 0]  # only phase a (the α axis) is driven

    def rhs(tt: float, x: NDArray[np.float64]) -> NDArray[np.float64]:
        return A @ x + b_a * float(i_ref(np.array([tt]))[0])

    x = integrate(rhs, np.zeros(A.shape[0]), t, corners, jac=A)
    y = x @ C.T + np.outer(i_ref(t), d_a)
    return t, y[:, 0:2].copy(), y[:, 2:4].copy(), np.zeros_like(t)


def simulate_dc(test: DcInjection, params, plate, sensors) -> tuple[Signals, list]:
    segments = test.schedule(plate)
    t = output_times(test.duration_s, sensors)
    knots_t, knots_i = [0.0], [0.0]
    for seg in segments:
        knots_t += [seg["start_s"], seg["end_s"]]
        knots_i += [seg["current_A"], seg["current_A"]]

    def i_ref(tt: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.interp(tt, knots_t, knots_i)

    return _standstill_run(params, plate, t, i_ref, knots_t), segments


def _burst(tt: float, seg: dict[str, float]) -> float:
    """One frequency's burst at time ``tt``: raised-cosine rise, flat top, raised-cosine fall."""
    t0, t1, t2 = seg["ramp_start_s"], seg["start_s"], seg["end_s"]
    rise = t1 - t0
    if tt < t0 or tt > t2 + rise:
        return 0.0
    if tt < t1:
        env = 0.5 - 0.5 * math.cos(math.pi * (tt - t0) / rise)
    elif tt <= t2:
        env = 1.0
    else:
        env = 0.5 + 0.5 * math.cos(math.pi * (tt - t2) / rise)
    return seg["current_A"] * env * math.sin(2.0 * math.pi * seg["frequency_Hz"] * (tt - t0))


def simulate_ac(test: StandstillAc, params, plate, sensors) -> tuple[Signals, list]:
    segments = test.schedule(plate)
    t = output_times(test.duration(plate), sensors)

    def i_ref(tt: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.array([sum(_burst(float(v), seg) for seg in segments) for v in tt])

    corners = [c for seg in segments for c in (seg["ramp_start_s"], seg["start_s"], seg["end_s"])]
    return _standstill_run(params, plate, t, i_ref, corners), segments
