"""Geometric calibration of serial robots (the ``robots`` extra)."""

from __future__ import annotations

from rplik.calibration.identifiability import (
    Identifiability,
    check_pose_set,
    identifiable_parameters,
)
from rplik.calibration.measurements import MEASURES, Measurements
from rplik.calibration.model import GROUPS, CalibrationModel, Evaluation, Parameter
from rplik.calibration.objective import pose_errors, residuals
from rplik.calibration.register import Frames, register_frames
from rplik.calibration.result import CalibrationResult
from rplik.calibration.simulate import (
    planar_configurations,
    random_configurations,
    random_errors,
    simulate_measurements,
)
from rplik.calibration.solve import calibrate
from rplik.calibration.unknowns import default_unknowns

__all__ = [
    "GROUPS",
    "MEASURES",
    "CalibrationModel",
    "CalibrationResult",
    "Evaluation",
    "Frames",
    "Identifiability",
    "Measurements",
    "Parameter",
    "calibrate",
    "check_pose_set",
    "default_unknowns",
    "identifiable_parameters",
    "planar_configurations",
    "pose_errors",
    "random_configurations",
    "random_errors",
    "register_frames",
    "residuals",
    "simulate_measurements",
]
