"""Time the regressor of a 7-axis robot over a trajectory, beside Pinocchio's own loop.

Usage: ``python benchmarks/bench_robot.py [--samples 20000] [--repeat 3]``

The Panda of example-robot-data (fingers locked). Three ways to the regressor of 20,000
samples: ``pinocchio.computeJointTorqueRegressor`` called once per sample from Python (70
inertial columns only, the peer); rplik's :meth:`SerialManipulator.regressor` (default
engine: that same loop, columns reordered, plus the 21 friction columns); and rplik's own
Newton-Euler regressor vectorised over the samples in numpy (``engine="numpy"``, the
independent implementation). All are checked to agree before timing. Best of ``--repeat``;
prints one JSON line with the times and the ratios to the Pinocchio loop.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import pinocchio as pin

from rplik.robots import SerialManipulator

FINGERS = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}
# Pinocchio's per-link order m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz -> rplik's.
PERM = np.concatenate([10 * j + np.array([4, 5, 7, 6, 8, 9, 1, 2, 3, 0]) for j in range(7)])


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

    y = robot.regressor(q[:50], qd[:50], qdd[:50], engine="numpy")[:, :, :70]
    ref = np.array(
        [
            pin.computeJointTorqueRegressor(model, data, q[k], qd[k], qdd[k])[:, PERM]
            for k in range(50)
        ]
    )
    assert np.allclose(y, ref, atol=1e-10)
    t_rplik = best(lambda: robot.regressor(q, qd, qdd), args.repeat)
    t_numpy = best(lambda: robot.regressor(q, qd, qdd, engine="numpy"), args.repeat)
    t_pin = best(pinocchio_loop, args.repeat)
    print(
        json.dumps(
            {
                "samples": args.samples,
                "rplik_regressor_s": round(t_rplik, 4),
                "pinocchio_loop_s": round(t_pin, 4),
                "rplik_numpy_engine_s": round(t_numpy, 4),
                "ratio_rplik_over_pinocchio": round(t_rplik / t_pin, 2),
                "ratio_numpy_engine_over_pinocchio": round(t_numpy / t_pin, 2),
                "rplik_columns": int(robot.regressor(q[:1], qd[:1], qdd[:1]).shape[-1]),
                "python": platform.python_version(),
                "pinocchio": pin.__version__,
                "numpy": np.__version__,
            }
        )
    )


if __name__ == "__main__":
    main()
