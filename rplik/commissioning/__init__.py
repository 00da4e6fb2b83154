"""Commissioning of induction motors: the tests a drive runs, and the parameters they give.

* :class:`TestSequence` -- the five tests (:class:`DcInjection`, :class:`StandstillAc`,
  :class:`NoLoad`, :class:`SpeedSteps`, :class:`CoastDown`), in per-unit of the nameplate;
* :func:`run_test`, :func:`run_sequence` -- each test run on rplik's dq machine
  (:func:`rplik.drives.induction_motor`), logged in the encoder-log schema with the noise and
  quantisation of a drive's sensors (:class:`DriveSensors`);
* :func:`identify_motor` -- ``Rs, Rr, Lls, Llr, Lm, J, B`` with standard deviations from the
  logs (:class:`MotorIdentification`, ``motor.json``, :func:`read_motor_json`), the leakage
  split by a stated convention (:data:`LEAKAGE_SPLITS`);
* :func:`heating_scenario` -- the rotor resistance tracked online inside field-oriented control
  while the motor heats (the estimator block is :func:`rplik.ctrl.rotor_time_constant_block`);
* :func:`track_fundamental`, :func:`no_load_current_prediction` -- what recorded phase currents
  alone support: frequency, magnitude and balance, beside the circuit's no-load current.

The command line is ``rplik motor test`` and ``rplik motor identify``.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from rplik.commissioning.identify import (
    MOTOR_JSON_FORMAT,
    PARAMETER_NAMES,
    MotorIdentification,
    identify_motor,
    read_motor_json,
)
from rplik.commissioning.leakage import (
    LEAKAGE_SPLITS,
    inverse_gamma,
    leakage_share,
    t_circuit,
    truth_under_convention,
)
from rplik.commissioning.logs import REQUIRED_SIGNALS, TestLog, check_log, read_test_logs
from rplik.commissioning.nameplate import (
    FRICTION_LOSS_SHARE,
    OVERLOAD_FACTOR,
    Nameplate,
    motor_under_test,
    nameplate_of,
    stated_friction,
)
from rplik.commissioning.procedures import (
    TEST_NAMES,
    CoastDown,
    DcInjection,
    NoLoad,
    SpeedSteps,
    StandstillAc,
    TestSequence,
)
from rplik.commissioning.sensors import DriveSensors, clarke, phases

if TYPE_CHECKING:
    from rplik.commissioning.currents import (
        FundamentalTrack,
        no_load_current_prediction,
        track_fundamental,
    )
    from rplik.commissioning.heating import HeatingLoop, HeatingResult, heating_scenario
    from rplik.commissioning.simulation import (
        LOG_COLUMNS,
        SimulatedTests,
        run_sequence,
        run_test,
        simulate_tests,
    )
    from rplik.commissioning.study import accuracy_study, torque_speed_error

#: The parts that run python-control (0.75-1.5 s to import), imported on first use:
#: ``rplik motor identify`` reads logs and fits, and needs none of them.
_LAZY = {
    **dict.fromkeys(
        ("FundamentalTrack", "no_load_current_prediction", "track_fundamental"), "currents"
    ),
    **dict.fromkeys(("HeatingLoop", "HeatingResult", "heating_scenario"), "heating"),
    **dict.fromkeys(
        ("LOG_COLUMNS", "SimulatedTests", "run_sequence", "run_test", "simulate_tests"),
        "simulation",
    ),
    **dict.fromkeys(("accuracy_study", "torque_speed_error"), "study"),
}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'rplik.commissioning' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"rplik.commissioning.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)


__all__ = [
    "FRICTION_LOSS_SHARE",
    "LEAKAGE_SPLITS",
    "LOG_COLUMNS",
    "MOTOR_JSON_FORMAT",
    "OVERLOAD_FACTOR",
    "PARAMETER_NAMES",
    "REQUIRED_SIGNALS",
    "TEST_NAMES",
    "CoastDown",
    "DcInjection",
    "DriveSensors",
    "FundamentalTrack",
    "HeatingLoop",
    "HeatingResult",
    "MotorIdentification",
    "Nameplate",
    "NoLoad",
    "SimulatedTests",
    "SpeedSteps",
    "StandstillAc",
    "TestLog",
    "TestSequence",
    "accuracy_study",
    "check_log",
    "clarke",
    "heating_scenario",
    "identify_motor",
    "inverse_gamma",
    "leakage_share",
    "motor_under_test",
    "nameplate_of",
    "no_load_current_prediction",
    "phases",
    "read_motor_json",
    "read_test_logs",
    "run_sequence",
    "run_test",
    "simulate_tests",
    "stated_friction",
    "t_circuit",
    "torque_speed_error",
    "track_fundamental",
    "truth_under_convention",
]
