"""Write tests/data/simulate_reference.npz: small closed-loop runs of every simulate path.

Run from the repository root with the checkout of commit 5e6901e in a folder (``git worktree add
/tmp/rplik-5e6901e 5e6901e``): ``python tests/data/make_simulate_reference.py /tmp/rplik-5e6901e``.
That commit is the simulator before it was split (issue 19), so tests/test_simulate_reference.py
checks that the restructured code reproduces it. The earlier checkout runs with today's
reference sampling (``_old_checkout.use_reference_spline``, the fix of issue 24). Without a
folder, the script runs this checkout.

The paths that integrate with SciPy's Radau (the continuous controller, the FOC drive) run at
:data:`INTEGRATOR_RTOL` and :data:`INTEGRATOR_ATOL`, tighter than ``simulate``'s defaults
(1e-6, 1e-9): two runs at one tolerance that differ in the last bits of any operation take
different steps and then differ by up to the integrator's global error, which the tolerance
bounds. At rtol 1e-9 that error is at most 5.4e-9 of a signal's largest value on these cases
(the FOC drive's torques; measured against runs at rtol 1e-10), so the test compares them at
:data:`INTEGRATED_RTOL`. The sampled-data paths are rplik's own fixed-step Runge-Kutta and
compiled kernels, compared at 1e-9 (numba's ``exp``/``tanh`` against numpy's, carried by the
loop).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
EARLIER = __name__ == "__main__" and len(sys.argv) > 1  # a folder holding another rplik
sys.path.insert(0, sys.argv[1] if EARLIER else str(REPO))

from rplik.simulate import SensorNoise, demo_helix, simulate  # noqa: E402

#: Radau's tolerances for the integrated paths (passed to ``simulate``).
INTEGRATOR_RTOL, INTEGRATOR_ATOL = 1e-9, 1e-11
#: The comparison of an integrated path: 100 times the integrator's rtol, of each signal's
#: largest value (the global error of an adaptive step is relative to the signal's scale).
INTEGRATED_RTOL = 100 * INTEGRATOR_RTOL
#: The comparison of a sampled-data path: 1e-9 of each value, 1e-12 of the signal's largest.
SAMPLED_RTOL, SAMPLED_ATOL = 1e-9, 1e-12
_TIGHT = {"rtol": INTEGRATOR_RTOL, "atol": INTEGRATOR_ATOL}

#: name -> (duration s, log rate Hz, simulate keyword arguments)
CASES = {
    "continuous_ff+pd": (0.3, 200.0, {"controller": "ff+pd", **_TIGHT}),
    "continuous_pid_noise": (
        0.3,
        200.0,
        {
            "controller": "pid",
            "noise": SensorNoise(position=1e-5, torque=0.1),
            "seed": 4,
            **_TIGHT,
        },
    ),
    "sampled500_ff+pid": (0.2, 1000.0, {"controller": "ff+pid", "controller_rate_hz": 500.0}),
    "sampled250_pd": (0.2, 1000.0, {"controller": "pd", "controller_rate_hz": 250.0}),
    "foc_ff+pd": (0.02, 1000.0, {"controller": "ff+pd", "drive": "foc", **_TIGHT}),
}
FIELDS = ("q", "qd", "qdd", "tau", "T_e", "T_cmd", "i_q", "counts", "tau_meas")


def tolerance(name: str) -> tuple[float, float]:
    """``(rtol, atol)`` of case ``name``: ``atol`` as a fraction of each signal's largest value."""
    if "rtol" in CASES[name][2]:
        return INTEGRATED_RTOL, INTEGRATED_RTOL
    return SAMPLED_RTOL, SAMPLED_ATOL


def run(name: str):  # type: ignore[no-untyped-def]
    """The simulation of case ``name``."""
    duration, rate, kwargs = CASES[name]
    t, q, qd, qdd = demo_helix(duration, rate, turns=0.1, rise=0.05)
    return simulate(t, q, qd, qdd, **kwargs)


if __name__ == "__main__":
    if EARLIER:
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        from _old_checkout import use_reference_spline

        print("reference spline patched into", use_reference_spline())
    arrays = {f"{name}/{f}": getattr(run(name), f) for name in CASES for f in FIELDS}
    np.savez_compressed(REPO / "tests" / "data" / "simulate_reference.npz", **arrays)
