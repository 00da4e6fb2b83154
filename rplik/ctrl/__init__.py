"""Joint-space control of the arm: plant with drive trains, computed torque, PD/PID.

Named ``ctrl`` so that it never shadows the ``control`` (python-control) package.
"""

from rplik.ctrl.feedforward import computed_torque, feedforward_torque
from rplik.ctrl.pid import PidGains, design_gains, pid_controller
from rplik.ctrl.plant import JointDrives, arm_plant, joint_accelerations

__all__ = [
    "JointDrives",
    "PidGains",
    "arm_plant",
    "computed_torque",
    "design_gains",
    "feedforward_torque",
    "joint_accelerations",
    "pid_controller",
]
