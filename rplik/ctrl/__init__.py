"""Joint-space control of the arm: plant with drive trains, computed torque, PD/PID, the loop,
estimators as python-control blocks (the arm's parameters, a motor's rotor time constant) and
adaptive computed torque.

Named ``ctrl`` so that it never shadows the ``control`` (python-control) package.
"""

from rplik.ctrl.adaptive import AdaptiveComputedTorque, SlotineLi
from rplik.ctrl.detect import ThresholdDetector
from rplik.ctrl.estimator import ArmRegressor, estimator_system
from rplik.ctrl.feedforward import computed_torque, feedforward_torque, motor_torques
from rplik.ctrl.loop import closed_loop
from rplik.ctrl.pid import PidGains, design_gains, pid_controller
from rplik.ctrl.plant import (
    JointDrives,
    PlantModel,
    arm_plant,
    default_drives,
    joint_accelerations,
    vector_signals,
)
from rplik.ctrl.reference import ReferenceSpline
from rplik.ctrl.rotor_time_constant import RotorTimeConstantRegressor, rotor_time_constant_block

__all__ = [
    "AdaptiveComputedTorque",
    "ArmRegressor",
    "JointDrives",
    "PidGains",
    "PlantModel",
    "ReferenceSpline",
    "RotorTimeConstantRegressor",
    "SlotineLi",
    "ThresholdDetector",
    "arm_plant",
    "closed_loop",
    "computed_torque",
    "default_drives",
    "design_gains",
    "estimator_system",
    "feedforward_torque",
    "joint_accelerations",
    "motor_torques",
    "pid_controller",
    "rotor_time_constant_block",
    "vector_signals",
]
