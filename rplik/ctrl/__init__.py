"""Joint-space control of the arm: plant with drive trains, computed torque, PD/PID, the loop.

Named ``ctrl`` so that it never shadows the ``control`` (python-control) package.
"""

from rplik.ctrl.feedforward import computed_torque, feedforward_torque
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

__all__ = [
    "JointDrives",
    "PidGains",
    "PlantModel",
    "arm_plant",
    "closed_loop",
    "computed_torque",
    "default_drives",
    "design_gains",
    "feedforward_torque",
    "joint_accelerations",
    "pid_controller",
    "vector_signals",
]
