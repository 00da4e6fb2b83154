"""The figures of issue 30: commissioning accuracy on all 16 sets, online Rr, the real currents.

Usage: ``python benchmarks/commissioning_study.py [--seeds 10] [--heating-s 20]``

1. Every shipped parameter set (its stated friction where it has none), its five tests
   simulated once and measured with ``--seeds`` noise seeds, each identified
   (:func:`rplik.commissioning.accuracy_study`): the largest relative error of each parameter
   against the truth under the stated leakage convention (IEEE 112 design A), the largest
   |error| / std, and the torque-speed curve of the identified machine against the true one.
2. The two Haumer records' true leakage split against the convention.
3. The heating scenario (:func:`rplik.commissioning.heating_scenario`, 20 to 95 degC over
   ``--heating-s`` s) at half and at full rated torque: the largest tracking error of Rr and the
   torque error of the tracked and the cold-Rr drive.
4. The recorded no-load currents (``../shared/realdata/induction_motor_params``): frequency,
   rms, phase shifts, unbalance per repetition, and the no-load current the shipped records
   predict when scaled to the motor's nameplate (0.75 hp, 230 V, 60 Hz, 1725 rpm).

Prints the tables and writes ``benchmarks/results/commissioning_study.json``. These are
numerical facts (the docs quote them), not timings.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from rplik.commissioning import (  # noqa: E402
    accuracy_study,
    heating_scenario,
    inverse_gamma,
    motor_under_test,
    no_load_current_prediction,
    track_fundamental,
    truth_under_convention,
)

SHARED = Path(os.environ.get("RPLIK_SHARED", ROOT.parent / "shared"))
ITSC = (
    SHARED
    / "realdata/induction_motor_params/itsc_recorded_currents/itsc_healthy_cropped_currents.csv"
)


def accuracy(seeds: int) -> dict:
    df = accuracy_study(seeds=range(seeds))
    worst = df.assign(abs_error=df["error"].abs(), abs_z=df["z"].abs())
    by_param = worst.groupby("parameter")[["abs_error", "abs_z", "relative_std"]].max()
    by_motor = worst.pivot_table(
        index="motor", columns="parameter", values="abs_error", aggfunc="max"
    )
    torque = df.groupby("motor")["torque_error"].max()
    print(
        f"\n1. {df['motor'].nunique()} sets x {seeds} seeds: largest |relative error| per parameter"
    )
    print(
        (by_param * [100, 1, 100])
        .rename(
            columns={"abs_error": "max |error| %", "abs_z": "max |z|", "relative_std": "max std %"}
        )
        .round(4)
        .to_string()
    )
    print("\nlargest |relative error| (%) per set:")
    print((by_motor * 100).round(3).to_string())
    print(
        f"\nlargest torque-speed error of the identified machine: {100 * torque.max():.4f} % ({torque.idxmax()})"
    )
    print(f"identification time per run: median {df['identify_s'].median():.3f} s of CPU")
    return {
        "seeds": seeds,
        "max_abs_error": float(worst["abs_error"].max()),
        "max_abs_error_by_parameter": by_param["abs_error"].to_dict(),
        "max_abs_z_by_parameter": by_param["abs_z"].to_dict(),
        "max_abs_error_by_motor": by_motor.max(axis=1).to_dict(),
        "max_torque_speed_error": float(torque.max()),
        "all_within_1_percent": bool(worst["abs_error"].max() < 0.01),
    }


def conventions() -> dict:
    print("\n2. the Haumer records' leakage split against the convention (design A, half and half)")
    out = {}
    for name in ("Imc112M04", "Imc132M04"):
        m = motor_under_test(name)
        truth = truth_under_convention(m, "A")
        share = m.Lls / (m.Lls + m.Llr)
        diff = {
            k: truth[k] / getattr(m, f) - 1.0
            for k, f in (("Lls_H", "Lls"), ("Llr_H", "Llr"), ("Lm_H", "Lm"), ("Rr_ohm", "Rr"))
        }
        print(
            f"   {name}: record's stator share {share:.3f}; convention - record: "
            + ", ".join(f"{k} {100 * v:+.2f} %" for k, v in diff.items())
        )
        out[name] = {
            "record_share": share,
            "convention_minus_record": diff,
            "Tr_s": inverse_gamma(m)["Tr"],
        }
    return out


def heating(duration: float) -> dict:
    print(
        f"\n3. heating 20 -> 95 degC over {duration:g} s, Imc112M04 at half the synchronous speed"
    )
    out = {}
    for torque in (0.5, 1.0):
        s = heating_scenario(duration_s=duration, torque=torque).summary()
        out[str(torque)] = s
        print(
            f"   torque {torque:.1f} x rated: max |Rr error| {100 * s['Rr_error_max']:.2f} %;"
            f" torque error at 95 degC: tracked {100 * s['torque_error_tracked_end']:+.2f} %,"
            f" cold Rr {100 * s['torque_error_cold_end']:+.2f} %"
            f" (largest over the run {100 * s['torque_error_tracked_max']:.2f} % / {100 * s['torque_error_cold_max']:.2f} %)"
        )
    return out


def realdata() -> dict:
    print("\n4. recorded no-load currents (Baldor CM3542, 0.75 hp, 230 V, 60 Hz)")
    if not ITSC.is_file():
        print(f"   {ITSC} is absent: skipped")
        return {}
    d = pd.read_csv(ITSC)
    reps = {}
    for rep, g in d.groupby("repetition"):
        s = track_fundamental(
            g["t_s"].to_numpy(), g[["iA", "iB", "iC"]].to_numpy(), f0_Hz=60.0
        ).summary()
        reps[int(rep)] = s
        print(
            "   repetition {}: {:.4f} Hz, rms {:.3f} / {:.3f} / {:.3f} A, shifts {:.2f} / {:.2f} deg, unbalance {:.2f} %".format(
                rep,
                s["frequency_Hz"],
                s["rms_a_A"],
                s["rms_b_A"],
                s["rms_c_A"],
                s["shift_ab_deg"],
                s["shift_bc_deg"],
                100 * s["unbalance"],
            )
        )
    rms = np.mean([[s["rms_a_A"], s["rms_b_A"], s["rms_c_A"]] for s in reps.values()])
    pred = no_load_current_prediction(0.75 * 745.7, 230.0, 60.0, 1725.0, 2)
    print(f"   recorded no-load current (mean rms): {rms:.3f} A")
    print(
        f"   equivalent circuits from the nameplate (16 records scaled): {pred['I_no_load_A'].min():.3f}-{pred['I_no_load_A'].max():.3f} A"
        f" (median {pred['I_no_load_A'].median():.3f} A); their rated current {pred['I_rated_A'].min():.2f}-{pred['I_rated_A'].max():.2f} A"
    )
    return {
        "repetitions": reps,
        "recorded_rms_A": float(rms),
        "predicted_no_load_A": {
            "min": float(pred["I_no_load_A"].min()),
            "median": float(pred["I_no_load_A"].median()),
            "max": float(pred["I_no_load_A"].max()),
        },
        "predicted_rated_A": {
            "min": float(pred["I_rated_A"].min()),
            "max": float(pred["I_rated_A"].max()),
        },
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--heating-s", type=float, default=20.0)
    args = parser.parse_args()
    out = {
        "accuracy": accuracy(args.seeds),
        "conventions": conventions(),
        "heating": heating(args.heating_s),
        "realdata": realdata(),
    }
    results = Path(__file__).resolve().parent / "results"
    results.mkdir(exist_ok=True)
    (results / "commissioning_study.json").write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
