"""A motor heating under field-oriented control, with the rotor resistance tracked online.

The scenario: a load machine holds the rotor at a constant speed, the drive commands a
constant torque, and the windings heat from ``T_start_C`` to ``T_end_C`` over the run (a ramp,
compressed in time: a real motor takes tens of minutes). The plant is
:func:`rplik.drives.induction_motor` with its temperature as an input (``Rs`` and ``Rr`` follow
:func:`rplik.drives.resistances_at`); the controller is :func:`rplik.drives.foc_controller`
with its rotor resistance as an input ``Rr_hat``, tuned on the commissioned (cold) model.

Two drives run the same heating:

* **tracked**: every ``dt`` the estimator block of
  :func:`rplik.ctrl.rotor_time_constant_block` reads the drive's voltages, currents (with
  sensor noise), frame speed and encoder speed, updates ``1/Tr``, and the controller gets
  ``Rr_hat = Lr / Tr`` (held until the next sample);
* **cold**: ``Rr_hat`` stays at the commissioned value.

The continuous loop (:func:`control.interconnect` of the two) is integrated between samples
with LSODA; the block is stepped with its own ``dynamics``. The result holds the true and the
tracked resistance and the torque each drive makes against its command.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
import pandas as pd
from numpy.typing import NDArray
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

from rplik._validation import check_in_interval, check_positive
from rplik.commissioning.nameplate import nameplate_of
from rplik.commissioning.rotating import MOTOR_FOC_CONNECTIONS
from rplik.ctrl.rotor_time_constant import rotor_time_constant_block
from rplik.drives import FocTuning, InductionMotorParams, load_motor, resistances_at
from rplik.drives.foc import foc_controller, rated_flux
from rplik.drives.motor import induction_motor
from rplik.exceptions import ParameterError, SimulationError

__all__ = ["HeatingLoop", "HeatingResult", "heating_scenario"]

_RTOL, _ATOL = 1e-8, 1e-8


@dataclass(frozen=True)
class HeatingResult:
    """The heating run of :func:`heating_scenario`, sampled at the estimator's rate.

    Attributes
    ----------
    t : numpy.ndarray, shape (n,)
        Sample times, s.
    temperature_C : numpy.ndarray, shape (n,)
        Winding temperature, degC.
    Rr_true, Rr_tracked : numpy.ndarray, shape (n,)
        The plant's rotor resistance and the tracked drive's estimate, ohm (the estimate in
        the controller's own referral; :attr:`Rr_error` compares ``1/Tr``).
    T_ref : numpy.ndarray, shape (n,)
        Torque command, N·m.
    T_tracked, T_cold : numpy.ndarray, shape (n,)
        Torque the machine makes under the tracked and the cold drive, N·m.
    inverse_tr_true, inverse_tr_tracked : numpy.ndarray, shape (n,)
        The plant's ``1/Tr = Rr/Lr`` and the tracked drive's estimate of it, 1/s.

    Examples
    --------
    >>> res = heating_scenario(duration_s=0.5)
    >>> res.t.shape == res.T_cold.shape
    True
    """

    t: NDArray[np.float64]
    temperature_C: NDArray[np.float64]
    Rr_true: NDArray[np.float64]
    Rr_tracked: NDArray[np.float64]
    T_ref: NDArray[np.float64]
    T_tracked: NDArray[np.float64]
    T_cold: NDArray[np.float64]
    inverse_tr_true: NDArray[np.float64]
    inverse_tr_tracked: NDArray[np.float64]

    @property
    def Rr_error(self) -> NDArray[np.float64]:
        """Relative error of the tracked ``1/Tr`` (so of ``Rr`` in any referral)."""
        return self.inverse_tr_tracked / self.inverse_tr_true - 1.0

    @property
    def torque_error_tracked(self) -> NDArray[np.float64]:
        """``T_tracked / T_ref - 1``."""
        return self.T_tracked / self.T_ref - 1.0

    @property
    def torque_error_cold(self) -> NDArray[np.float64]:
        """``T_cold / T_ref - 1``."""
        return self.T_cold / self.T_ref - 1.0

    def summary(self) -> dict[str, float]:
        """Largest tracking error, and each drive's torque error at the end and its largest."""
        return {
            "Rr_error_max": float(np.max(np.abs(self.Rr_error))),
            "Rr_rise": float(self.Rr_true[-1] / self.Rr_true[0] - 1.0),
            "torque_error_tracked_end": float(self.torque_error_tracked[-1]),
            "torque_error_tracked_max": float(np.max(np.abs(self.torque_error_tracked))),
            "torque_error_cold_end": float(self.torque_error_cold[-1]),
            "torque_error_cold_max": float(np.max(np.abs(self.torque_error_cold))),
        }

    def to_frame(self) -> pd.DataFrame:
        """The run as a DataFrame indexed by ``t_s``."""
        return pd.DataFrame(
            {
                "temperature_C": self.temperature_C,
                "Rr_true_ohm": self.Rr_true,
                "Rr_tracked_ohm": self.Rr_tracked,
                "T_ref_Nm": self.T_ref,
                "T_tracked_Nm": self.T_tracked,
                "T_cold_Nm": self.T_cold,
                "Rr_error": self.Rr_error,
            },
            index=pd.Index(self.t, name="t_s"),
        )


class HeatingLoop:
    """The heated machine and its field-oriented controller, wired by hand.

    The same connections as :func:`control.interconnect` makes of the two blocks
    (:meth:`interconnected` builds that system; the tests compare the two), evaluated in the
    order the signals flow: the machine's currents, the controller's voltages and frame speed,
    then both right-hand sides (about three times faster than the general interconnection,
    which resolves its static signals by iteration).

    Parameters
    ----------
    plant : InductionMotorParams
        The machine (with temperature data).
    model : InductionMotorParams
        The controller's model of it.
    tuning : FocTuning
        The controller's gains.

    Examples
    --------
    >>> m = load_motor("Imc112M04")
    >>> loop = HeatingLoop(m, m.at_temperature(20.0), FocTuning())
    >>> loop.nstates
    7
    """

    #: External inputs, in order.
    inputs = ("T_ref", "omega_m", "T_C", "Rr_hat")

    def __init__(
        self, plant: InductionMotorParams, model: InductionMotorParams, tuning: FocTuning
    ) -> None:
        self.motor = induction_motor(plant, mechanical=False, temperature_input=True, name="motor")
        self.foc = foc_controller(
            model, tuning, mode="torque", rotor_resistance_input=True, name="foc"
        )
        self.nstates = self.motor.nstates + self.foc.nstates

    def signals(
        self, t: float, x: NDArray[np.float64], ext: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Outputs ``(v_sd, v_sq, i_sd, i_sq, w_frame, T_e)`` and the motor's input vector."""
        t_ref, w_m, temp, rr_hat = ext
        xm, xc = x[: self.motor.nstates], x[self.motor.nstates :]
        ym = self.motor.output(t, xm, np.array([0.0, 0.0, 0.0, w_m, temp]))
        uc = np.array([t_ref, ym[2], ym[3], w_m, rr_hat])
        yc = self.foc.output(t, xc, uc)
        um = np.array([yc[0], yc[1], yc[2], w_m, temp])
        return np.array([yc[0], yc[1], ym[2], ym[3], yc[2], ym[1]]), um

    def dynamics(
        self, t: float, x: NDArray[np.float64], ext: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """The loop's right-hand side for external inputs ``ext`` (:attr:`inputs`)."""
        t_ref, w_m, _, rr_hat = ext
        _, um = self.signals(t, x, ext)
        xm, xc = x[: self.motor.nstates], x[self.motor.nstates :]
        ym2, ym3 = self.motor.output(t, xm, um)[2:4]
        uc = np.array([t_ref, ym2, ym3, w_m, rr_hat])
        return np.concatenate([self.motor.dynamics(t, xm, um), self.foc.dynamics(t, xc, uc)])

    def interconnected(self) -> control.InterconnectedSystem:
        """The same loop as :func:`control.interconnect` builds it."""
        return control.interconnect(
            [self.motor, self.foc],
            connections=list(MOTOR_FOC_CONNECTIONS),
            inplist=[
                ["foc.T_ref"],
                ["motor.omega_m", "foc.omega_m"],
                ["motor.T_C"],
                ["foc.Rr_hat"],
            ],
            inputs=list(self.inputs),
            outlist=[
                "foc.v_sd",
                "foc.v_sq",
                "motor.i_sd",
                "motor.i_sq",
                "foc.w_frame",
                "motor.T_e",
            ],
            outputs=["v_sd", "v_sq", "i_sd", "i_sq", "w_frame", "T_e"],
            check_unused=False,
        )


def _steady(loop, u: NDArray[np.float64], guess: NDArray[np.float64]) -> NDArray[np.float64]:  # type: ignore[no-untyped-def]
    def residual(x: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray(loop.dynamics(0.0, x, u), dtype=float)

    x, _, ok, msg = fsolve(residual, guess, xtol=1e-13, full_output=True)
    if ok != 1 and np.abs(residual(x)).max() > 1e-8:
        raise SimulationError(f"No steady state of the heating loop: {msg}")
    return x


def heating_scenario(
    motor: str | InductionMotorParams = "Imc112M04",
    *,
    model: InductionMotorParams | None = None,
    duration_s: float = 20.0,
    T_start_C: float = 20.0,
    T_end_C: float = 95.0,
    torque: float = 0.5,
    speed: float = 0.5,
    dt: float = 0.02,
    lam: float = 0.96,
    current_noise_A: float | None = None,
    seed: int | None = 0,
) -> HeatingResult:
    """Heat a motor under field-oriented control, with and without online ``Rr`` tracking.

    Parameters
    ----------
    motor : str or InductionMotorParams
        The plant: a record with temperature data (default ``"Imc112M04"``), its resistances
        stored at 20 degC.
    model : InductionMotorParams, optional
        The drive's commissioned model (default: the plant at ``T_start_C``); e.g. the
        result of :func:`~rplik.commissioning.identify_motor` ``.to_params()``.
    duration_s : float, optional
        Length of the run, s (default 20).
    T_start_C, T_end_C : float, optional
        Winding temperature at the start and the end of the linear ramp, degC.
    torque : float, optional
        Torque command, a fraction of the rated torque (default 0.8).
    speed : float, optional
        Rotor speed held by the load machine, a fraction of the synchronous speed.
    dt : float, optional
        Sample period of the estimator (and of the tracked resistance's hold), s.
    lam : float, optional
        Forgetting factor of the estimator's RLS.
    current_noise_A : float, optional
        Standard deviation of the current noise the estimator sees, A (default: 1.5 steps of
        a 12-bit ADC over three times the rated peak, as :class:`DriveSensors`).
    seed : int, optional
        Seed of that noise.

    Returns
    -------
    HeatingResult

    Raises
    ------
    ParameterError
        For a record without temperature data or a bad argument.

    Examples
    --------
    A short, slow heating (20 to 35 degC in 2 s): the tracked drive keeps the torque, the cold
    one loses it.

    >>> s = heating_scenario(duration_s=2.0, T_end_C=35.0).summary()
    >>> s["Rr_error_max"] < 0.02, abs(s["torque_error_tracked_end"]) < abs(s["torque_error_cold_end"])
    (True, True)
    """
    plant = load_motor(motor) if isinstance(motor, str) else motor
    if not isinstance(plant, InductionMotorParams):
        raise ParameterError(
            "The 'motor' argument of heating_scenario must be a motor name or an "
            f"InductionMotorParams. Got {type(motor).__name__} instead."
        )
    owner = "heating_scenario"
    duration_s = check_positive(duration_s, "duration_s", owner)
    dt = check_positive(dt, "dt", owner)
    check_in_interval(torque, "torque", 0.05, 1.5, owner)
    check_in_interval(speed, "speed", 0.05, 1.0, owner)
    check_in_interval(T_start_C, "T_start_C", -40.0, 200.0, owner)
    check_in_interval(T_end_C, "T_end_C", -40.0, 200.0, owner)
    resistances_at(plant, T_start_C)  # refuses a record without temperature data
    model = plant.at_temperature(T_start_C) if model is None else model
    plate = nameplate_of(plant)
    tuning = FocTuning(psi_ref=rated_flux(model))
    loop = HeatingLoop(plant, model, tuning)
    blk = rotor_time_constant_block(model, dt, lam=lam)
    lr = model.Lr
    sigma = 1.5 * 2.0 * 3.0 * plate.I_peak_A / 4096 if current_noise_A is None else current_noise_A
    rng = np.random.default_rng(seed)
    n = math.floor(duration_s / dt + 1e-9) + 1
    t = np.arange(n) * dt
    temp = T_start_C + (T_end_C - T_start_C) * t / t[-1]

    def ramp(tt: float) -> float:
        return T_start_C + (T_end_C - T_start_C) * tt / t[-1]

    t_ref = torque * plate.rated_power_W / plate.rated_speed
    w_m = speed * plate.synchronous_speed
    rr_true = np.array([resistances_at(plant, T)[1] for T in temp])
    inv_tr_true = rr_true / plant.Lr
    x0 = _steady(
        loop, np.array([t_ref, w_m, T_start_C, model.Rr]), _guess(model, tuning, t_ref, w_m)
    )

    # the cold drive: its inputs are all known ahead, one integration
    def cold_rhs(tt: float, xx: NDArray[np.float64]) -> NDArray[np.float64]:
        return loop.dynamics(tt, xx, np.array([t_ref, w_m, ramp(tt), model.Rr]))

    sol = solve_ivp(
        cold_rhs, (t[0], t[-1]), x0, method="LSODA", dense_output=True, rtol=_RTOL, atol=_ATOL
    )
    if not sol.success:
        raise SimulationError(f"The heating loop (cold Rr) failed: {sol.message}")
    xs = sol.sol(t).T
    t_cold = np.array(
        [
            loop.signals(tk, xk, np.array([t_ref, w_m, ramp(tk), model.Rr]))[0][5]
            for tk, xk in zip(t, xs, strict=True)
        ]
    )
    # the tracked drive: the estimator closes the loop at every sample
    x, rr_hat = x0, model.Rr
    xb = np.asarray(blk.x0, dtype=float).copy()
    t_tracked, rr_tracked = np.empty(n), np.empty(n)
    for k in range(n):
        y = loop.signals(t[k], x, np.array([t_ref, w_m, temp[k], rr_hat]))[0]
        t_tracked[k] = y[5]
        meas = np.array([y[0], y[1], *(y[2:4] + rng.normal(0.0, sigma, 2)), y[4], w_m])
        xb = np.asarray(blk.dynamics(t[k], xb, meas), dtype=float)
        rr_hat = lr * float(xb[0])
        rr_tracked[k] = rr_hat
        if k + 1 < n:
            x = _advance(loop, x, t[k], t[k + 1], (t_ref, w_m, temp[k], temp[k + 1], rr_hat))
    return HeatingResult(
        t=t,
        temperature_C=temp,
        Rr_true=rr_true,
        Rr_tracked=rr_tracked,
        T_ref=np.full(n, t_ref),
        T_tracked=t_tracked,
        T_cold=t_cold,
        inverse_tr_true=inv_tr_true,
        inverse_tr_tracked=rr_tracked / lr,
    )


def _guess(model: InductionMotorParams, tuning: FocTuning, t_ref: float, w_m: float) -> NDArray:
    """Steady state of the loop when the model is exact (a start for Newton)."""
    g = tuning.gains(model)
    psi = g["psi_ref"]
    lm, lr, ls = model.Lm, model.Lr, model.Ls
    i_d, i_q = psi / lm, t_ref / g["k_t"]
    w = model.pole_pairs * w_m + model.Rr * lm * i_q / (lr * psi)
    i_rd, i_rq = (psi - lm * i_d) / lr, -lm * i_q / lr
    psi_sd, psi_sq = ls * i_d + lm * i_rd, ls * i_q + lm * i_rq
    v_d = model.Rs * i_d - w * psi_sq
    v_q = model.Rs * i_q + w * psi_sd
    sig_ls = model.sigma * ls
    v_pd = v_d + w * sig_ls * i_q + lm * model.Rr / lr**2 * psi
    v_pq = v_q - w * sig_ls * i_d - lm / lr * model.pole_pairs * w_m * psi
    return np.array([psi_sd, psi_sq, psi, 0.0, psi, v_pd / g["ki_i"], v_pq / g["ki_i"]])


def _advance(loop, x, t0: float, t1: float, inputs: tuple) -> NDArray[np.float64]:  # type: ignore[no-untyped-def]
    """The loop's state at ``t1``, the temperature ramping and ``Rr_hat`` held."""
    t_ref, w_m, temp0, temp1, rr_hat = inputs

    def rhs(tt: float, xx: NDArray[np.float64]) -> NDArray[np.float64]:
        temp = temp0 + (temp1 - temp0) * (tt - t0) / (t1 - t0)
        return loop.dynamics(tt, xx, np.array([t_ref, w_m, temp, rr_hat]))

    sol = solve_ivp(rhs, (t0, t1), x, method="LSODA", rtol=_RTOL, atol=_ATOL)
    if not sol.success:
        raise SimulationError(f"The heating loop failed at t = {t0} s: {sol.message}")
    return sol.y[:, -1]
