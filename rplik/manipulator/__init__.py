"""The RPP cylindrical manipulator: parameters, kinematics, correct dynamics, regressor."""

from rplik.manipulator.arm import DEFAULT_JOINT_LIMITS, CylindricalManipulator
from rplik.manipulator.dynamics import BASE_PARAMETER_NAMES, PARAMETER_NAMES
from rplik.manipulator.kinematics import GEOMETRIES, Geometry
from rplik.manipulator.links import (
    STANDARD_PARAMETER_NAMES,
    TABLE1_LENGTHS,
    TABLE1_MASSES,
    Link,
    default_links,
)

__all__ = [
    "BASE_PARAMETER_NAMES",
    "DEFAULT_JOINT_LIMITS",
    "GEOMETRIES",
    "PARAMETER_NAMES",
    "STANDARD_PARAMETER_NAMES",
    "TABLE1_LENGTHS",
    "TABLE1_MASSES",
    "CylindricalManipulator",
    "Geometry",
    "Link",
    "default_links",
]
