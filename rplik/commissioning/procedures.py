"""The commissioning tests as a drive runs them: their settings and their schedules.

Each test is a frozen dataclass with its settings in per-unit of the nameplate (so one
sequence serves a 4 kW and a 150 kW machine) and a :meth:`schedule` that turns them into the
segments the drive runs, in seconds and amperes or rad/s. The log of a test carries this
schedule in its metadata, so the identification knows which windows hold which steady state
as the drive did.

=================  ===========================================  ==============================
test               what the drive does                          what it gives
=================  ===========================================  ==============================
``dc_injection``   standstill, a DC current in phase a (half    ``Rs`` (and the relaxation
                   of it back through b and c) at two levels,   ``R'r e^{-t/Tr}`` of the
                   each held while the rotor flux builds        voltage)
``standstill_ac``  standstill, a sinusoidal phase-a current     the impedance at slip 1:
                   at fractions of the rated frequency (no      ``Lσ`` and ``R'r``
                   torque: one axis only)
``no_load``        the rated voltage and frequency (V/f), no    the impedance at slip ≈ 0:
                   load, steady state                           ``Ls``
``speed_steps``    field-oriented speed control at several      friction torque at each
                   constant speeds                              speed: ``B``
``coast_down``     steady speed, then zero torque command       the retardation: ``J = B τ``
=================  ===========================================  ==============================
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, ClassVar

from rplik._validation import check_in_interval, check_int, check_positive
from rplik.commissioning.nameplate import Nameplate
from rplik.exceptions import ParameterError

__all__ = [
    "TEST_NAMES",
    "CoastDown",
    "DcInjection",
    "NoLoad",
    "SpeedSteps",
    "StandstillAc",
    "TestSequence",
]


def _check_levels(values: Any, name: str, owner: str, low: float, high: float) -> tuple:
    try:
        levels = tuple(float(v) for v in values)
    except TypeError as exc:
        raise ParameterError(
            f"The '{name}' parameter of {owner} must be a sequence of floats. Got {values!r}."
        ) from exc
    if not levels:
        raise ParameterError(f"The '{name}' parameter of {owner} must not be empty.")
    for v in levels:
        check_in_interval(v, name, low, high, owner)
    return levels


class _Test:
    """Common behaviour of the test dataclasses."""

    name: ClassVar[str]

    def settings(self) -> dict[str, Any]:
        """The settings as a plain mapping (lists for tuples), for the log's metadata."""
        return {
            k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(self).items()
        }


@dataclass(frozen=True)
class DcInjection(_Test):
    """Standstill DC test: a phase-a current at two or more levels.

    Parameters
    ----------
    levels : sequence of float
        Current levels, multiples of the rated peak current (default 0.5 and 1.0).
    hold_s : float
        How long each level is held, s (default 3): the rotor flux builds with the rotor time
        constant (up to 1 s on the 150 kW sets), and the identification fits the relaxation.
    ramp_s : float
        Ramp from one level to the next, s (default 0.02).

    Examples
    --------
    >>> from rplik.commissioning import nameplate_of
    >>> from rplik.drives import load_motor
    >>> seg = DcInjection().schedule(nameplate_of(load_motor("Imc112M04")))
    >>> [round(s["current_A"], 3) for s in seg], seg[1]["start_s"]
    ([6.005, 12.011], 3.04)
    """

    name: ClassVar[str] = "dc_injection"
    levels: tuple[float, ...] = (0.5, 1.0)
    hold_s: float = 3.0
    ramp_s: float = 0.02

    def __post_init__(self) -> None:
        owner = type(self).__name__
        object.__setattr__(self, "levels", _check_levels(self.levels, "levels", owner, 0.05, 1.5))
        object.__setattr__(self, "hold_s", check_positive(self.hold_s, "hold_s", owner))
        object.__setattr__(self, "ramp_s", check_positive(self.ramp_s, "ramp_s", owner))

    def schedule(self, plate: Nameplate) -> list[dict[str, float]]:
        """The held levels: ``start_s`` (end of its ramp), ``end_s``, ``current_A`` (peak)."""
        out, t = [], 0.0
        for level in self.levels:
            t += self.ramp_s
            out.append(
                {"start_s": t, "end_s": t + self.hold_s, "current_A": level * plate.I_peak_A}
            )
            t += self.hold_s
        return out

    @property
    def duration_s(self) -> float:
        """Length of the test, s."""
        return len(self.levels) * (self.ramp_s + self.hold_s)


@dataclass(frozen=True)
class StandstillAc(_Test):
    """Standstill single-phase AC test: a sinusoidal phase-a current at low frequencies.

    With the current in one axis the machine makes no torque and the rotor stays at rest, so
    this is a locked-rotor test (slip 1) without a brake.

    Parameters
    ----------
    frequencies : sequence of float
        Test frequencies, fractions of the rated frequency (default 0.25 and 0.5; IEEE 112
        takes the locked-rotor test at 25 % of the rated frequency).
    amplitude : float
        Current amplitude, a multiple of the rated peak current (default 1).
    cycles : int
        Periods held at full amplitude at each frequency (default 20).
    ramp_cycles : int
        Periods of the raised-cosine rise and fall of the amplitude (default 4): a smooth
        envelope leaves the slow rotor mode unexcited.

    Examples
    --------
    >>> from rplik.commissioning import nameplate_of
    >>> from rplik.drives import load_motor
    >>> seg = StandstillAc().schedule(nameplate_of(load_motor("Imc112M04")))
    >>> [s["frequency_Hz"] for s in seg], round(seg[0]["end_s"] - seg[0]["start_s"], 6)
    ([12.5, 25.0], 1.6)
    """

    name: ClassVar[str] = "standstill_ac"
    frequencies: tuple[float, ...] = (0.25, 0.5)
    amplitude: float = 1.0
    cycles: int = 20
    ramp_cycles: int = 4

    def __post_init__(self) -> None:
        owner = type(self).__name__
        freqs = _check_levels(self.frequencies, "frequencies", owner, 0.01, 2.0)
        object.__setattr__(self, "frequencies", freqs)
        check_in_interval(self.amplitude, "amplitude", 0.05, 1.5, owner)
        check_int(self.cycles, "cycles", owner, minimum=1)
        check_int(self.ramp_cycles, "ramp_cycles", owner, minimum=1)

    def schedule(self, plate: Nameplate) -> list[dict[str, float]]:
        """Per frequency: the full-amplitude window (``start_s``, ``end_s``), the envelope's
        rise starting at ``ramp_start_s``, ``frequency_Hz`` and ``current_A`` (peak)."""
        out, t = [], 0.0
        for frac in self.frequencies:
            f = frac * plate.f_Hz
            period = 1.0 / f
            start = t + self.ramp_cycles * period
            end = start + self.cycles * period
            out.append(
                {
                    "ramp_start_s": t,
                    "start_s": start,
                    "end_s": end,
                    "frequency_Hz": f,
                    "current_A": self.amplitude * plate.I_peak_A,
                }
            )
            t = end + self.ramp_cycles * period
        return out

    def duration(self, plate: Nameplate) -> float:
        """Length of the test, s."""
        return sum(
            (self.cycles + 2 * self.ramp_cycles) / (frac * plate.f_Hz) for frac in self.frequencies
        )


@dataclass(frozen=True)
class NoLoad(_Test):
    """No-load test on the rated voltage and frequency (V/f), steady state.

    Parameters
    ----------
    duration_s : float
        Logged steady state, s (default 1).

    Examples
    --------
    >>> NoLoad().duration_s
    1.0
    """

    name: ClassVar[str] = "no_load"
    duration_s: float = 1.0

    def __post_init__(self) -> None:
        check_positive(self.duration_s, "duration_s", type(self).__name__)

    def schedule(self, plate: Nameplate) -> list[dict[str, float]]:
        """One window: ``start_s``, ``end_s``, ``frequency_Hz``, ``voltage_V`` (phase peak)."""
        return [
            {
                "start_s": 0.0,
                "end_s": self.duration_s,
                "frequency_Hz": plate.f_Hz,
                "voltage_V": plate.V_phase_peak,
            }
        ]


@dataclass(frozen=True)
class SpeedSteps(_Test):
    """Constant-speed steps under field-oriented speed control.

    Parameters
    ----------
    speeds : sequence of float
        Speeds, fractions of the synchronous speed (default 0.5, 0.75, 1.0).
    ramp_s : float
        Ramp of the speed reference between speeds, s (default 0.2).
    settle_s : float
        Wait after the ramp before the window, s (default 0.8).
    measure_s : float
        Window at each speed, s (default 1.5).

    Examples
    --------
    >>> from rplik.commissioning import nameplate_of
    >>> from rplik.drives import load_motor
    >>> seg = SpeedSteps().schedule(nameplate_of(load_motor("Imc112M04")))
    >>> [round(s["speed_rad_s"], 2) for s in seg], seg[1]["start_s"]
    ([78.54, 117.81, 157.08], 2.5)
    """

    name: ClassVar[str] = "speed_steps"
    speeds: tuple[float, ...] = (0.5, 0.75, 1.0)
    ramp_s: float = 0.2
    settle_s: float = 0.8
    measure_s: float = 1.5

    def __post_init__(self) -> None:
        owner = type(self).__name__
        object.__setattr__(self, "speeds", _check_levels(self.speeds, "speeds", owner, 0.05, 1.0))
        for key in ("ramp_s", "settle_s", "measure_s"):
            object.__setattr__(self, key, check_positive(getattr(self, key), key, owner))

    def schedule(self, plate: Nameplate) -> list[dict[str, float]]:
        """Per speed: ``ramp_start_s``, window ``start_s``-``end_s``, ``speed_rad_s``.

        The test starts at the first speed, in steady state (the run-up is not logged).
        """
        out, t = [], 0.0
        for k, frac in enumerate(self.speeds):
            ramp_start = t
            if k > 0:
                t += self.ramp_s
            t += self.settle_s if k > 0 else 0.0
            out.append(
                {
                    "ramp_start_s": ramp_start,
                    "start_s": t,
                    "end_s": t + self.measure_s,
                    "speed_rad_s": frac * plate.synchronous_speed,
                }
            )
            t += self.measure_s
        return out


@dataclass(frozen=True)
class CoastDown(_Test):
    """Coast-down (retardation) test: steady speed, then a zero torque command.

    Parameters
    ----------
    speed : float
        Starting speed, a fraction of the synchronous speed (default 1).
    hold_s : float
        Logged steady speed before the torque is removed, s (default 0.2).
    duration_s : float
        Logged coast, s (default 2).

    Examples
    --------
    >>> from rplik.commissioning import nameplate_of
    >>> from rplik.drives import load_motor
    >>> CoastDown().schedule(nameplate_of(load_motor("Imc112M04")))[0]["start_s"]
    0.2
    """

    name: ClassVar[str] = "coast_down"
    speed: float = 1.0
    hold_s: float = 0.2
    duration_s: float = 2.0

    def __post_init__(self) -> None:
        owner = type(self).__name__
        check_in_interval(self.speed, "speed", 0.05, 1.0, owner)
        for key in ("hold_s", "duration_s"):
            object.__setattr__(self, key, check_positive(getattr(self, key), key, owner))

    def schedule(self, plate: Nameplate) -> list[dict[str, float]]:
        """One window: the coast from ``start_s`` (torque removed) to ``end_s``."""
        return [
            {
                "start_s": self.hold_s,
                "end_s": self.hold_s + self.duration_s,
                "speed_rad_s": self.speed * plate.synchronous_speed,
            }
        ]


#: Names of the tests, in the order a drive runs them.
TEST_NAMES = ("dc_injection", "standstill_ac", "no_load", "speed_steps", "coast_down")


@dataclass(frozen=True)
class TestSequence:
    """The five commissioning tests, in the order a drive runs them.

    Parameters
    ----------
    dc_injection : DcInjection
    standstill_ac : StandstillAc
    no_load : NoLoad
    speed_steps : SpeedSteps
    coast_down : CoastDown
        The settings of each test (defaults: each class's defaults).

    Examples
    --------
    >>> [t.name for t in TestSequence().tests()]
    ['dc_injection', 'standstill_ac', 'no_load', 'speed_steps', 'coast_down']
    """

    __test__: ClassVar[bool] = False  # not a pytest test class

    dc_injection: DcInjection = DcInjection()
    standstill_ac: StandstillAc = StandstillAc()
    no_load: NoLoad = NoLoad()
    speed_steps: SpeedSteps = SpeedSteps()
    coast_down: CoastDown = CoastDown()

    def __post_init__(self) -> None:
        classes = (DcInjection, StandstillAc, NoLoad, SpeedSteps, CoastDown)
        kinds = dict(zip(TEST_NAMES, classes, strict=True))
        for key, kind in kinds.items():
            if not isinstance(getattr(self, key), kind):
                raise ParameterError(
                    f"The '{key}' parameter of TestSequence must be a {kind.__name__}. "
                    f"Got {getattr(self, key)!r} instead."
                )

    def tests(self) -> list[_Test]:
        """The five tests, in order."""
        return [getattr(self, key) for key in TEST_NAMES]

    @classmethod
    def short(cls) -> TestSequence:
        """A short sequence for examples and smoke tests: 5 s of tests instead of 19.

        Shorter holds and windows, fewer periods. The small sets (rotor time constants of
        0.1-0.3 s) identify from it within about 1 %; the 150 kW sets need the full holds.

        Examples
        --------
        >>> round(TestSequence.short().dc_injection.duration_s, 2)
        1.24
        """
        return cls(
            dc_injection=DcInjection(hold_s=0.6),
            standstill_ac=StandstillAc(cycles=6, ramp_cycles=2),
            no_load=NoLoad(duration_s=0.3),
            speed_steps=SpeedSteps(speeds=(0.75, 1.0), settle_s=0.4, measure_s=0.5),
            coast_down=CoastDown(duration_s=0.5),
        )
