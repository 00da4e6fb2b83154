"""Write tests/data/simulate_reference.npz: small closed-loop runs of every simulate path.

Run from the repository root: ``python tests/data/make_simulate_reference.py``. The stored file
was written by rplik at commit 5e6901e (before the simulator was split, issue 19), so
tests/test_simulate_reference.py checks that the restructured code reproduces it.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

from rplik.simulate import SensorNoise, demo_helix, simulate  # noqa: E402

#: name -> (duration s, log rate Hz, simulate keyword arguments)
CASES = {
    "continuous_ff+pd": (0.3, 200.0, {"controller": "ff+pd"}),
    "continuous_pid_noise": (
        0.3,
        200.0,
        {"controller": "pid", "noise": SensorNoise(position=1e-5, torque=0.1), "seed": 4},
    ),
    "sampled500_ff+pid": (0.2, 1000.0, {"controller": "ff+pid", "controller_rate_hz": 500.0}),
    "sampled250_pd": (0.2, 1000.0, {"controller": "pd", "controller_rate_hz": 250.0}),
    "foc_ff+pd": (0.02, 1000.0, {"controller": "ff+pd", "drive": "foc"}),
}
FIELDS = ("q", "qd", "qdd", "tau", "T_e", "T_cmd", "i_q", "counts", "tau_meas")


def run(name: str):  # type: ignore[no-untyped-def]
    """The simulation of case ``name``."""
    duration, rate, kwargs = CASES[name]
    t, q, qd, qdd = demo_helix(duration, rate, turns=0.1, rise=0.05)
    return simulate(t, q, qd, qdd, **kwargs)


if __name__ == "__main__":
    arrays = {f"{name}/{f}": getattr(run(name), f) for name in CASES for f in FIELDS}
    np.savez_compressed(REPO / "tests" / "data" / "simulate_reference.npz", **arrays)
