"""One simulated second of the Panda's closed loop, beside a loop of Pinocchio's own ABA.

Usage: ``python benchmarks/bench_panda_loop.py [--seconds 1] [--repeat 1]``

The Panda of example-robot-data (fingers locked) with one drive train per joint
(:func:`rplik.ctrl.default_drives`), computed torque + PD sampled at 1 kHz, the reduced drive
lag, following :func:`rplik.simulate.fourier_reference` (seed 0). Timed:

* ``rplik_simulate``: the whole :func:`rplik.simulate.simulate` call (gains, the python-control
  loop it also builds, feedforward, the sampled loop, efforts, the sensor model);
* ``rplik_loop``: its sampled loop alone (:func:`rplik.ctrl.integrate.integrate_sampled`);
* ``pinocchio_aba``: the peer, a Python loop over the same controller samples and the same
  Runge-Kutta stages (as many per 1 ms hold as rplik takes) whose accelerations are
  ``pinocchio.aba`` (rotor inertia ``r² J`` as the model's armature), with the same PD +
  feedforward torque held per sample.

Prints one JSON line with the times (best of ``--repeat``, s) and the ratios of rplik's to the
peer's. The machine may be shared: the ratios, from one run, are what to compare.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import pinocchio as pin

from rplik.ctrl import default_drives, design_gains, feedforward_torque
from rplik.ctrl.integrate import _SAMPLED_STEP, ReducedLoop, SampledPid, integrate_sampled
from rplik.ctrl.plant import PlantModel
from rplik.drives.foc import FocTuning
from rplik.robots import SerialManipulator
from rplik.simulate import fourier_reference, simulate

FINGERS = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}
RATE = 1000.0


def best(fn, repeat: int) -> tuple[float, object]:  # type: ignore[no-untyped-def]
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def aba_loop(robot, drives, gains, t, q, qd, t_ff, wc):  # type: ignore[no-untyped-def]
    """The peer: PD + feedforward held per sample, RK4 stages of pinocchio.aba."""
    model = robot.model.copy()
    model.armature = drives.ratio**2 * drives.rotor_inertia
    data = model.createData()
    r = drives.ratio
    steps = max(1, math.ceil((1.0 / RATE) / (_SAMPLED_STEP / wc)))
    h = 1.0 / RATE / steps
    x_q, x_v = q[0].copy(), qd[0].copy()
    out = np.empty_like(q)
    for k in range(t.size):
        out[k] = x_q
        u = r * (gains.kp * (q[k] - x_q) + gains.kd * (qd[k] - x_v) + t_ff[k])
        for _ in range(steps):
            a1 = pin.aba(model, data, x_q, x_v, u)
            a2 = pin.aba(model, data, x_q + 0.5 * h * x_v, x_v + 0.5 * h * a1, u)
            a3 = pin.aba(model, data, x_q + 0.5 * h * (x_v + 0.5 * h * a1), x_v + 0.5 * h * a2, u)
            a4 = pin.aba(model, data, x_q + h * (x_v + 0.5 * h * a2), x_v + h * a3, u)
            x_q = x_q + h / 6.0 * (
                x_v + 2 * (x_v + 0.5 * h * a1) + 2 * (x_v + 0.5 * h * a2) + x_v + h * a3
            )
            x_v = x_v + h / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seconds", type=float, default=1.0, help="simulated time, s")
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args()
    robot = SerialManipulator.from_urdf("panda", locked_joints=FINGERS)
    drives = default_drives(joint_kinds=robot.joint_kinds)
    t = np.arange(0.0, args.seconds, 1.0 / RATE)
    q, qd, qdd = fourier_reference(robot, t, seed=0)
    bw = 2.0 * np.pi * 5.0
    gains = design_gains(robot, drives, bandwidth=bw)
    wc = FocTuning().current_bandwidth
    t_ff = feedforward_torque(robot, drives, q, qd, qdd)

    def loop_only():  # type: ignore[no-untyped-def]
        loop = ReducedLoop(PlantModel(robot, drives), gains, wc, t, q, qd, t_ff)
        x0 = np.r_[q[0], qd[0], t_ff[0]]
        return integrate_sampled(loop, SampledPid(loop, RATE), t, x0, RATE)[0]

    def whole():  # type: ignore[no-untyped-def]
        return simulate(
            t, q, qd, qdd, arm=robot, drives=drives, bandwidth=bw, controller_rate_hz=RATE
        )

    whole()  # warm: imports, compiled kernels of other parts
    t_sim, res = best(whole, args.repeat)
    t_loop, _ = best(loop_only, args.repeat)
    t_aba, q_aba = best(lambda: aba_loop(robot, drives, gains, t, q, qd, t_ff, wc), args.repeat)
    print(
        json.dumps(
            {
                "simulated_s": args.seconds,
                "rplik_simulate_s": round(t_sim, 4),
                "rplik_loop_s": round(t_loop, 4),
                "pinocchio_aba_s": round(t_aba, 4),
                "simulate_over_aba": round(t_sim / t_aba, 3),
                "loop_over_aba": round(t_loop / t_aba, 3),
                "rms_error_rad": float(np.sqrt(np.mean(res.error**2))),  # type: ignore[attr-defined]
                "aba_rms_error_rad": float(np.sqrt(np.mean((q - q_aba) ** 2))),  # type: ignore[operator]
                "python": platform.python_version(),
                "pinocchio": pin.__version__,
            }
        )
    )


if __name__ == "__main__":
    main()
