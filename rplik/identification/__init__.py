"""Dynamic parameter identification from encoder logs: the RPP arm, single axes, excitation.

* :func:`identify_rpp` -- base parameters, friction and offsets of the RPP arm by LS, RLS
  (with forgetting) or PSO-tuned RLS; the result carries Gautier's standard deviations, the
  condition number, relative torque errors and the identified :class:`RPPModel`
  (``model.manipulator()`` is a :class:`~rplik.manipulator.CylindricalManipulator`).
* :func:`identify_axis` -- one prismatic or revolute axis (:class:`AxisModel`).
* :func:`design_excitation` -- Fourier excitation optimised for the regressor's condition number.
* :func:`identify_kinematics` -- the paper's inverse-kinematics identification of a log.
* :func:`rpp_signals`, :func:`axis_signals` -- the signals of a log loaded with
  :func:`rplik.datasets.load_encoder_log`.
* :func:`identify_robot`, :func:`validate_robot`, :func:`identify_consistent`,
  :func:`design_serial_excitation` -- any serial robot (:class:`rplik.robots.SerialManipulator`);
  :func:`log_from_frame` turns a loaded log into a :class:`RobotLog`, :func:`check_physical`
  lists what makes parameters non-physical, :func:`error_table` prints validation errors.
"""

from __future__ import annotations

from rplik.identification._linear import METHODS, IdentifiabilityError
from rplik.identification.axis import AXIS_KINDS, AxisModel, identify_axis

# Whole serial robots (rplik.robots, the 'robots' extra; Pinocchio is imported lazily).
from rplik.identification.consistent import ConsistentFit, check_physical, identify_consistent
from rplik.identification.excitation import ExcitationDesign, FourierTrajectory, design_excitation
from rplik.identification.excitation_serial import design_serial_excitation
from rplik.identification.kinematic import KinematicsResult, identify_kinematics
from rplik.identification.logs import axis_signals, rpp_signals
from rplik.identification.results import IdentificationResult, ValidationResult
from rplik.identification.rigid import RPPModel, identify_rpp, rpp_parameter_names, rpp_regressor
from rplik.identification.robot import RobotModel, identify_robot, validate_robot
from rplik.identification.robot_log import RobotLog, log_from_frame
from rplik.identification.robot_report import error_table
from rplik.identification.simulate import simulate_rpp_log

__all__ = [
    "AXIS_KINDS",
    "METHODS",
    "AxisModel",
    # whole serial robots
    "ConsistentFit",
    "ExcitationDesign",
    "FourierTrajectory",
    "IdentifiabilityError",
    "IdentificationResult",
    "KinematicsResult",
    "RPPModel",
    "RobotLog",
    "RobotModel",
    "ValidationResult",
    "axis_signals",
    "check_physical",
    "design_excitation",
    "design_serial_excitation",
    "error_table",
    "identify_axis",
    "identify_consistent",
    "identify_kinematics",
    "identify_robot",
    "identify_rpp",
    "log_from_frame",
    "rpp_parameter_names",
    "rpp_regressor",
    "rpp_signals",
    "simulate_rpp_log",
    "validate_robot",
]
