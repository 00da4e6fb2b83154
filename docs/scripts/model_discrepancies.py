"""Print the table of the paper's model errors along rplik's default helix (docs/model.md).

Run: ``python docs/scripts/model_discrepancies.py``
"""

from __future__ import annotations

import numpy as np

from rplik.manipulator import CylindricalManipulator
from rplik.trajectory import helix


def main() -> None:
    arm = CylindricalManipulator()
    traj = helix(arm)
    q, qd, qdd = traj.q, traj.qd, traj.qdd
    c, s = np.cos(q[:, 0]), np.sin(q[:, 0])
    rows = []

    # Eq. 6 read as atan2(y=Px, x=Py) returns -theta1.
    theta_paper = np.arctan2(traj.p[:, 0], traj.p[:, 1])
    rows.append(
        (
            "Eq. 6 (IK of theta1)",
            "atan2(Px, Py) returns -theta1",
            f"largest error {np.degrees(np.abs(theta_paper - q[:, 0]).max()):.1f} deg",
        )
    )

    # Eq. 10/12/13: column 3 of the Jacobian [sin, cos, 0] instead of [-sin, cos, 0].
    r = q[:, 2] + 0.35
    j_paper = np.zeros((len(q), 3, 3))
    j_paper[:, 0, 0], j_paper[:, 1, 0] = -c * r, -s * r
    j_paper[:, 2, 1] = 1
    j_paper[:, 0, 2], j_paper[:, 1, 2] = s, c
    v_paper = np.einsum("nij,nj->ni", j_paper, qd)
    v_err = np.linalg.norm(v_paper - traj.pd, axis=1)
    speed = np.linalg.norm(traj.pd, axis=1)
    rows.append(
        (
            "Eq. 10, 12, 13 (Jacobian column 3)",
            "sign of the sin(theta1) entry",
            f"tip-velocity error up to {v_err.max():.3f} m/s "
            f"({100 * v_err.max() / speed.max():.0f} % of the tip speed)",
        )
    )

    # Eq. 17-19 against the correct torques.
    right = arm.inverse_dynamics(q, qd, qdd)
    wrong = arm.paper_torques(q, qd, qdd)
    for j, (name, unit) in enumerate((("tau1", "N·m"), ("tau2", "N"), ("tau3", "N"))):
        err = wrong[:, j] - right[:, j]
        rows.append(
            (
                f"Eq. {17 + j} ({name})",
                "not derived from any Lagrangian of the arm",
                f"RMS error {np.sqrt(np.mean(err**2)):.3g} {unit}, max {np.abs(err).max():.3g} "
                f"{unit} (correct RMS {np.sqrt(np.mean(right[:, j] ** 2)):.3g} {unit})",
            )
        )

    # A30's mass matrix at theta1 = 0.
    _m1, m2, m3 = arm.masses
    rows.append(
        (
            "A30 (mass matrix)",
            "M33 = -2 (m1 sin + m2 cos) at theta1 = 0",
            f"M33 = {-2 * m2:.1f} kg (correct: m3 = {m3:.1f} kg); M13 != M31",
        )
    )

    print("| equation | what is wrong | size along the default helix |")
    print("|---|---|---|")
    for row in rows:
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
