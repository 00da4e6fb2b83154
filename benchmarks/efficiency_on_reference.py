"""How far the transmission-efficiency fix (issue 25, item 7) would move the stored references.

Usage: ``python benchmarks/efficiency_on_reference.py``

rplik switches the transmission's efficiency on the motor's power ``T_e r q̇``
(:func:`rplik.drives.drivetrain.drive_effort`); the power balance of the transmission switches
it on the power through it, ``T_t r q̇`` with ``T_t = T_e - J r q̈ - B r q̇``. This script takes
the logged motion and motor torques of each run stored in ``tests/data/simulate_reference.npz``
(the RPP arm, :func:`rplik.ctrl.default_drives`), checks that the current law reproduces the
stored efforts, and prints per joint the largest change of the efforts the fixed law would
give on the same motion, as a fraction of each joint's largest effort. The stored runs are
compared at 1e-7 (integrated) and 1e-9 (sampled), so the fix cannot land without regenerating
them.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from rplik.ctrl import default_drives  # noqa: E402 - after the path
from rplik.drives.transmission import smooth_efficiency  # noqa: E402


def main() -> None:
    stored = np.load(ROOT / "tests" / "data" / "simulate_reference.npz")
    law = default_drives()._law()
    r, log_eta, p0 = law["ratio"], np.log(law["efficiency"]), law["power_scale_W"]
    j, b_m, b_t = law["rotor_inertia"], law["rotor_friction"], law["joint_viscous"]
    out = {}
    for case in sorted({key.split("/")[0] for key in stored}):
        qd, qdd, t_e, tau = (stored[f"{case}/{f}"] for f in ("qd", "qdd", "T_e", "tau"))
        t_t = t_e - j * r * qdd - b_m * r * qd  # torque into the transmission, N·m
        motor = smooth_efficiency(t_e * r * qd, log_eta, p0) * r * t_t - b_t * qd
        through = smooth_efficiency(t_t * r * qd, log_eta, p0) * r * t_t - b_t * qd
        scale = np.abs(tau).max(axis=0)
        out[case] = {
            "current_law_reproduces_stored": float(np.abs(motor - tau).max() / scale.max()),
            "fix_changes_effort_by": (np.abs(through - motor).max(axis=0) / scale)
            .round(4)
            .tolist(),
        }
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
