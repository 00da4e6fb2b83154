"""Reduced linear models of the field-oriented drive, for design and fast simulation.

Approximation: the rotor flux is held at its reference (``psi_r = psi_ref``, perfectly
oriented), the decoupling is ideal, the controller knows the machine parameters and the
inverter never saturates.  Then each closed current loop of :func:`rplik.drives.foc_drive`
is exactly ``w_c / (s + w_c)`` and, with the torque constant
``k_t = 1.5 p (Lm/Lr) psi_ref``, the torque-controlled drive is the first-order lag

``T_e(s) = w_c / (s + w_c) · T_ref(s)``.

Neglected: flux transients (rotor time constant ``Lr/Rr``, 0.1-0.2 s for the shipped
machines), current and voltage limits, parameter mismatch, the PWM inverter.
"""

from __future__ import annotations

import math

import control
import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import check_positive
from rplik.drives.foc import FocTuning
from rplik.drives.motor import _check_params
from rplik.drives.params import InductionMotorParams

__all__ = [
    "reduced_speed_drive",
    "reduced_torque_drive",
    "torque_lag_held",
    "torque_lag_rate",
]


def torque_lag_rate(T_ref: ArrayLike, T_e: ArrayLike, bandwidth: float) -> NDArray[np.float64]:
    """``dT_e/dt = w_c (T_ref - T_e)``: the closed current loop's lag (unchecked).

    The law :func:`reduced_torque_drive` realises as a state-space system; simulators call
    this function so the lag is written once.

    Parameters
    ----------
    T_ref, T_e : array_like
        Commanded and produced electromagnetic torques, N·m.
    bandwidth : float
        ``w_c``, the current-loop bandwidth, rad/s.

    Returns
    -------
    numpy.ndarray
        ``dT_e/dt``, N·m/s.

    Examples
    --------
    >>> torque_lag_rate(np.array([2.0]), np.array([1.0]), 100.0).tolist()
    [100.0]
    """
    return bandwidth * (T_ref - T_e)


def torque_lag_held(
    T_e0: NDArray[np.float64], T_ref: NDArray[np.float64], bandwidth: float, t: float
) -> NDArray[np.float64]:
    """The lag's exact response ``t`` seconds after ``T_e0`` with ``T_ref`` held (unchecked).

    ``T_e(t) = T_ref + (T_e0 - T_ref) exp(-w_c t)``, the solution of
    :func:`torque_lag_rate` over a zero-order-hold interval.

    Parameters
    ----------
    T_e0 : numpy.ndarray
        Torques at the start of the interval, N·m.
    T_ref : numpy.ndarray
        The held command, N·m.
    bandwidth : float
        ``w_c``, rad/s.
    t : float
        Time since the start of the interval, s.

    Returns
    -------
    numpy.ndarray
        ``T_e(t)``, N·m.

    Examples
    --------
    >>> round(float(torque_lag_held(np.array([0.0]), np.array([1.0]), 1.0, 1.0)[0]), 6)
    0.632121
    """
    return T_ref + (T_e0 - T_ref) * math.exp(-bandwidth * t)


def reduced_torque_drive(
    params: InductionMotorParams,
    tuning: FocTuning | None = None,
    *,
    mechanical: bool = False,
    J: float | None = None,
    name: str = "drive",
) -> control.StateSpace:
    """Torque-controlled drive as a first-order lag, :func:`control.ss`.

    Parameters
    ----------
    params : InductionMotorParams
        The machine (for the torque constant and, with ``mechanical``, the inertia).
    tuning : FocTuning, optional
        Gains of the drive it approximates (``current_bandwidth`` is the lag's corner).
    mechanical : bool, optional
        False (default): states ``T_e``; inputs ``T_ref``; outputs ``T_e`` (N·m) and
        ``i_sq`` (A).  True: adds the rotor ``J dω/dt = T_e - tau_load - B ω``: inputs
        ``T_ref, tau_load``, states ``T_e, omega_m``, outputs ``omega_m, T_e, i_sq``.
    J : float, optional
        Inertia on the rotor, kg·m² (default: the rotor's own).
    name : str, optional
        System name.

    Returns
    -------
    control.StateSpace

    Examples
    --------
    >>> from rplik.drives import load_motor
    >>> drv = reduced_torque_drive(load_motor("Imc112M04"))
    >>> float(drv.dcgain()[0, 0])
    1.0
    """
    params = _check_params(params, "reduced_torque_drive")
    tuning = FocTuning() if tuning is None else tuning
    g = tuning.gains(params)
    wc, kt = tuning.current_bandwidth, g["k_t"]
    if not mechanical:
        return control.ss(
            [[-wc]],
            [[wc]],
            [[1.0], [1.0 / kt]],
            [[0.0], [0.0]],
            inputs=["T_ref"],
            outputs=["T_e", "i_sq"],
            states=["T_e"],
            name=name,
        )
    j = params.J if J is None else check_positive(J, "J", "reduced_torque_drive")
    a = [[-wc, 0.0], [1.0 / j, -params.B / j]]
    b = [[wc, 0.0], [0.0, -1.0 / j]]
    c = [[0.0, 1.0], [1.0, 0.0], [1.0 / kt, 0.0]]
    return control.ss(
        a,
        b,
        c,
        np.zeros((3, 2)),
        inputs=["T_ref", "tau_load"],
        outputs=["omega_m", "T_e", "i_sq"],
        states=["T_e", "omega_m"],
        name=name,
    )


def reduced_speed_drive(
    params: InductionMotorParams,
    tuning: FocTuning | None = None,
    *,
    name: str = "drive",
) -> control.StateSpace:
    """Speed-controlled drive: PI speed loop around the first-order torque lag and the rotor.

    Same PI gains as :func:`rplik.drives.foc_controller` in speed mode.

    Parameters
    ----------
    params : InductionMotorParams
        The machine.
    tuning : FocTuning, optional
        Gains.
    name : str, optional
        System name.

    Returns
    -------
    control.StateSpace
        Inputs ``omega_ref`` (rad/s), ``tau_load`` (N·m); states ``T_e, omega_m, xi_w``;
        outputs ``omega_m`` (rad/s), ``T_e`` (N·m), ``i_sq`` (A).

    Examples
    --------
    >>> from rplik.drives import load_motor
    >>> drv = reduced_speed_drive(load_motor("Imc112M04"))
    >>> round(float(drv.dcgain()[0, 0]), 9)
    1.0
    """
    params = _check_params(params, "reduced_speed_drive")
    tuning = FocTuning() if tuning is None else tuning
    g = tuning.gains(params)
    wc, kt, kp, ki = tuning.current_bandwidth, g["k_t"], g["kp_w"], g["ki_w"]
    j, b = params.J, params.B
    # T_cmd = kp (w_ref - w) + ki xi ;  dT/dt = wc (T_cmd - T)
    a = [[-wc, -wc * kp, wc * ki], [1.0 / j, -b / j, 0.0], [0.0, -1.0, 0.0]]
    bm = [[wc * kp, 0.0], [0.0, -1.0 / j], [1.0, 0.0]]
    c = [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [1.0 / kt, 0.0, 0.0]]
    return control.ss(
        a,
        bm,
        c,
        np.zeros((3, 2)),
        inputs=["omega_ref", "tau_load"],
        outputs=["omega_m", "T_e", "i_sq"],
        states=["T_e", "omega_m", "xi_w"],
        name=name,
    )
