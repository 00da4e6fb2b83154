"""Serial robots of any number of joints on Pinocchio (the ``robots`` extra).

:class:`SerialManipulator` from a URDF file or a DH table, its regressor with friction and
drive terms, and numerical base parameters. Pinocchio is imported when a model is built.
"""

from __future__ import annotations

from rplik.robots.base import BaseParameters, base_parameters
from rplik.robots.drive import DRIVE_TERMS, DriveModel
from rplik.robots.model import SerialManipulator

__all__ = ["DRIVE_TERMS", "BaseParameters", "DriveModel", "SerialManipulator", "base_parameters"]
