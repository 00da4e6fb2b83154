"""The commissioning tests run on rplik's dq machine, logged as a drive logs them.

Every test drives :func:`rplik.drives.induction_motor` (the python-control ``nlsys``) through
an average-value inverter (the machine sees the commanded voltage):

* at standstill (``dc_injection``, ``standstill_ac``) the model is linear in its fluxes, so its
  own right-hand side evaluated at the unit vectors is its state-space model, exactly; a PI
  current regulator in the stationary frame (tuned from the nameplate alone: a drive does not
  know the motor yet) closes the loop with :func:`control.interconnect`, and
  :func:`control.forced_response` solves it;
* ``no_load`` starts at the model's own equilibrium on the rated supply (Newton on its
  right-hand side; the run-up is not logged) and integrates from there;
* ``speed_steps`` and ``coast_down`` run the machine under rplik's field-oriented controller
  (:func:`rplik.drives.foc_controller`, tuned on the motor: the rotating tests follow the
  standstill ones, and its tuning does not enter what is identified) with two integrators for
  the electrical and mechanical angles, integrated with LSODA (rtol 1e-10) piece by piece
  between the reference's corners.

The true signals are then measured by :class:`~rplik.commissioning.DriveSensors` and written in
the encoder-log schema: ``ua1_V, ub1_V, uc1_V, ia1_A, ib1_A, ic1_A, qm1_rad, w1_rad_s``, with
the test, its settings and schedule, the nameplate and the sensors in the metadata.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import control
import numpy as np
import pandas as pd
from numpy.typing import NDArray
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

from rplik.commissioning.nameplate import Nameplate, nameplate_of
from rplik.commissioning.procedures import (
    CoastDown,
    DcInjection,
    NoLoad,
    SpeedSteps,
    StandstillAc,
    TestSequence,
)
from rplik.commissioning.sensors import DriveSensors, phases
from rplik.drives import FocTuning, InductionMotorParams
from rplik.drives.foc import foc_controller, foc_drive, foc_initial_state
from rplik.drives.motor import MOTOR_STATES, currents_from_fluxes, induction_motor
from rplik.exceptions import ParameterError, SimulationError

__all__ = [
    "LOG_COLUMNS",
    "SimulatedTests",
    "current_regulator",
    "run_sequence",
    "run_test",
    "simulate_tests",
    "standstill_system",
]

#: The columns of a commissioning log (joint 1 is the motor), after the time index ``t_s``.
LOG_COLUMNS = ("ua1_V", "ub1_V", "uc1_V", "ia1_A", "ib1_A", "ic1_A", "qm1_rad", "w1_rad_s")

#: Format version of the commissioning logs' metadata.
LOG_FORMAT = 1

_RTOL, _ATOL = 1e-10, 1e-10

#: A test's true signals: t (n,), v_ab (n, 2), i_ab (n, 2), theta_m (n,).
Signals = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]


# --- standstill: the exact linear model and the current regulator --------------------------------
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

    x = _integrate(rhs, np.zeros(A.shape[0]), t, corners, jac=A)
    y = x @ C.T + np.outer(i_ref(t), d_a)
    return t, y[:, 0:2].copy(), y[:, 2:4].copy(), np.zeros_like(t)


def _time(duration: float, sensors: DriveSensors) -> NDArray[np.float64]:
    n = math.floor(duration * sensors.sample_rate_Hz + 1e-9) + 1
    return np.arange(n) * sensors.dt


def _simulate_dc(test: DcInjection, params, plate, sensors) -> tuple[Signals, list]:
    segments = test.schedule(plate)
    t = _time(test.duration_s, sensors)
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


def _simulate_ac(test: StandstillAc, params, plate, sensors) -> tuple[Signals, list]:
    segments = test.schedule(plate)
    t = _time(test.duration(plate), sensors)

    def i_ref(tt: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.array([sum(_burst(float(v), seg) for seg in segments) for v in tt])

    corners = [c for seg in segments for c in (seg["ramp_start_s"], seg["start_s"], seg["end_s"])]
    return _standstill_run(params, plate, t, i_ref, corners), segments


# --- rotating tests ---------------------------------------------------------------------------
def _integrate(
    rhs: Callable[[float, NDArray[np.float64]], NDArray[np.float64]],
    x0: NDArray[np.float64],
    t: NDArray[np.float64],
    corners: list[float],
    jac: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    """States at ``t`` (n, nx): LSODA piece by piece between the input's corners."""
    edges = sorted({t[0], t[-1], *[c for c in corners if t[0] < c < t[-1]]})
    jacobian = None if jac is None else (lambda tt, xx: jac)
    out = np.empty((t.size, x0.size))
    x = np.asarray(x0, dtype=float)
    for lo, hi in itertools.pairwise(edges):
        sol = solve_ivp(
            rhs,
            (lo, hi),
            x,
            method="LSODA",
            dense_output=True,
            rtol=_RTOL,
            atol=_ATOL,
            jac=jacobian,
        )
        if not sol.success:
            raise SimulationError(
                f"The commissioning simulation failed between t = {lo} and {hi} s: {sol.message}"
            )
        sel = (t >= lo) & (t <= hi)
        out[sel] = sol.sol(t[sel]).T
        x = sol.y[:, -1]
    return out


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


def _simulate_no_load(test: NoLoad, params, plate, sensors) -> tuple[Signals, list]:
    segments = test.schedule(plate)
    seg = segments[0]
    w = 2.0 * math.pi * seg["frequency_Hz"]
    u = np.array([seg["voltage_V"], 0.0, w, 0.0])
    motor = induction_motor(params)
    x0 = np.append(_no_load_equilibrium(params, u), 0.0)

    def rhs(tt: float, x: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.append(motor.dynamics(tt, x[:5], u), x[4])

    t = _time(test.duration_s, sensors)
    x = _integrate(rhs, x0, t, [])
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
            ["motor.v_sd", "foc.v_sd"],
            ["motor.v_sq", "foc.v_sq"],
            ["motor.w_frame", "foc.w_frame"],
            ["foc.i_sd", "motor.i_sd"],
            ["foc.i_sq", "motor.i_sq"],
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


def _simulate_speed_steps(test: SpeedSteps, params, plate, sensors) -> tuple[Signals, list]:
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

    t = _time(segments[-1]["end_s"], sensors)
    x = _integrate(rhs, x0, t, knots_t)
    return _foc_signals(params, foc, t, x, np.interp(t, knots_t, knots_w)), segments


def _simulate_coast_down(test: CoastDown, params, plate, sensors) -> tuple[Signals, list]:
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

    t = _time(segments[0]["end_s"], sensors)
    x = _integrate(rhs, x0, t, [t_off])
    command = np.where(t < t_off, t_hold, 0.0)
    return _foc_signals(params, foc, t, x, command), segments


_SIMULATORS = {
    "dc_injection": _simulate_dc,
    "standstill_ac": _simulate_ac,
    "no_load": _simulate_no_load,
    "speed_steps": _simulate_speed_steps,
    "coast_down": _simulate_coast_down,
}


# --- the log ----------------------------------------------------------------------------------
def _log(
    test: Any,
    signals: Signals,
    segments: list[dict[str, float]],
    plate: Nameplate,
    sensors: DriveSensors,
    rng: np.random.Generator,
    extra: dict[str, Any],
) -> pd.DataFrame:
    t, v_ab, i_ab, theta = signals
    v_abc = np.column_stack(phases(v_ab[:, 0], v_ab[:, 1]))
    i_abc = np.column_stack(phases(i_ab[:, 0], i_ab[:, 1]))
    i_meas = sensors.currents(i_abc, plate.I_peak_A, rng)
    v_meas = sensors.voltages(v_abc, plate.V_line_rms, rng)
    qm, w = sensors.encoder(theta)
    data = np.column_stack([v_meas, i_meas, qm, w])
    df = pd.DataFrame(data, columns=list(LOG_COLUMNS), index=pd.Index(t, name="t_s"))
    df.attrs.update(
        {
            "commissioning_test": test.name,
            "log_format": LOG_FORMAT,
            "settings": test.settings(),
            "segments": [dict(s) for s in segments],
            "nameplate": plate.to_dict(),
            "sensors": {
                "sample_rate_Hz": sensors.sample_rate_Hz,
                "current_range": sensors.current_range,
                "adc_bits": sensors.adc_bits,
                "current_noise_lsb": sensors.current_noise_lsb,
                "pwm_bits": sensors.pwm_bits,
                "dc_link_noise": sensors.dc_link_noise,
                "counts_per_rev": sensors.counts_per_rev,
            },
            "model": "rplik.drives.induction_motor (dq), average-value inverter",
            **extra,
        }
    )
    return df


def run_test(
    test: DcInjection | StandstillAc | NoLoad | SpeedSteps | CoastDown,
    params: InductionMotorParams,
    *,
    plate: Nameplate | None = None,
    sensors: DriveSensors | None = None,
    seed: int | np.random.SeedSequence | None = None,
) -> pd.DataFrame:
    """Run one commissioning test on the dq machine and return its log.

    Parameters
    ----------
    test : DcInjection, StandstillAc, NoLoad, SpeedSteps or CoastDown
        The test and its settings.
    params : InductionMotorParams
        The simulated machine (with its friction ``B``: see
        :func:`~rplik.commissioning.motor_under_test`).
    plate : Nameplate, optional
        What the drive is told (default :func:`~rplik.commissioning.nameplate_of` ``params``).
    sensors : DriveSensors, optional
        The drive's measurements (default :class:`DriveSensors`).
    seed : int or numpy.random.SeedSequence, optional
        Seed of the sensor noise (same seed, same log).

    Returns
    -------
    pandas.DataFrame
        The log: index ``t_s``, columns :data:`LOG_COLUMNS`, metadata in ``attrs``.

    Raises
    ------
    ParameterError
        For a test that is not one of the five, or a motor without a nameplate.
    SimulationError
        If the integration fails.

    Examples
    --------
    >>> from rplik.commissioning import motor_under_test
    >>> log = run_test(DcInjection(hold_s=0.2), motor_under_test("Imc112M04"), seed=1)
    >>> list(log.columns[:3]), log.attrs["commissioning_test"], float(log.index[-1])
    (['ua1_V', 'ub1_V', 'uc1_V'], 'dc_injection', 0.44)
    """
    kinds = (DcInjection, StandstillAc, NoLoad, SpeedSteps, CoastDown)
    if not isinstance(test, kinds):
        raise ParameterError(
            "The 'test' argument of run_test must be a DcInjection, StandstillAc, NoLoad, "
            f"SpeedSteps or CoastDown. Got {type(test).__name__} instead."
        )
    if not isinstance(params, InductionMotorParams):
        raise ParameterError(
            "The 'params' argument of run_test must be an InductionMotorParams. "
            f"Got {type(params).__name__} instead."
        )
    plate = nameplate_of(params) if plate is None else plate
    sensors = DriveSensors() if sensors is None else sensors
    signals, segments = _SIMULATORS[test.name](test, params, plate, sensors)
    seq = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    extra = {"seed": None if seed is None else _seed_record(seq), "motor": params.name}
    return _log(test, signals, segments, plate, sensors, np.random.default_rng(seq), extra)


def _seed_record(seq: np.random.SeedSequence) -> Any:
    entropy = seq.entropy
    return {
        "entropy": int(entropy) if np.isscalar(entropy) else list(entropy),
        "spawn_key": list(seq.spawn_key),
    }


@dataclass(frozen=True)
class SimulatedTests:
    """The true signals of the commissioning tests of one machine, before any sensor.

    The simulation is deterministic and the sensors' noise is drawn afterwards, so one
    simulation serves any number of noise seeds (:meth:`logs`).

    Attributes
    ----------
    params : InductionMotorParams
        The simulated machine.
    plate : Nameplate
        What the drive was told.
    sensors : DriveSensors
        The measurement chain the logs apply.
    runs : dict
        By test name: ``(test, signals, segments)``.

    Examples
    --------
    >>> from rplik.commissioning import motor_under_test
    >>> sim = simulate_tests(motor_under_test("Imc112M04"), TestSequence.short())
    >>> a, b = sim.logs(seed=1), sim.logs(seed=2)
    >>> bool((a["no_load"].values != b["no_load"].values).any())
    True
    """

    params: InductionMotorParams
    plate: Nameplate
    sensors: DriveSensors
    runs: dict[str, tuple[Any, Signals, list[dict[str, float]]]]

    def logs(self, seed: int | None = None) -> dict[str, pd.DataFrame]:
        """The logs of every test with the sensors' noise of ``seed`` (each test its own child).

        Parameters
        ----------
        seed : int, optional
            Seed of the noise (same seed, same logs; None: fresh entropy).

        Returns
        -------
        dict of str to pandas.DataFrame
            By test name, in the order the tests run.
        """
        children = np.random.SeedSequence(seed).spawn(len(self.runs))
        out = {}
        for (name, (test, signals, segments)), child in zip(
            self.runs.items(), children, strict=True
        ):
            extra = {
                "seed": None if seed is None else _seed_record(child),
                "motor": self.params.name,
            }
            rng = np.random.default_rng(child)
            out[name] = _log(test, signals, segments, self.plate, self.sensors, rng, extra)
        return out


def simulate_tests(
    params: InductionMotorParams,
    sequence: TestSequence | None = None,
    *,
    plate: Nameplate | None = None,
    sensors: DriveSensors | None = None,
) -> SimulatedTests:
    """Run the five commissioning tests on the dq machine, without the sensors yet.

    Parameters
    ----------
    params : InductionMotorParams
        The simulated machine.
    sequence : TestSequence, optional
        The tests' settings (default :class:`TestSequence`).
    plate : Nameplate, optional
        What the drive is told (default from ``params``).
    sensors : DriveSensors, optional
        The drive's measurements (their sample rate sets the simulation's output times).

    Returns
    -------
    SimulatedTests

    Examples
    --------
    >>> from rplik.commissioning import motor_under_test
    >>> sim = simulate_tests(motor_under_test("Imc112M04"), TestSequence.short())
    >>> list(sim.runs)[0], sim.plate.name
    ('dc_injection', 'Imc112M04')
    """
    sequence = TestSequence() if sequence is None else sequence
    if not isinstance(sequence, TestSequence):
        raise ParameterError(
            "The 'sequence' argument of simulate_tests must be a TestSequence. "
            f"Got {type(sequence).__name__} instead."
        )
    if not isinstance(params, InductionMotorParams):
        raise ParameterError(
            "The 'params' argument of simulate_tests must be an InductionMotorParams. "
            f"Got {type(params).__name__} instead."
        )
    plate = nameplate_of(params) if plate is None else plate
    sensors = DriveSensors() if sensors is None else sensors
    runs = {}
    for test in sequence.tests():
        signals, segments = _SIMULATORS[test.name](test, params, plate, sensors)
        runs[test.name] = (test, signals, segments)
    return SimulatedTests(params=params, plate=plate, sensors=sensors, runs=runs)


def run_sequence(
    params: InductionMotorParams,
    sequence: TestSequence | None = None,
    *,
    plate: Nameplate | None = None,
    sensors: DriveSensors | None = None,
    seed: int | None = None,
) -> dict[str, pd.DataFrame]:
    """Run the five commissioning tests on the dq machine; one log per test.

    ``simulate_tests(...).logs(seed)``.

    Parameters
    ----------
    params : InductionMotorParams
        The simulated machine.
    sequence : TestSequence, optional
        The tests' settings (default :class:`TestSequence`).
    plate : Nameplate, optional
        What the drive is told (default from ``params``).
    sensors : DriveSensors, optional
        The drive's measurements.
    seed : int, optional
        Seed of the sensor noise; each test draws from its own child of it.

    Returns
    -------
    dict of str to pandas.DataFrame
        The logs by test name, in the order they run.

    Examples
    --------
    >>> from rplik.commissioning import motor_under_test
    >>> logs = run_sequence(motor_under_test("Imc112M04"), TestSequence.short(), seed=3)
    >>> list(logs)
    ['dc_injection', 'standstill_ac', 'no_load', 'speed_steps', 'coast_down']
    """
    sim = simulate_tests(params, sequence, plate=plate, sensors=sensors)
    return sim.logs(seed)
