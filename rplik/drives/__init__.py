"""Induction-motor joint drives.

dq machine model, field-oriented drive, reduced linear model, transmissions, and the
drive-train law between motor torque (or current) and joint effort.

Every system is a python-control object (``nlsys``, ``ss``, ``interconnect``) with named
signals, so ``control.input_output_response``, ``step_response`` and ``bode_plot`` apply.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from rplik.drives.drivetrain import DriveTrain, joint_effort, motor_torque
from rplik.drives.params import (
    InductionMotorParams,
    RatedData,
    list_motors,
    load_motor,
    resistances_at,
)
from rplik.drives.transmission import Transmission, default_transmissions, effective_efficiency

if TYPE_CHECKING:
    from rplik.drives.foc import (
        FocTuning,
        foc_controller,
        foc_drive,
        foc_initial_state,
        rated_flux,
    )
    from rplik.drives.motor import (
        currents_from_fluxes,
        electrical_power,
        equivalent_circuit,
        induction_motor,
        magnetic_energy,
    )
    from rplik.drives.reduced import (
        reduced_speed_drive,
        reduced_torque_drive,
        torque_lag_held,
        torque_lag_rate,
    )

#: The python-control parts, imported on first use: the drive-train law, the motor records
#: and the transmissions are all that identification from logs needs, and importing
#: python-control costs about 0.75 s (a third of ``rplik identify``'s start-up).
_LAZY = {
    **dict.fromkeys(
        ("FocTuning", "foc_controller", "foc_drive", "foc_initial_state", "rated_flux"), "foc"
    ),
    **dict.fromkeys(
        (
            "currents_from_fluxes",
            "electrical_power",
            "equivalent_circuit",
            "induction_motor",
            "magnetic_energy",
        ),
        "motor",
    ),
    **dict.fromkeys(
        ("reduced_speed_drive", "reduced_torque_drive", "torque_lag_held", "torque_lag_rate"),
        "reduced",
    ),
}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'rplik.drives' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"rplik.drives.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)


__all__ = [
    "DriveTrain",
    "FocTuning",
    "InductionMotorParams",
    "RatedData",
    "Transmission",
    "currents_from_fluxes",
    "default_transmissions",
    "effective_efficiency",
    "electrical_power",
    "equivalent_circuit",
    "foc_controller",
    "foc_drive",
    "foc_initial_state",
    "induction_motor",
    "joint_effort",
    "list_motors",
    "load_motor",
    "magnetic_energy",
    "motor_torque",
    "rated_flux",
    "reduced_speed_drive",
    "reduced_torque_drive",
    "resistances_at",
    "torque_lag_held",
    "torque_lag_rate",
]
