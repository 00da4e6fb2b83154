"""The squirrel-cage induction machine as a python-control nonlinear I/O system.

Model: the standard dq (Park) model in a reference frame that turns at the electrical
angular speed ``w_frame`` (an input, so one model serves the synchronous frame of a
grid-fed machine and the rotor-flux frame of a field-oriented drive).  Amplitude-invariant
transform: a balanced set of phase voltages of peak ``V`` appears as ``|v_dq| = V``, the
electrical power is ``1.5 (v_d i_d + v_q i_q)`` and the torque
``T_e = 1.5 p (psi_sd i_sq - psi_sq i_sd)``.

States (flux linkages, Wb; speed, rad/s)::

    d psi_s/dt = v_s - Rs i_s - j w psi_s
    d psi_r/dt =     - Rr i_r - j (w - p w_m) psi_r
    J d w_m/dt = T_e - tau_load - B w_m
    [psi_s; psi_r] = [[Ls, Lm], [Lm, Lr]] [i_s; i_r]

``j`` rotates a dq vector by +90 degrees.
"""

from __future__ import annotations

import math

import control
import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import check_positive
from rplik.drives.params import InductionMotorParams, resistances_at
from rplik.exceptions import ParameterError

__all__ = [
    "MOTOR_INPUTS",
    "MOTOR_OUTPUTS",
    "MOTOR_STATES",
    "currents_from_fluxes",
    "electrical_power",
    "equivalent_circuit",
    "induction_motor",
    "magnetic_energy",
]

MOTOR_STATES = ("psi_sd", "psi_sq", "psi_rd", "psi_rq", "omega_m")
MOTOR_INPUTS = ("v_sd", "v_sq", "w_frame", "tau_load")
MOTOR_OUTPUTS = ("omega_m", "T_e", "i_sd", "i_sq", "psi_rd", "psi_rq")


def _check_params(params: object, owner: str) -> InductionMotorParams:
    if not isinstance(params, InductionMotorParams):
        raise ParameterError(
            f"The 'params' argument of {owner} must be an InductionMotorParams. "
            f"Got {type(params).__name__} instead."
        )
    return params


def currents_from_fluxes(
    params: InductionMotorParams, psi: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Stator and rotor dq currents from the four flux linkages.

    Parameters
    ----------
    params : InductionMotorParams
        The machine.
    psi : array_like, shape (..., 4)
        ``(psi_sd, psi_sq, psi_rd, psi_rq)``, Wb (time-first when a trajectory).

    Returns
    -------
    i_s, i_r : numpy.ndarray, shape (..., 2)
        Stator and rotor dq currents, A (peak, amplitude-invariant).

    Examples
    --------
    >>> from rplik.drives import load_motor
    >>> m = load_motor("Imc112M04")
    >>> i_s, i_r = currents_from_fluxes(m, [m.Ls, 0.0, m.Lm, 0.0])
    >>> np.round(i_s, 12).tolist(), np.round(i_r, 12).tolist()
    ([1.0, 0.0], [0.0, 0.0])
    """
    psi = np.asarray(psi, dtype=float)
    det = params.Ls * params.Lr - params.Lm**2
    psi_s, psi_r = psi[..., 0:2], psi[..., 2:4]
    i_s = (params.Lr * psi_s - params.Lm * psi_r) / det
    i_r = (params.Ls * psi_r - params.Lm * psi_s) / det
    return i_s, i_r


def magnetic_energy(params: InductionMotorParams, psi: ArrayLike) -> NDArray[np.float64]:
    """Magnetic energy stored in the machine, ``0.75 (i_s·psi_s + i_r·psi_r)``, J.

    Parameters
    ----------
    params : InductionMotorParams
        The machine.
    psi : array_like, shape (..., 4)
        Flux linkages ``(psi_sd, psi_sq, psi_rd, psi_rq)``, Wb.

    Returns
    -------
    numpy.ndarray, shape (...)
        Energy, J.

    Examples
    --------
    >>> from rplik.drives import load_motor
    >>> m = load_motor("Imc112M04")
    >>> float(magnetic_energy(m, [m.Ls, 0.0, m.Lm, 0.0])) == 0.75 * m.Ls
    True
    """
    psi = np.asarray(psi, dtype=float)
    i_s, i_r = currents_from_fluxes(params, psi)
    return 0.75 * (np.sum(i_s * psi[..., 0:2], axis=-1) + np.sum(i_r * psi[..., 2:4], axis=-1))


def electrical_power(v_s: ArrayLike, i_s: ArrayLike) -> NDArray[np.float64]:
    """Electrical input power ``1.5 (v_sd i_sd + v_sq i_sq)`` of the dq model, W.

    Parameters
    ----------
    v_s, i_s : array_like, shape (..., 2)
        dq stator voltage (V) and current (A), amplitude-invariant.

    Returns
    -------
    numpy.ndarray, shape (...)
        Power, W.

    Examples
    --------
    >>> float(electrical_power([326.6, 0.0], [10.0, 0.0]))
    4899.0
    """
    return 1.5 * np.sum(np.asarray(v_s, float) * np.asarray(i_s, float), axis=-1)


def _motor_rhs(params: InductionMotorParams, x, u, omega_m, mechanical: bool, rs=None, rr=None):
    """The dq model's rates; ``rs``, ``rr`` (ohm) replace the record's resistances if given."""
    rs = params.Rs if rs is None else rs
    rr = params.Rr if rr is None else rr
    p = params.pole_pairs
    i_s, i_r = currents_from_fluxes(params, x[:4])
    v_sd, v_sq, w = u[0], u[1], u[2]
    psd, psq, prd, prq = x[0], x[1], x[2], x[3]
    w_slip = w - p * omega_m
    d = [
        v_sd - rs * i_s[0] + w * psq,
        v_sq - rs * i_s[1] - w * psd,
        -rr * i_r[0] + w_slip * prq,
        -rr * i_r[1] - w_slip * prd,
    ]
    if mechanical:
        t_e = 1.5 * p * (psd * i_s[1] - psq * i_s[0])
        d.append((t_e - u[3] - params.B * omega_m) / params.J)
    return np.array(d)


def induction_motor(
    params: InductionMotorParams,
    *,
    mechanical: bool = True,
    temperature_input: bool = False,
    name: str = "motor",
) -> control.NonlinearIOSystem:
    """The dq induction machine as a :func:`control.nlsys`.

    Parameters
    ----------
    params : InductionMotorParams
        The machine.
    mechanical : bool, optional
        With True (default) the rotor speed ``omega_m`` is a state driven by
        ``J dω/dt = T_e - tau_load - B ω``; inputs ``v_sd, v_sq, w_frame, tau_load``.
        With False the speed is an input (the rotor is part of a larger mechanism, e.g. a
        manipulator joint): inputs ``v_sd, v_sq, w_frame, omega_m``, states the four fluxes.
    temperature_input : bool, optional
        With True the winding temperature is a last input ``T_C`` (degC) and the resistances
        follow it by :func:`rplik.drives.params.resistances_at` (a record with temperature
        data only, e.g. ``"Imc112M04"``): the machine heats or cools during a run.
    name : str, optional
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        States ``psi_sd, psi_sq, psi_rd, psi_rq`` (Wb) [and ``omega_m`` (rad/s)];
        inputs ``v_sd, v_sq`` (V), ``w_frame`` (electrical rad/s), ``tau_load`` (N·m) or
        ``omega_m`` (rad/s); outputs ``omega_m`` (rad/s), ``T_e`` (N·m), ``i_sd, i_sq``
        (A), ``psi_rd, psi_rq`` (Wb). Parameter ``motor`` (default: ``params``) may be
        overridden in ``control.input_output_response(..., params=)``.

    Examples
    --------
    Direct-on-line start of the 4 kW machine, synchronous frame, no load:

    >>> import control, numpy as np
    >>> from rplik.drives import load_motor
    >>> m = load_motor("Imc112M04", temperature_C=95.0)
    >>> sys = induction_motor(m)
    >>> t = np.linspace(0.0, 0.6, 601)
    >>> u = np.array([m.V_phase_peak, 0.0, m.omega_s, 0.0])[:, None] * np.ones(t.size)
    >>> res = control.input_output_response(sys, t, u, np.zeros(5), solve_ivp_method="LSODA")
    >>> bool(abs(res.outputs[0, -1] - m.synchronous_speed) < 0.5)
    True
    """
    params = _check_params(params, "induction_motor")
    if temperature_input:
        resistances_at(params, 20.0)  # refuses a record without temperature data
    thermal = ["T_C"] if temperature_input else []

    def resistances(m, u):  # type: ignore[no-untyped-def]
        return resistances_at(m, u[-1]) if temperature_input else (None, None)

    checked = [params]  # the last 'motor' params seen, checked

    def motor(prm):  # type: ignore[no-untyped-def]
        m = prm.get("motor", params)
        if m is not checked[0]:
            checked[0] = _check_params(m, "induction_motor")
        return checked[0]

    def outputs(m, x, u, omega_m):  # type: ignore[no-untyped-def]
        i_s, _ = currents_from_fluxes(m, x[:4])
        t_e = 1.5 * m.pole_pairs * (x[0] * i_s[1] - x[1] * i_s[0])
        return np.array([omega_m, t_e, i_s[0], i_s[1], x[2], x[3]])

    if mechanical:

        def updfcn(t, x, u, prm):
            m = motor(prm)
            return _motor_rhs(m, x, u, x[4], True, *resistances(m, u))

        def outfcn(t, x, u, prm):
            return outputs(motor(prm), x, u, x[4])

        return control.nlsys(
            updfcn,
            outfcn,
            inputs=[*MOTOR_INPUTS, *thermal],
            outputs=list(MOTOR_OUTPUTS),
            states=list(MOTOR_STATES),
            params={"motor": params},
            name=name,
        )

    def updfcn_e(t, x, u, prm):
        m = motor(prm)
        return _motor_rhs(m, x, u, u[3], False, *resistances(m, u))

    def outfcn_e(t, x, u, prm):
        return outputs(motor(prm), x, u, u[3])

    return control.nlsys(
        updfcn_e,
        outfcn_e,
        inputs=["v_sd", "v_sq", "w_frame", "omega_m", *thermal],
        outputs=list(MOTOR_OUTPUTS),
        states=list(MOTOR_STATES[:4]),
        params={"motor": params},
        name=name,
    )


def equivalent_circuit(
    params: InductionMotorParams,
    slip: float,
    V_line_rms: float | None = None,
    f_Hz: float | None = None,
) -> dict[str, float]:
    """Steady state from the classical per-phase T-equivalent circuit (phasors).

    ``Z = Rs + j X_ls + (j X_m) || (Rr/s + j X_lr)``, ``I_s = V_ph / Z``, air-gap power
    ``P_ag = 3 |I_r|² Rr / s``, torque ``T_e = P_ag / ω_sync`` (mechanical synchronous speed).

    Parameters
    ----------
    params : InductionMotorParams
        The machine.
    slip : float
        Slip ``s = (ω_sync - ω_m) / ω_sync``, nonzero.
    V_line_rms : float, optional
        Line-to-line rms voltage, V (default: rated).
    f_Hz : float, optional
        Supply frequency, Hz (default: rated).

    Returns
    -------
    dict
        ``I_s_rms`` (A), ``I_r_rms`` (A), ``T_e`` (N·m), ``P_in`` (W), ``power_factor``,
        ``omega_m`` (rad/s).

    Examples
    --------
    >>> from rplik.drives import load_motor
    >>> m = load_motor("Imc112M04", temperature_C=95.0)
    >>> ec = equivalent_circuit(m, m.rated_slip)
    >>> round(ec["I_s_rms"], 2), round(ec["T_e"], 2)
    (8.38, 27.16)
    """
    params = _check_params(params, "equivalent_circuit")
    s = float(slip)
    if not math.isfinite(s) or s == 0.0:
        raise ParameterError(
            f"The 'slip' argument of equivalent_circuit must be a finite nonzero float. "
            f"Got {slip!r} instead."
        )
    v_line = params.V_line_rms if V_line_rms is None else check_positive(V_line_rms, "V_line_rms")
    f = params.f_Hz if f_Hz is None else check_positive(f_Hz, "f_Hz")
    w = 2.0 * math.pi * f
    v_ph = v_line / math.sqrt(3.0)
    z_r = params.Rr / s + 1j * w * params.Llr
    z_m = 1j * w * params.Lm
    z = params.Rs + 1j * w * params.Lls + z_m * z_r / (z_m + z_r)
    i_s = v_ph / z
    i_r = i_s * z_m / (z_m + z_r)
    p_ag = 3.0 * abs(i_r) ** 2 * params.Rr / s
    w_sync = w / params.pole_pairs
    s_in = 3.0 * v_ph * np.conj(i_s)
    return {
        "I_s_rms": float(abs(i_s)),
        "I_r_rms": float(abs(i_r)),
        "T_e": float(p_ag / w_sync),
        "P_in": float(s_in.real),
        "power_factor": float(s_in.real / abs(s_in)),
        "omega_m": float(w_sync * (1.0 - s)),
    }
