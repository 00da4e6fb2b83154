"""Time the LM calibration of a 6-axis robot from 30 poses, beside finite-difference LM.

Usage: ``python benchmarks/bench_calibration.py [--poses 30] [--repeat 5]
[--out benchmarks/results/calibration.json]``

The UR10 of example-robot-data with known errors in its 30 identifiable parameters (1 mm,
1 mrad), 30 random poses measured as camera poses with 0.1 mm / 0.1 mrad noise. Three timings,
best of ``--repeat``:

* ``rplik.calibration.calibrate`` end to end (closed-form registration of the frames, the
  structural identifiability analysis on 100 random configurations, the pose-set check,
  Levenberg-Marquardt with the analytic Jacobian, the covariance): the issue's target is
  under 1 s;
* its solver alone: ``scipy.optimize.least_squares(method="lm")`` with the analytic Jacobian,
  from the registered start, on the identifiable parameters;
* the peer: the same ``least_squares(method="lm")`` on the same residuals, the same start and
  the same parameters (the identifiability analysis handed to it for free), with MINPACK's
  forward-difference Jacobian (``jac="2-point"``), its strongest plain form.

Both solvers are checked to reach the same estimate (to 1e-6 of each parameter's std). BLAS
runs single-threaded (``OMP_NUM_THREADS``, ``OPENBLAS_NUM_THREADS``, ``MKL_NUM_THREADS`` =
``RPLIK_BENCH_BLAS_THREADS``, default 1, set before numpy is imported): the matrices are small,
and on a loaded 2-core machine threaded BLAS made one calibration ten times slower, the same
for both sides. Prints one JSON line with the times and the ratio.
"""

from __future__ import annotations

import os

os.environ.update(
    dict.fromkeys(
        ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"),
        os.environ.get("RPLIK_BENCH_BLAS_THREADS", "1"),
    )
)

import argparse
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from scipy.optimize import least_squares

from rplik._atomic import atomic_write
from rplik.calibration import (
    CalibrationModel,
    calibrate,
    identifiable_parameters,
    random_configurations,
    random_errors,
    residuals,
    simulate_measurements,
)
from rplik.calibration.register import register_frames
from rplik.robots import SerialManipulator

NOISE = {"position": 1e-4, "orientation": 1e-4}


def best(fn, repeat: int) -> tuple[float, object]:  # type: ignore[no-untyped-def]
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=30)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--out", type=Path, default=Path("benchmarks/results/calibration.json"))
    args = ap.parse_args()
    ur10 = SerialManipulator.from_urdf("ur10")
    model = CalibrationModel(ur10)
    q = random_configurations(ur10, args.poses, seed=2)
    probe = simulate_measurements(model, np.zeros(len(model.names)), q, "pose")
    truth = random_errors(model, identifiable_parameters(model, probe).kept, seed=1)
    meas = simulate_measurements(model, truth, q, "pose", noise=NOISE, seed=3)

    t_total, res = best(lambda: calibrate(ur10, meas, sigma=NOISE), args.repeat)
    fr = register_frames(model, meas)
    start = CalibrationModel(ur10, base=fr.base, tool=fr.tool, markers=fr.markers)
    kept = np.array([start.index(n) for n in res.identifiability.kept])
    p = len(start.names)

    def full(x: np.ndarray) -> np.ndarray:
        d = np.zeros(p)
        d[kept] = x
        return d

    def fun(x: np.ndarray) -> np.ndarray:
        return residuals(start, meas, full(x), NOISE, jacobian=False).r

    def jac(x: np.ndarray) -> np.ndarray:
        J = residuals(start, meas, full(x), NOISE).J
        return J[:, kept]

    opts = {"method": "lm", "x_scale": "jac", "ftol": 1e-15, "xtol": 1e-15, "gtol": 1e-15}
    x0 = np.zeros(kept.size)
    t_an, sol_an = best(lambda: least_squares(fun, x0, jac=jac, **opts), args.repeat)
    t_fd, sol_fd = best(lambda: least_squares(fun, x0, jac="2-point", **opts), args.repeat)
    std = res.std[[res.model.index(n) for n in res.identifiability.kept]]
    gap = float(np.max(np.abs(sol_an.x - sol_fd.x) / std))
    assert gap < 1e-6, f"the two solvers disagree by {gap:.3g} std"
    record = {
        "robot": "ur10 (example-robot-data)",
        "poses": args.poses,
        "parameters": int(kept.size),
        "calibrate_total_s": round(t_total, 4),
        "lm_analytic_s": round(t_an, 4),
        "lm_finite_difference_s": round(t_fd, 4),
        "ratio_fd_over_analytic": round(t_fd / t_an, 2),
        "ratio_fd_over_calibrate_total": round(t_fd / t_total, 2),
        "solutions_agree_std": gap,
        "blas_threads": os.environ["OPENBLAS_NUM_THREADS"],
        "python": platform.python_version(),
        "numpy": np.__version__,
        "machine": platform.machine(),
    }
    print(json.dumps(record))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(args.out, json.dumps(record, indent=2) + "\n", overwrite=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
