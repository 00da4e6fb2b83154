"""Time the regressor of a 7-axis robot over a trajectory, beside Pinocchio's own loop.

Usage: ``python benchmarks/bench_robot.py [--samples 20000] [--repeat 3]``

The Panda of example-robot-data (fingers locked). Four ways to the regressor of 20,000
samples: ``pinocchio.computeJointTorqueRegressor`` called once per sample from Python (70
inertial columns only, the peer); rplik's :meth:`SerialManipulator.regressor` with its
default engine (``"numba"``: the compiled Newton-Euler regressor, 70 inertial plus 21
friction columns, on one thread; also timed with ``threads=`` one per core); the same recursion vectorised over the samples in numpy
(``engine="numpy"``); and ``engine="pinocchio"`` (the peer's loop, columns reordered, plus the
friction columns). All are checked to agree with Pinocchio to 1e-10 of each column's scale
before timing. Best of ``--repeat``, all in this one process.

Then the cold start: the first ``regressor`` call of a fresh process whose numba cache is an
empty folder (the kernel is compiled), and of a second fresh process on that cache (it is
loaded). Prints one JSON line with the times and the ratios to the Pinocchio loop.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import pinocchio as pin

from rplik.robots import SerialManipulator

FINGERS = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}
# Pinocchio's per-link order m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz -> rplik's.
PERM = np.concatenate([10 * j + np.array([4, 5, 7, 6, 8, 9, 1, 2, 3, 0]) for j in range(7)])


ROOT = Path(__file__).resolve().parents[1]
# Times the first regressor call of a fresh process (the robot is built first, untimed).
FIRST_CALL = """
import time, numpy as np
from rplik.robots import SerialManipulator
fingers = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}
robot = SerialManipulator.from_urdf("panda", locked_joints=fingers)
q = np.full((2, 7), 0.3)
t0 = time.perf_counter()
robot.regressor(q, q, q)
print(time.perf_counter() - t0)
"""


def first_call_s(cache: str) -> float:
    """Seconds of the first ``regressor`` call in a fresh process on numba cache ``cache``."""
    env = {**os.environ, "NUMBA_CACHE_DIR": cache, "PYTHONPATH": str(ROOT)}
    out = subprocess.run(
        [sys.executable, "-c", FIRST_CALL], env=env, capture_output=True, text=True, check=True
    )
    return float(out.stdout.strip().splitlines()[-1])


def best(fn, repeat: int) -> float:  # type: ignore[no-untyped-def]
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=20000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    robot = SerialManipulator.from_urdf("panda", locked_joints=FINGERS)
    rng = np.random.default_rng(0)
    q, qd, qdd = (rng.uniform(-2, 2, size=(args.samples, 7)) for _ in range(3))
    model, data = robot.model, robot.model.createData()

    def pinocchio_loop() -> np.ndarray:
        out = np.empty((len(q), 7, 70))
        for k in range(len(q)):
            out[k] = pin.computeJointTorqueRegressor(model, data, q[k], qd[k], qdd[k])
        return out

    ref = np.array(
        [
            pin.computeJointTorqueRegressor(model, data, q[k], qd[k], qdd[k])[:, PERM]
            for k in range(50)
        ]
    )
    scale = np.maximum(1.0, np.abs(ref).max(axis=1, keepdims=True))
    for engine in ("numba", "numpy", "pinocchio"):
        y = robot.regressor(q[:50], qd[:50], qdd[:50], engine=engine)[:, :, :70]
        assert (np.abs(y - ref) / scale).max() <= 1e-10, engine
    t_rplik = best(lambda: robot.regressor(q, qd, qdd), args.repeat)
    cores = os.cpu_count() or 1
    t_cores = best(lambda: robot.regressor(q, qd, qdd, threads=cores), args.repeat)
    t_numpy = best(lambda: robot.regressor(q, qd, qdd, engine="numpy"), args.repeat)
    t_pin_engine = best(lambda: robot.regressor(q, qd, qdd, engine="pinocchio"), args.repeat)
    t_pin = best(pinocchio_loop, args.repeat)
    with tempfile.TemporaryDirectory() as cache:
        cold, cached = first_call_s(cache), first_call_s(cache)
    print(
        json.dumps(
            {
                "samples": args.samples,
                "rplik_regressor_s": round(t_rplik, 4),
                "pinocchio_loop_s": round(t_pin, 4),
                "rplik_threads_per_core_s": round(t_cores, 4),
                "rplik_numpy_engine_s": round(t_numpy, 4),
                "rplik_pinocchio_engine_s": round(t_pin_engine, 4),
                "ratio_rplik_over_pinocchio": round(t_rplik / t_pin, 2),
                "ratio_threads_per_core_over_pinocchio": round(t_cores / t_pin, 2),
                "ratio_numpy_engine_over_pinocchio": round(t_numpy / t_pin, 2),
                "ratio_pinocchio_engine_over_pinocchio": round(t_pin_engine / t_pin, 2),
                "first_call_empty_cache_s": round(cold, 2),
                "first_call_cached_s": round(cached, 3),
                "rplik_columns": int(robot.regressor(q[:1], qd[:1], qdd[:1]).shape[-1]),
                "cpu_count": cores,
                "python": platform.python_version(),
                "pinocchio": pin.__version__,
                "numba": numba.__version__,
                "numpy": np.__version__,
            }
        )
    )


if __name__ == "__main__":
    main()
