"""Indirect rotor-flux-oriented (field-oriented) control of the induction machine.

The controller works in the rotor-flux frame.  A current-model flux observer
``d psi_hat/dt = (Rr/Lr)(Lm i_sd - psi_hat)`` gives the flux magnitude and the slip
``w_sl = Rr Lm i_sq / (Lr psi_hat)``; the frame speed ``w_frame = p w_m + w_sl`` is fed to
the dq motor model (which is written in an arbitrary frame, so no angle is needed).  With
``R_sigma = Rs + Rr Lm²/Lr²`` the stator current obeys, in that frame,

``sigma Ls di_s/dt = v_s - R_sigma i_s - j w sigma Ls i_s``
``+ (Lm Rr/Lr²) psi_r - j (Lm/Lr) p w_m psi_r``

so the controller adds the decoupling voltages and closes two PI current loops with
``Kp = sigma Ls w_c``, ``Ki = R_sigma w_c`` (pole-zero cancellation): each closed current
loop is then ``w_c / (s + w_c)``.  The torque command becomes a q-current command
``i_sq* = T* / (1.5 p (Lm/Lr) psi_hat)``, the d-current command holds the flux at
``psi_ref``.  In speed mode an outer PI loop turns a speed error into ``T*``.

Inverter limits (:class:`FocTuning` ``i_max``, ``v_max``; none by default, an ideal
inverter).  The current command is limited to ``|i_s*| <= i_max`` with the d axis first
(flux is kept, ``i_sq*`` gets what is left), so ``T_cmd`` is the torque actually asked for.
The voltage vector is limited to ``|v_s| <= v_max`` by scaling it (its direction is kept;
``v_max = V_dc / sqrt(3)`` is the linear range of space-vector modulation).  While a limit
acts, the integrators are corrected by back-calculation (Åström and Hägglund): each
integrator also integrates ``(limited - unlimited) / (K_i T_t)`` with the tracking time
``T_t`` equal to the loop's own time constant (``1 / w_c`` for the current loops,
``1 / w_w`` for the speed loop), so they do not wind up.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
from numpy.typing import NDArray

from rplik._validation import check_choice, check_positive
from rplik.drives.motor import _check_params, induction_motor
from rplik.drives.params import InductionMotorParams
from rplik.exceptions import ParameterError

__all__ = ["FocTuning", "foc_controller", "foc_drive", "foc_initial_state", "rated_flux"]


def rated_flux(params: InductionMotorParams) -> float:
    """Rotor flux at no load on the rated supply, ``Lm V_peak / (w_s Ls)``, Wb (approximately).

    Parameters
    ----------
    params : InductionMotorParams
        The machine (inductances in H, rated supply voltage and frequency).

    Returns
    -------
    float
        Rotor flux linkage, Wb (dq amplitude).

    Examples
    --------
    >>> from rplik.drives import load_motor
    >>> round(rated_flux(load_motor("Imc112M04")), 3)
    0.995
    """
    return params.Lm * params.V_phase_peak / (params.omega_s * params.Ls)


@dataclass(frozen=True)
class FocTuning:
    """Gains of the field-oriented drive.

    Parameters
    ----------
    current_bandwidth : float
        Closed current-loop bandwidth ``w_c``, rad/s (default 2π·300).
    speed_bandwidth : float
        Speed-loop design frequency ``w_w``, rad/s (speed mode only; default 2π·5).
    psi_ref : float or None
        Rotor-flux reference, Wb (None: :func:`rated_flux`).
    J_speed : float or None
        Inertia the speed PI is designed for, kg·m² (None: the rotor inertia).
    i_max : float or None
        Largest stator current magnitude ``|i_s|`` the inverter may ask for, A (dq amplitude,
        the phase peak; None: no limit). Must exceed the magnetising current ``psi_ref / Lm``.
    v_max : float or None
        Largest stator voltage magnitude ``|v_s|``, V (dq amplitude, the phase peak; e.g.
        ``V_dc / sqrt(3)``; None: no limit).
    anti_windup : bool
        Correct the integrators by back-calculation while a limit acts (default True; False
        only to show what wind-up does).

    Examples
    --------
    >>> FocTuning().current_bandwidth > 0
    True
    >>> FocTuning(i_max=25.0, v_max=325.0).v_max
    325.0
    """

    current_bandwidth: float = 2.0 * math.pi * 300.0
    speed_bandwidth: float = 2.0 * math.pi * 5.0
    psi_ref: float | None = None
    J_speed: float | None = None
    i_max: float | None = None
    v_max: float | None = None
    anti_windup: bool = True

    def __post_init__(self) -> None:
        check_positive(self.current_bandwidth, "current_bandwidth", "FocTuning")
        check_positive(self.speed_bandwidth, "speed_bandwidth", "FocTuning")
        for name in ("psi_ref", "J_speed", "i_max", "v_max"):
            if getattr(self, name) is not None:
                check_positive(getattr(self, name), name, "FocTuning")
        if not isinstance(self.anti_windup, bool):
            raise ParameterError(
                f"The 'anti_windup' parameter of FocTuning must be a bool. "
                f"Got {self.anti_windup!r} instead."
            )

    def gains(self, params: InductionMotorParams) -> dict[str, float]:
        """Numerical gains for ``params``: current PI, speed PI, flux and torque constant."""
        ls, lr, lm = params.Ls, params.Lr, params.Lm
        sig_ls = params.sigma * ls
        r_sig = params.Rs + params.Rr * lm**2 / lr**2
        wc = self.current_bandwidth
        psi = rated_flux(params) if self.psi_ref is None else self.psi_ref
        j = params.J if self.J_speed is None else self.J_speed
        ww = self.speed_bandwidth
        return {
            "kp_i": sig_ls * wc,
            "ki_i": r_sig * wc,
            "psi_ref": psi,
            "k_t": 1.5 * params.pole_pairs * lm / lr * psi,
            "kp_w": 2.0 * ww * j,
            "ki_w": ww**2 * j,
        }


def foc_controller(
    params: InductionMotorParams,
    tuning: FocTuning | None = None,
    *,
    mode: str = "torque",
    rotor_resistance_input: bool = False,
    name: str = "foc",
) -> control.NonlinearIOSystem:
    """The field-oriented controller as a :func:`control.nlsys`.

    Parameters
    ----------
    params : InductionMotorParams
        The machine the controller is tuned for (its parameters are assumed known).
    tuning : FocTuning, optional
        Gains (default :class:`FocTuning`).
    mode : {"torque", "speed"}
        ``"torque"``: the command input is ``T_ref`` (N·m); ``"speed"``: ``omega_ref`` (rad/s)
        through a PI speed loop.
    rotor_resistance_input : bool, optional
        With True the rotor resistance the controller assumes is a last input ``Rr_hat``
        (ohm), e.g. from an online estimator (:func:`rplik.ctrl.rotor_time_constant_block`):
        it replaces ``params.Rr`` in the flux observer, the slip and the decoupling voltage;
        the current PI gains stay those designed for ``params``.
    name : str, optional
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``T_ref`` or ``omega_ref``, ``i_sd, i_sq`` (A), ``omega_m`` (rad/s)
        [, ``Rr_hat`` (ohm)];
        outputs ``v_sd, v_sq`` (V, limited), ``w_frame`` (rad/s), ``T_cmd`` (N·m, limited);
        states ``psi_hat`` (Wb), ``xi_d, xi_q`` (A·s) [, ``xi_w`` (rad)]. Parameters
        ``motor`` and ``tuning`` (default: the arguments) may be overridden in
        ``control.input_output_response(..., params=)``.

    Examples
    --------
    >>> from rplik.drives import load_motor
    >>> ctrl = foc_controller(load_motor("Imc112M04"))
    >>> ctrl.input_labels
    ['T_ref', 'i_sd', 'i_sq', 'omega_m']
    """
    params = _check_params(params, "foc_controller")
    check_choice(mode, "mode", ("torque", "speed"), "foc_controller")
    tuning = FocTuning() if tuning is None else tuning
    speed = mode == "speed"

    def laws(params, tuning):  # type: ignore[no-untyped-def]
        """The controller's equations for one machine and tuning."""
        g = tuning.gains(params)
        p, lr, lm = params.pole_pairs, params.Lr, params.Lm
        sig_ls = params.sigma * params.Ls
        kp, ki, psi_ref = g["kp_i"], g["ki_i"], g["psi_ref"]
        k_flux = 1.5 * p * lm / lr
        i_d_ref = psi_ref / lm
        i_max = math.inf if tuning.i_max is None else float(tuning.i_max)
        v_max = math.inf if tuning.v_max is None else float(tuning.v_max)
        if i_max <= i_d_ref:
            raise ParameterError(
                f"The 'i_max' parameter of FocTuning ({i_max:g} A) must exceed the magnetising "
                f"current psi_ref / Lm = {i_d_ref:.4g} A, or no torque current is left."
            )
        i_q_max = math.sqrt(i_max**2 - i_d_ref**2)
        # back-calculation gains: 1 / (K_i T_t), T_t the loop's time constant
        aw_i = tuning.current_bandwidth / ki if tuning.anti_windup else 0.0
        aw_w = tuning.speed_bandwidth / g["ki_w"] if tuning.anti_windup else 0.0

        def parts(x, u):
            rr = u[4] if rotor_resistance_input else params.Rr
            psi = max(x[0], 1e-3 * psi_ref)
            t_free = g["kp_w"] * (u[0] - u[3]) + g["ki_w"] * x[3] if speed else u[0]
            i_q_free = t_free / (k_flux * psi)
            i_q_ref = min(max(i_q_free, -i_q_max), i_q_max)
            t_cmd = i_q_ref * k_flux * psi
            e_d, e_q = i_d_ref - u[1], i_q_ref - u[2]
            i_sd, i_sq, w_m = u[1], u[2], u[3]
            w = p * w_m + rr * lm * i_sq / (lr * psi)
            v_d = kp * e_d + ki * x[1] - w * sig_ls * i_sq - lm * rr / lr**2 * psi
            v_q = kp * e_q + ki * x[2] + w * sig_ls * i_sd + lm / lr * p * w_m * psi
            scale = min(1.0, v_max / max(math.hypot(v_d, v_q), 1e-300))
            return psi, t_free, t_cmd, e_d, e_q, w, v_d, v_q, scale

        def rates(x, u):
            _, t_free, t_cmd, e_d, e_q, _, v_d, v_q, scale = parts(x, u)
            rr = u[4] if rotor_resistance_input else params.Rr
            d = [
                rr / lr * (lm * u[1] - x[0]),
                e_d + aw_i * (scale - 1.0) * v_d,
                e_q + aw_i * (scale - 1.0) * v_q,
            ]
            if speed:
                d.append(u[0] - u[3] + aw_w * (t_cmd - t_free))
            return np.array(d)

        def outs(x, u):
            _, _, t_cmd, _, _, w, v_d, v_q, scale = parts(x, u)
            return np.array([scale * v_d, scale * v_q, w, t_cmd])

        return rates, outs

    cache = [(params, tuning, *laws(params, tuning))]  # the laws of the last params seen

    def current(prm):  # type: ignore[no-untyped-def]
        m, tu = prm.get("motor", params), prm.get("tuning", tuning)
        if m is not cache[0][0] or tu is not cache[0][1]:
            if not isinstance(tu, FocTuning):
                raise ParameterError(
                    f"The 'tuning' parameter of foc_controller must be a FocTuning. "
                    f"Got {type(tu).__name__} instead."
                )
            cache[0] = (m, tu, *laws(_check_params(m, "foc_controller"), tu))
        return cache[0]

    def updfcn(t, x, u, prm):
        return current(prm)[2](x, u)

    def outfcn(t, x, u, prm):
        return current(prm)[3](x, u)

    states = ["psi_hat", "xi_d", "xi_q"] + (["xi_w"] if speed else [])
    return control.nlsys(
        updfcn,
        outfcn,
        inputs=["omega_ref" if speed else "T_ref", "i_sd", "i_sq", "omega_m"]
        + (["Rr_hat"] if rotor_resistance_input else []),
        outputs=["v_sd", "v_sq", "w_frame", "T_cmd"],
        states=states,
        params={"motor": params, "tuning": tuning},
        name=name,
    )


def foc_drive(
    params: InductionMotorParams,
    tuning: FocTuning | None = None,
    *,
    mode: str = "torque",
    mechanical: bool = True,
    name: str = "drive",
) -> control.InterconnectedSystem:
    """Motor and field-oriented controller connected with :func:`control.interconnect`.

    Parameters
    ----------
    params : InductionMotorParams
        The machine (the controller is tuned with the same parameters).
    tuning : FocTuning, optional
        Gains.
    mode : {"torque", "speed"}
        Command input ``T_ref`` (N·m) or ``omega_ref`` (rad/s).
    mechanical : bool, optional
        True: the rotor speed is a state (input ``tau_load``, N·m).  False: the speed is an
        input ``omega_m`` (rad/s) imposed by the driven mechanism.
    name : str, optional
        System name.

    Returns
    -------
    control.InterconnectedSystem
        Inputs ``(T_ref | omega_ref, tau_load | omega_m)``; outputs ``omega_m`` (rad/s),
        ``T_e`` (N·m), ``i_sd, i_sq`` (A), ``psi_rd, psi_rq`` (Wb), ``T_cmd`` (N·m, after the
        current limit) and the applied voltages ``v_sd, v_sq`` (V, after the voltage limit).
        States: the motor's (``motor_psi_sd``, ...) then the controller's.

    Examples
    --------
    >>> import control, numpy as np
    >>> from rplik.drives import load_motor
    >>> m = load_motor("Imc112M04", temperature_C=95.0)
    >>> drv = foc_drive(m)
    >>> x0 = foc_initial_state(drv, m)
    >>> t = np.linspace(0.0, 0.02, 201)
    >>> u = np.vstack([np.full(t.size, 10.0), np.zeros(t.size)])
    >>> res = control.input_output_response(drv, t, u, x0, solve_ivp_method="LSODA")
    >>> bool(abs(res.outputs[1, -1] - 10.0) < 0.05)
    True
    """
    params = _check_params(params, "foc_drive")
    motor = induction_motor(params, mechanical=mechanical, name="motor")
    ctrl = foc_controller(params, tuning, mode=mode, name="foc")
    cmd = "omega_ref" if mode == "speed" else "T_ref"
    ext = "tau_load" if mechanical else "omega_m"
    conns = [
        ["motor.v_sd", "foc.v_sd"],
        ["motor.v_sq", "foc.v_sq"],
        ["motor.w_frame", "foc.w_frame"],
        ["foc.i_sd", "motor.i_sd"],
        ["foc.i_sq", "motor.i_sq"],
    ]
    if mechanical:
        conns.append(["foc.omega_m", "motor.omega_m"])
        inplist = [["foc." + cmd], ["motor.tau_load"]]
    else:
        inplist = [["foc." + cmd], ["motor.omega_m", "foc.omega_m"]]
    outputs = ["omega_m", "T_e", "i_sd", "i_sq", "psi_rd", "psi_rq", "T_cmd", "v_sd", "v_sq"]
    outlist = ["motor." + o for o in outputs[:6]] + ["foc.T_cmd", "foc.v_sd", "foc.v_sq"]
    return control.interconnect(
        [motor, ctrl],
        connections=conns,
        inplist=inplist,
        inputs=[cmd, ext],
        outlist=outlist,
        outputs=outputs,
        name=name,
    )


def foc_initial_state(
    drive: control.InputOutputSystem,
    params: InductionMotorParams,
    tuning: FocTuning | None = None,
    *,
    omega_m: float = 0.0,
    T_e: float = 0.0,
) -> NDArray[np.float64]:
    """Magnetised steady state of a :func:`foc_drive` at speed ``omega_m`` and torque ``T_e``.

    Parameters
    ----------
    drive : control.InterconnectedSystem
        A system made by :func:`foc_drive` with the same ``params`` and ``tuning``.
    params : InductionMotorParams
        The machine.
    tuning : FocTuning, optional
        Gains used to build ``drive``.
    omega_m : float, optional
        Rotor speed, rad/s.
    T_e : float, optional
        Electromagnetic torque, N·m (the speed loop integrator, if any, is set to supply it).

    Returns
    -------
    numpy.ndarray, shape (n_states,)
        In ``drive.state_labels`` order.

    Examples
    --------
    >>> from rplik.drives import load_motor
    >>> m = load_motor("Imc112M04")
    >>> drv = foc_drive(m)
    >>> foc_initial_state(drv, m).shape
    (8,)
    """
    tuning = FocTuning() if tuning is None else tuning
    g = tuning.gains(params)
    psi = g["psi_ref"]
    ls, lr, lm, p = params.Ls, params.Lr, params.Lm, params.pole_pairs
    i_d = psi / lm
    i_q = T_e / g["k_t"]
    w_sl = params.Rr * lm * i_q / (lr * psi)
    w = p * omega_m + w_sl
    # rotor current from psi_r = Lm i_s + Lr i_r, with psi_r = (psi, 0)
    i_rd, i_rq = (psi - lm * i_d) / lr, -lm * i_q / lr
    psi_sd, psi_sq = ls * i_d + lm * i_rd, ls * i_q + lm * i_rq
    # steady-state stator voltage, and the PI integrator that supplies it
    v_d = params.Rs * i_d - w * psi_sq
    v_q = params.Rs * i_q + w * psi_sd
    sig_ls = params.sigma * ls
    v_pd = v_d + w * sig_ls * i_q + lm * params.Rr / lr**2 * psi
    v_pq = v_q - w * sig_ls * i_d - lm / lr * p * omega_m * psi
    values = {
        "motor_psi_sd": psi_sd,
        "motor_psi_sq": psi_sq,
        "motor_psi_rd": psi,
        "motor_psi_rq": 0.0,
        "motor_omega_m": omega_m,
        "foc_psi_hat": psi,
        "foc_xi_d": v_pd / g["ki_i"],
        "foc_xi_q": v_pq / g["ki_i"],
        "foc_xi_w": T_e / g["ki_w"],
    }
    labels = list(drive.state_labels)
    unknown = [s for s in labels if s not in values]
    if unknown:
        raise ParameterError(
            f"The 'drive' argument of foc_initial_state has states {unknown} that a foc_drive "
            "does not have; build it with foc_drive()."
        )
    return np.array([values[s] for s in labels])
