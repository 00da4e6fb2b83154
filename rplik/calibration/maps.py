"""Column maps of the real calibration files in the FIGAROH examples (the shared real data).

* :data:`UR10_FIGAROH` -- ``ur10_calibration/calibration.csv``: 23 poses of a camera rigid on
  the flange, seen in a fixed frame: ``x1, y1, z1`` (m) and ``phix1, phiy1, phiz1``
  (roll, pitch, yaw, rad; FIGAROH's data README), and the six joints by their URDF names.
* :data:`TIAGO_MOCAP_FIGAROH` -- ``tiago/qualysis_base_hand_calibration.csv``: 34 poses, four
  points of the hand's Qualisys rigid body in the Qualisys body fixed to the robot base
  (m), and the torso (prismatic, m) and seven arm joints by name. The fourth point is the
  third's copy in every row (the export of a three-point body): it is checked and left out.

Examples
--------
>>> sorted(UR10_FIGAROH.describe())[:3]
['phix1', 'phiy1', 'phiz1']
"""

from __future__ import annotations

from rplik.calibration.io import PoseColumns

__all__ = ["COLUMN_MAPS", "TIAGO_MOCAP_FIGAROH", "UR10_FIGAROH"]

UR10_FIGAROH = PoseColumns(
    joints="names",
    markers=[("x1", "y1", "z1")],
    orientation=("phix1", "phiy1", "phiz1"),
    name="UR10_FIGAROH",
)

TIAGO_MOCAP_FIGAROH = PoseColumns(
    joints="names",
    markers=[("x1", "y1", "z1"), ("x2", "y2", "z2"), ("x3", "y3", "z3")],
    duplicates={"x4": "x3", "y4": "y3", "z4": "z3"},
    name="TIAGO_MOCAP_FIGAROH",
)

#: The maps by the names ``rplik calibrate --column-map`` takes.
COLUMN_MAPS: dict[str, PoseColumns] = {
    "ur10-figaroh": UR10_FIGAROH,
    "tiago-mocap-figaroh": TIAGO_MOCAP_FIGAROH,
}
