"""The commissioning tests run on rplik's dq machine, logged as a drive logs them.

Every test drives :func:`rplik.drives.induction_motor` (the python-control ``nlsys``) through
an average-value inverter (the machine sees the commanded voltage): the standstill tests
(``dc_injection``, ``standstill_ac``) in :mod:`rplik.commissioning.standstill`, the exact linear
machine at rest under a nameplate-tuned PI current regulator; the rotating ones (``no_load``,
``speed_steps``, ``coast_down``) in :mod:`rplik.commissioning.rotating`, on the rated supply or
under rplik's field-oriented controller.

The true signals are then measured by :class:`~rplik.commissioning.DriveSensors` and written in
the encoder-log schema: ``ua1_V, ub1_V, uc1_V, ia1_A, ib1_A, ic1_A, qm1_rad, w1_rad_s``, with
the test, its settings and schedule, the nameplate and the sensors in the metadata.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from rplik.commissioning._integration import Signals
from rplik.commissioning.nameplate import Nameplate, nameplate_of
from rplik.commissioning.procedures import (
    CoastDown,
    DcInjection,
    NoLoad,
    SpeedSteps,
    StandstillAc,
    TestSequence,
)
from rplik.commissioning.rotating import (
    simulate_coast_down,
    simulate_no_load,
    simulate_speed_steps,
)
from rplik.commissioning.sensors import DriveSensors, phases
from rplik.commissioning.standstill import current_regulator as current_regulator  # old path
from rplik.commissioning.standstill import simulate_ac, simulate_dc
from rplik.commissioning.standstill import standstill_system as standstill_system  # old path
from rplik.drives import InductionMotorParams
from rplik.exceptions import ParameterError

__all__ = [
    "LOG_COLUMNS",
    "SimulatedTests",
    "run_sequence",
    "run_test",
    "simulate_tests",
]

#: The columns of a commissioning log (joint 1 is the motor), after the time index ``t_s``.
LOG_COLUMNS = ("ua1_V", "ub1_V", "uc1_V", "ia1_A", "ib1_A", "ic1_A", "qm1_rad", "w1_rad_s")

#: Format version of the commissioning logs' metadata.
LOG_FORMAT = 1

_SIMULATORS = {
    "dc_injection": simulate_dc,
    "standstill_ac": simulate_ac,
    "no_load": simulate_no_load,
    "speed_steps": simulate_speed_steps,
    "coast_down": simulate_coast_down,
}


def _machine(
    params: InductionMotorParams,
    plate: Nameplate | None,
    sensors: DriveSensors | None,
    owner: str,
) -> tuple[Nameplate, DriveSensors]:
    """The checked machine's nameplate and sensors, ``owner``'s defaults where None."""
    if not isinstance(params, InductionMotorParams):
        raise ParameterError(
            f"The 'params' argument of {owner} must be an InductionMotorParams. "
            f"Got {type(params).__name__} instead."
        )
    plate = nameplate_of(params) if plate is None else plate
    sensors = DriveSensors() if sensors is None else sensors
    return plate, sensors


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
    plate, sensors = _machine(params, plate, sensors, "run_test")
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
    plate, sensors = _machine(params, plate, sensors, "simulate_tests")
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
