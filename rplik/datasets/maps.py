"""Column maps for public robot logs (read them unedited with :func:`load_encoder_log`).

* :data:`PANDA_GAZ2019` -- Franka Emika Panda exciting trajectory (Gaz et al., RA-L 2019),
  ``t, q1..q7, dq1..dq7, tau1..tau7`` in s, rad, rad/s, N m.
* :data:`KUKA_KR300_WEIGAND2021` -- KUKA KR300 R2500 ultra trajectories (Weigand et al. 2021):
  degrees converted to rad; motor-encoder positions become ``q{j}_rad``, the link-side secondary
  encoders of axes 1-3 ``q{j}_sec_rad``; the measured motor torque ``tau_m{j}_Nm``; references
  ``q{j}_ref_rad`` / ``qd{j}_ref_rad_s``; the authors' model feed-forward ``tau{j}_ff_Nm``. The
  all-zero secondary channels of axes 4-6 and the offset-shifted ``act_torque_rel`` copy are
  ignored. Gear ratios, torque constants and motor inertias from the authors' model go to
  ``attrs``.
* :data:`TIAGO_FIGAROH` -- PAL TIAGo ROS ``/joint_states`` export (FIGAROH examples), three files
  (position, velocity, effort) with one time column: the prismatic torso is joint 1 (m, N), arm
  joints 1-7 are joints 2-8 (rad). Arm efforts become joint torques with
  ``tau = reduction_ratio * kmotor * effort`` as in FIGAROH's identification script; the torso
  effort is kept as logged (``f1_N``), without the script's ``+ 9.81 * subtree mass`` offset.

Examples
--------
>>> PANDA_GAZ2019.resolve("dq3")
('qd3_rad_s', 1.0)
>>> KUKA_KR300_WEIGAND2021.resolve("act_pos_mot_deg_2")[0]
'q2_rad'
"""

from __future__ import annotations

from rplik.datasets.columnmap import ColumnMap

__all__ = ["KUKA_KR300_WEIGAND2021", "PANDA_GAZ2019", "TIAGO_FIGAROH"]

PANDA_GAZ2019 = ColumnMap.per_joint(
    {"t": "t_s", "q{j}": "q{j}_rad", "dq{j}": "qd{j}_rad_s", "tau{j}": "tau{j}_Nm"},
    joints=range(1, 8),
    metadata={"robot": "Franka Emika Panda", "source": "Gaz et al., RA-L 4(4), 2019"},
    name="PANDA_GAZ2019",
)

_KUKA_U = [256.857, 267.429, 252.333, 221.0, 239.619, 154.323]
_KUKA_KT = [1.81, 1.89, 1.89, 1.41, 1.41, 1.41]
_KUKA_JMR = [0.00923, 0.0118, 0.0118, 0.01, 0.01, 0.01]

_kuka = ColumnMap.per_joint(
    {
        "t": "t_s",
        "act_pos_mot_deg_{j}": ("q{j}_rad", "deg"),
        "act_vel_mot_deg_per_s_{j}": ("qd{j}_rad_s", "deg/s"),
        "act_torque_abs_nm_{j}": "tau_m{j}_Nm",
        "ref_pos_deg_{j}": ("q{j}_ref_rad", "deg"),
        "ref_vel_simple_deg_per_s_{j}": ("qd{j}_ref_rad_s", "deg/s"),
        "tau_ff_nm_{j}": "tau{j}_ff_Nm",
    },
    joints=range(1, 7),
    ignore=["act_torque_rel_nm_{j}"],
)
_kuka_sec = ColumnMap.per_joint(
    {
        "act_pos_se_deg_{j}": ("q{j}_sec_rad", "deg"),
        "act_vel_se_deg_per_s_{j}": ("qd{j}_sec_rad_s", "deg/s"),
    },
    joints=range(1, 4),
)
KUKA_KR300_WEIGAND2021 = ColumnMap(
    {**_kuka.columns, **_kuka_sec.columns},
    ignore=(
        *_kuka.ignore,
        *[f"act_pos_se_deg_{j}" for j in range(4, 7)],
        *[f"act_vel_se_deg_per_s_{j}" for j in range(4, 7)],
    ),
    metadata={
        "robot": "KUKA KR300 R2500 ultra",
        "source": "Weigand et al. 2021, github.com/JonasWeigand/Robot_Identification",
        "joints": {
            j + 1: {"gear_ratio": u, "torque_constant_Nm_A": kt, "motor_inertia_kg_m2": jm}
            for j, (u, kt, jm) in enumerate(zip(_KUKA_U, _KUKA_KT, _KUKA_JMR, strict=True))
        },
    },
    name="KUKA_KR300_WEIGAND2021",
)

_TIAGO_ARM_RATIO = [100, 100, 100, 100, 336, 336, 336]
_TIAGO_ARM_KMOTOR = [0.136, 0.136, -0.087, -0.087, -0.0613, -0.0613, -0.0613]
_tiago: dict = {
    "t": "t_s",
    "- torso_lift_joint_position": "q1_m",
    "- torso_lift_joint_velocity": "qd1_m_s",
    "- torso_lift_joint_effort": "f1_N",
}
for _k in range(1, 8):
    _tiago[f"- arm_{_k}_joint_position"] = f"q{_k + 1}_rad"
    _tiago[f"- arm_{_k}_joint_velocity"] = f"qd{_k + 1}_rad_s"
    _tiago[f"- arm_{_k}_joint_effort"] = (
        f"tau{_k + 1}_Nm",
        _TIAGO_ARM_RATIO[_k - 1] * _TIAGO_ARM_KMOTOR[_k - 1],
    )
TIAGO_FIGAROH = ColumnMap(
    _tiago,
    metadata={
        "robot": "PAL TIAGo (prismatic torso + 7-DOF arm)",
        "source": "FIGAROH examples, github.com/thanhndv212/figaroh-examples",
        "joint_names": ["torso_lift_joint"] + [f"arm_{k}_joint" for k in range(1, 8)],
    },
    name="TIAGO_FIGAROH",
)
