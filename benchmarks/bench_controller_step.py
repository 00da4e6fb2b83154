"""Time the sampled controllers' own step per sample, and the first-call compile of its kernels.

Usage: ``python benchmarks/bench_controller_step.py [--duration 10.0] [--src DIR] [--no-compile]``

Runs :func:`rplik.simulate.simulate_adaptive` on the reproduction's helix at 1 kHz (the
payload scenario, seed 0, half a count of position noise) with ``adapt="rls"``, ``"slotine-li"``
and ``"none"``, timing each call of the controller (:class:`rplik.ctrl.AdaptiveComputedTorque`
or :class:`rplik.ctrl.SlotineLi`, sensing included, the plant excluded) and the whole run. Then,
in two fresh processes sharing an empty numba cache (``NUMBA_CACHE_DIR``), the first call of
each compiled step: compiled in the first process, loaded from the cache in the second. Prints
one JSON line and writes it to ``benchmarks/results/bench_controller_step.json``.

``--src DIR`` times the rplik found in ``DIR`` instead of this checkout's, e.g. an older commit
exported with ``git archive COMMIT rplik | tar -x -C DIR`` (with ``--no-compile`` where it has
no compiled steps): run both, one after the other, for a before/after on the same machine.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

FIRST_CALLS = r"""
import json, time
import numpy as np
from rplik.ctrl import _step, default_drives
from rplik.ctrl.adaptive import _slotine_li_step
from rplik.ctrl.detect import ThresholdDetector
from rplik.ctrl.estimator import ArmRegressor
from rplik.ctrl.sensing import Sensing
from rplik.manipulator import CylindricalManipulator
v, z3, z11 = np.array([0.1, 0.2, 0.3]), np.zeros((2, 3)), np.zeros(11)
table = default_drives().law_table()
calls = {
    "Sensing.read": lambda: Sensing([1e-5] * 3, np.zeros((2, 3)), 1e2, 1e3, v).read(0, v, v, v),
    "ArmRegressor.matrix": lambda: ArmRegressor(CylindricalManipulator()).matrix(v, v, v),
    "observe": lambda: _step.observe(v, v, v, v, z11, np.eye(11), v, table, 0.1, 9.81,
                                     np.empty((3, 11)), np.empty((5, 3))),
    "feedforward": lambda: _step.feedforward(np.zeros((2, 3, 11)), 0, z11, z3, z3, table,
                                             np.empty(3)),
    "slotine_li_step": lambda: _slotine_li_step(0, v, v, z3, z3, z3, v, v, z11, 1e-3, True,
                                                z11.copy(), 0.1, 9.81, table,
                                                np.empty((3, 11)), np.empty(3)),
    "ThresholdDetector.update": lambda: ThresholdDetector(25.0).update(v, np.eye(3)),
}
out = {}
for name, call in calls.items():
    t0 = time.perf_counter()
    call()
    out[name] = round(time.perf_counter() - t0, 3)
print(json.dumps(out))
"""


def controller_times(duration: float) -> dict[str, dict[str, float]]:
    from rplik.ctrl import adaptive
    from rplik.simulate import make_scenario, simulate_adaptive
    from rplik.trajectory import helix

    spent = {"s": 0.0, "n": 0}
    for cls in (adaptive.AdaptiveComputedTorque, adaptive.SlotineLi):
        step = cls.__call__

        def timed(self, *args, _step=step):  # type: ignore[no-untyped-def]
            t0 = time.perf_counter()
            u = _step(self, *args)
            spent["s"] += time.perf_counter() - t0
            spent["n"] += 1
            return u

        cls.__call__ = timed  # type: ignore[method-assign]
    tr = helix(duration=duration, rate_hz=1000.0)
    pay = make_scenario("payload", duration=duration)
    short = (tr.t[:300], tr.q[:300], tr.qd[:300], tr.qdd[:300])
    for law in ("rls", "slotine-li"):  # compile (or load) the kernels outside the timing
        simulate_adaptive(*short, adapt=law, seed=0, position_noise=0.5)
    out = {}
    for law in ("rls", "slotine-li", "none"):
        spent.update(s=0.0, n=0)
        t0 = time.perf_counter()
        simulate_adaptive(
            tr.t, tr.q, tr.qd, tr.qdd, adapt=law, scenario=pay, seed=0, position_noise=0.5
        )
        out[law] = {
            "run_wall_s": round(time.perf_counter() - t0, 3),
            "controller_us_per_sample": round(spent["s"] / spent["n"] * 1e6, 1),
        }
    return out


def first_calls(src: str) -> dict[str, dict[str, float]]:
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache, "PYTHONPATH": src}
        runs = []
        for _ in range(2):
            res = subprocess.run(
                [sys.executable, "-c", FIRST_CALLS], env=env, capture_output=True, text=True,
                check=True,
            )  # fmt: skip
            runs.append(json.loads(res.stdout))
    return {"compile_s": runs[0], "cached_s": runs[1]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0)
    parser.add_argument("--src", default=str(ROOT), help="folder holding the rplik to time")
    parser.add_argument("--no-compile", action="store_true", help="skip the first-call timings")
    args = parser.parse_args()
    sys.path.insert(0, args.src)
    out = {
        "bench": "controller_step",
        "src": args.src,
        "duration_s": args.duration,
        "controller_rate_Hz": 1000.0,
        "laws": controller_times(args.duration),
        "first_call": None if args.no_compile else first_calls(args.src),
        "load_average": os.getloadavg(),
    }
    line = json.dumps(out)
    print(line)
    results = Path(__file__).resolve().parent / "results"
    results.mkdir(exist_ok=True)
    (results / "bench_controller_step.json").write_text(line + "\n")


if __name__ == "__main__":
    main()
