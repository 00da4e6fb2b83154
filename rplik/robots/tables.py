"""DH tables of published robots, each number with its source.

* Franka Emika Panda, modified DH: Gaz et al. (RA-L 2019), ``matlab/utils/Load_Franka_DH.m``
  of github.com/marcocognetti/FrankaEmikaPandaDynModel (the realdata README quotes it).
* KUKA KR300 R2500 ultra, standard DH with the authors' link masses, centres of mass and
  inertias: ``robot_model/model_KUKA_Quantec_Ultra_KR300.m`` of
  github.com/JonasWeigand/Robot_Identification (Weigand et al. 2021).
* The RPP cylindrical arm of the RLSPSO paper, standard DH, from a
  :class:`rplik.CylindricalManipulator`.
* Universal Robots UR10e, standard DH: Universal Robots' published table ("DH parameters for
  calculations of kinematics and dynamics", the e-Series UR10e row), the same numbers as the
  joint origins of ``examples/ur10/data/robot.urdf`` in github.com/thanhndv212/figaroh-examples
  (the robot of the shared UR10 calibration data).
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = [
    "KR300_BASE",
    "KR300_GEAR_RATIOS",
    "UR_JOINT_NAMES",
    "kr300_dh",
    "panda_dh",
    "rpp_dh",
    "tx40_mdh",
    "ur10e_dh",
]

#: The joint names of Universal Robots' URDFs (example-robot-data's ``ur10``, FIGAROH's data).
UR_JOINT_NAMES = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)


def panda_dh() -> list[dict[str, Any]]:
    """The Panda's modified DH table: seven revolute rows and the fixed flange row."""
    d = [0.333, 0, 0.316, 0, 0.384, 0, 0, 0.107]
    a = [0, 0, 0, 0.0825, -0.0825, 0, 0.088, 0]
    alpha = [0, -np.pi / 2, np.pi / 2, np.pi / 2, -np.pi / 2, np.pi / 2, np.pi / 2, 0]
    rows = [
        {"a": a[k], "alpha": alpha[k], "d": d[k], "theta": 0.0, "type": "R", "name": f"q{k + 1}"}
        for k in range(7)
    ]
    rows.append({"a": a[7], "alpha": alpha[7], "d": d[7], "theta": 0.0, "type": "F"})
    return rows


#: Gear ratios ``u`` of the KR300's six axes (the authors' ``para.u``).
KR300_GEAR_RATIOS = (1798 / 7, 1872 / 7, 757 / 3, 221.0, 5032 / 21, 206793 / 1340)

#: The KR300 model's base pose, ``trotx(180 deg)``.
KR300_BASE = np.diag([1.0, -1.0, -1.0, 1.0])


def _kuka_link(i6: list[float] | None, r_mm: list[float], m: float) -> dict[str, Any]:
    if i6 is None:
        inertia = np.zeros((3, 3))
    else:
        xx, yy, zz, xy, yz, xz = (v * 1e-6 for v in i6)
        inertia = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    return {"mass": m, "com": np.array(r_mm) * 1e-3, "inertia": inertia}


def kr300_dh() -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """The KR300's standard DH rows and links (with its 217.78 kg payload on axis 6).

    Returns
    -------
    rows, links : list of dict
        Pass them to ``SerialManipulator.from_dh(rows, "standard", links=links,
        base=KR300_BASE)``.
    """
    deg = np.pi / 180
    rows = [
        {"a": 0.350, "alpha": np.pi / 2, "d": -0.675, "qlim": [-147 * deg, 147 * deg]},
        {"a": 1.15, "alpha": 0.0, "d": -0.189, "qlim": [-140 * deg, -5 * deg]},
        {
            "a": 0.041,
            "alpha": -np.pi / 2,
            "d": 0.189,
            "theta": 90 * deg,
            "qlim": [-112 * deg, 153 * deg],
        },
        {"a": 0.0, "alpha": np.pi / 2, "d": -1.0, "qlim": [-350 * deg, 350 * deg]},
        {"a": 0.0, "alpha": -np.pi / 2, "d": 0.0, "qlim": [-122.5 * deg, 122.5 * deg]},
        {"a": 0.0, "alpha": np.pi, "d": -0.24, "qlim": [-350 * deg, 350 * deg]},
    ]
    for k, row in enumerate(rows):
        row.setdefault("theta", 0.0)
        row["type"] = "R"
        row["name"] = f"A{k + 1}"
    m_payload = 200.0 + 17.78
    r_payload = (200.0 * 100 + 17.78 * -50) / m_payload
    links = [
        _kuka_link(
            [16733765, 29799119, 32814954, -1703664, 129384, 4404062], [-353, 174, -4], 395.40
        ),
        _kuka_link([7507819, 88886691, 88673761, 430046, 173157, -4396607], [-709, -1, 23], 339.12),
        _kuka_link(
            [10783798, 10186135, 1943179, 118474, -606384, -101950], [-18, -18, -76], 105.21
        ),
        _kuka_link([425035, 217993, 428465, -4, -11353, -27], [0, 236, 1], 35.80),
        _kuka_link([283826, 229562, 258266, -4, -19521, -120], [0, -80, -9], 31.46),
        _kuka_link(None, [0, 0, r_payload], m_payload),
    ]
    return rows, links


def rpp_dh(arm: Any) -> tuple[list[dict[str, Any]], tuple[Any, ...]]:
    """Standard DH rows and links of a :class:`rplik.CylindricalManipulator`."""
    rows = [
        {"a": 0.0, "alpha": 0.0, "d": arm.base_height, "theta": 0.0, "type": "R", "name": "theta1"},
        {"a": arm.a2, "alpha": -np.pi / 2, "d": 0.0, "theta": 0.0, "type": "P", "name": "d2"},
        {"a": 0.0, "alpha": 0.0, "d": arm.d3_offset, "theta": 0.0, "type": "P", "name": "d3"},
    ]
    for row, (lo, hi) in zip(rows, arm.joint_limits, strict=True):
        row["qlim"] = [float(lo), float(hi)]
    return rows, tuple(arm.links)


def tx40_mdh() -> list[dict[str, Any]]:
    """The Stäubli TX40's modified DH table (six revolute rows).

    Read off the joint origins of ``models/staubli_tx40_description/urdf/tx40_mdh_modified.urdf``
    in github.com/thanhndv212/figaroh-plus (the FIGAROH toolbox whose TX40 logs are in the
    shared real data): ``d1 = 0.320``, ``alpha2 = -pi/2``, ``a3 = 0.225, d3 = 0.035``,
    ``alpha4 = pi/2, d4 = 0.225``, ``alpha5 = -pi/2``, ``alpha6 = pi/2, theta6 = pi`` (m, rad).
    Joint limits from the same file.
    """
    h = np.pi / 2
    rows = [
        (0.0, 0.0, 0.320, 0.0, (-3.14, 3.14)),
        (0.0, -h, 0.0, 0.0, (-2.18, 2.18)),
        (0.225, 0.0, 0.035, 0.0, (-2.40, 2.40)),
        (0.0, h, 0.225, 0.0, (-4.71, 4.71)),
        (0.0, -h, 0.0, 0.0, (-2.09, 2.33)),
        (0.0, h, 0.0, np.pi, (-4.71, 4.71)),
    ]
    return [
        {
            "a": a,
            "alpha": al,
            "d": d,
            "theta": th,
            "type": "R",
            "name": f"joint_{k + 1}",
            "qlim": list(lim),
        }
        for k, (a, al, d, th, lim) in enumerate(rows)
    ]


def ur10e_dh() -> list[dict[str, Any]]:
    """The UR10e's standard DH table (six revolute rows named as in UR's URDFs).

    ``d1 = 0.1807``, ``a2 = -0.6127``, ``a3 = -0.57155``, ``d4 = 0.17415``, ``d5 = 0.11985``,
    ``d6 = 0.11655`` (m), ``alpha1 = alpha4 = pi/2``, ``alpha5 = -pi/2`` (rad); the zero
    configuration is the controller's. Example-robot-data's ``ur10`` is the earlier CB-series
    UR10 (``d1 = 0.1273``, ``a2 = -0.612``, ``a3 = -0.5723``, ``d4 = 0.163941``,
    ``d5 = 0.1157``, ``d6 = 0.0922``).

    Examples
    --------
    >>> from rplik.robots import SerialManipulator
    >>> ur10e = SerialManipulator.from_dh(ur10e_dh())
    >>> [round(float(v), 5) for v in ur10e.fkine([0.0] * 6)]  # arm stretched along -x, m
    [-1.18425, -0.2907, 0.06085]
    """
    h = np.pi / 2
    a = (0.0, -0.6127, -0.57155, 0.0, 0.0, 0.0)
    alpha = (h, 0.0, 0.0, h, -h, 0.0)
    d = (0.1807, 0.0, 0.0, 0.17415, 0.11985, 0.11655)
    return [
        {"a": a[k], "alpha": alpha[k], "d": d[k], "theta": 0.0, "type": "R", "name": n}
        for k, n in enumerate(UR_JOINT_NAMES)
    ]
