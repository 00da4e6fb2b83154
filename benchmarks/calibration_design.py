"""How well 12 poses chosen from 100 candidates calibrate, against all 100 (UR10, simulated).

Usage: ``python benchmarks/calibration_design.py [--draws 5] [--n 12]``

For each draw: known errors in the identifiable parameters (1 mm, 1 mrad), 100 random
candidate poses measured as camera poses with 0.1 mm / 0.1 mrad noise, 200 held-out poses
with their own noise. The held-out error is the mean 3-D position error of a calibration
against the held-out measurements. Printed per level of calibration (joint offsets with the
base and tool frames; every joint parameter), as the ratio to the calibration from all 100:
12 poses chosen by greedy D-optimality, DETMAX and the information ranking, and 12 random
poses (mean of 3 sets). Also the ratio the best 12 poses can be expected to give: the excess
prediction variance ``v = trace(M_test A⁻¹)`` (``A`` the information of the chosen poses,
``M_test`` the mean information of a held-out position, in units of the noise variance)
minimised over the candidates by an exchange search, and ``sqrt((1 + v_12) / (1 + v_100))``.
A numerical fact the docs quote (``docs/calibration.md``), not a timing.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from rplik.calibration import (
    CalibrationModel,
    calibrate,
    identifiable_parameters,
    random_configurations,
    random_errors,
    simulate_measurements,
)
from rplik.calibration.design import pose_blocks, select_poses
from rplik.robots import SerialManipulator

NOISE = {"position": 1e-4, "orientation": 1e-4}


def _variance(blocks, test_info, idx):  # type: ignore[no-untyped-def]
    a = sum(blocks[i].T @ blocks[i] for i in idx)
    return float(np.trace(test_info @ np.linalg.inv(a)))


def _bound(blocks, test_info, n, start):  # type: ignore[no-untyped-def]
    chosen = list(start)
    best = _variance(blocks, test_info, chosen)
    improved = True
    while improved:
        improved = False
        for pos in range(n):
            for c in range(len(blocks)):
                if c in chosen:
                    continue
                trial = chosen.copy()
                trial[pos] = c
                v = _variance(blocks, test_info, trial)
                if v < best - 1e-12:
                    chosen, best, improved = trial, v, True
    return best


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--draws", type=int, default=5)
    ap.add_argument("--n", type=int, default=12)
    args = ap.parse_args()
    ur10 = SerialManipulator.from_urdf("ur10")
    model = CalibrationModel(ur10)
    probe = simulate_measurements(
        model, np.zeros(len(model.names)), random_configurations(ur10, 1), "pose"
    )
    print(f"UR10, {args.n} of 100 poses, {args.draws} draws; held-out error / that of all 100")
    for level in ("offsets", "joints"):
        words = (level, "base", "tool")
        ident = identifiable_parameters(model, probe, words)
        rows, bounds = [], []
        for s in range(args.draws):
            truth = random_errors(model, ident.kept, seed=s)
            q = random_configurations(ur10, 100, seed=1000 + s)
            cand = simulate_measurements(model, truth, q, "pose", noise=NOISE, seed=2000 + s)
            qt = random_configurations(ur10, 200, seed=3000 + s)
            test = simulate_measurements(model, truth, qt, "pose", noise=NOISE, seed=4000 + s)
            blocks = pose_blocks(model, cand, ident.kept, sigma=NOISE)
            tb = pose_blocks(model, test, ident.kept, sigma=NOISE)
            test_info = sum(b[:3].T @ b[:3] for b in tb) / (3 * len(tb))

            def held_out(idx, cand=cand, test=test, words=words, ident=ident):  # type: ignore[no-untyped-def]
                res = calibrate(ur10, cand.subset(idx), unknowns=words, sigma=NOISE,
                                register=False, identifiability=ident)  # fmt: skip
                return float(np.nanmean(res.errors(test)[0]))

            full = held_out(np.arange(100))
            sel = {m: select_poses(blocks, args.n, method=m, seed=s).indices
                   for m in ("greedy", "detmax", "ranking")}  # fmt: skip
            row = [held_out(idx) / full for idx in sel.values()]
            rng = np.random.default_rng(s)
            row.append(np.mean([held_out(rng.choice(100, args.n, replace=False)) / full
                                for _ in range(3)]))  # fmt: skip
            rows.append(row)
            v12 = _bound(blocks, test_info, args.n, sel["greedy"])
            v100 = _variance(blocks, test_info, range(100))
            bounds.append(np.sqrt((1 + v12) / (1 + v100)))
        mean = np.mean(rows, axis=0)
        print(
            f"{level:>8} ({len(ident.kept)} parameters): greedy {mean[0]:.3f}, detmax "
            f"{mean[1]:.3f}, ranking {mean[2]:.3f}, random {mean[3]:.3f}; "
            f"expected of the best {args.n} poses {np.mean(bounds):.3f}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
