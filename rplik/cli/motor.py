"""``rplik motor``: commission an induction motor: ``test`` simulates the tests, ``identify``
turns their logs into the motor's parameters."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from rplik.cli._types import HelpFormatter, positive_float

__all__ = ["register"]

TEST_FILES = tuple(
    f"{name}.csv"
    for name in ("dc_injection", "standstill_ac", "no_load", "speed_steps", "coast_down")
)
TRUTH_FILE = "simulated_motor.json"
IDENTIFY_FILES = ("motor.json", "parameters.csv")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``motor`` subcommand and its ``test`` and ``identify`` actions."""
    parser = subparsers.add_parser(
        "motor",
        help="commission an induction motor: simulate its tests, identify its parameters",
        description=(
            "Commission a three-phase induction motor as a drive does: 'test' runs the five "
            "commissioning tests (DC injection, standstill AC, no load, constant-speed steps, "
            "coast-down) on rplik's dq machine and writes their logs; 'identify' reads such "
            "logs and writes the motor's parameters (Rs, Rr, Lls, Llr, Lm, J, B) with their "
            "standard deviations. Each ACTION's options and their defaults: rplik motor ACTION "
            "--help."
        ),
        formatter_class=HelpFormatter,
    )
    actions = parser.add_subparsers(
        dest="action",
        required=True,
        metavar="ACTION",
        help="'test' (simulate the tests, write the logs) or 'identify' (logs to parameters)",
    )
    test = actions.add_parser(
        "test",
        help="simulate the commissioning tests of a shipped motor and write their logs",
        description=(
            "Run the commissioning tests on the dq model of a shipped motor (rplik.drives."
            "list_motors(); a record without friction gets the stated B of rplik.commissioning."
            "stated_friction) and write one encoder log per test, with the drive's sensor "
            f"noise and quantisation, into DIR ({', '.join(TEST_FILES)}), and the simulated "
            f"motor's parameters as {TRUTH_FILE} for comparison."
        ),
        formatter_class=HelpFormatter,
    )
    test.add_argument("--motor", required=True, help="motor parameter set, e.g. Imc112M04")
    test.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder")
    test.add_argument(
        "--temperature",
        type=float,
        default=None,
        metavar="DEGC",
        help="winding temperature (records with temperature data; default: as stored)",
    )
    test.add_argument(
        "--seed", type=int, default=None, help="seed of the sensor noise (default: fresh entropy)"
    )
    test.add_argument(
        "--sample-rate",
        type=positive_float,
        default=5000.0,
        metavar="HZ",
        help="log sample rate, Hz",
    )
    test.add_argument("--force", action="store_true", help="overwrite existing logs")
    test.set_defaults(func=run_test)

    ident = actions.add_parser(
        "identify",
        help="identify a motor's parameters from its commissioning logs",
        description=(
            "Read the commissioning logs in DIR (one CSV per test, as 'rplik motor test' writes "
            "them), identify Rs, Rr, Lls, Llr, Lm, J and B with their standard deviations, and "
            f"write {' and '.join(IDENTIFY_FILES)} into --out. The tests cannot split the "
            "leakage between stator and rotor: --design states the split (IEEE Std 112)."
        ),
        formatter_class=HelpFormatter,
    )
    ident.add_argument("logs", type=Path, metavar="DIR", help="folder of commissioning logs")
    ident.add_argument("--out", type=Path, required=True, metavar="DIR2", help="output folder")
    ident.add_argument(
        "--design",
        choices=("A", "B", "C", "D", "wound"),
        default="A",
        help="NEMA design class whose IEEE 112 leakage split is applied (A: half and half)",
    )
    ident.add_argument(
        "--stator-share",
        type=float,
        default=None,
        metavar="SHARE",
        help="stator share Lls/(Lls+Llr) of the leakage (default: the --design split)",
    )
    ident.add_argument(
        "--max-relative-std",
        type=positive_float,
        default=0.05,
        help="refuse a parameter whose relative standard deviation exceeds this",
    )
    ident.add_argument("--force", action="store_true", help="overwrite existing outputs")
    ident.set_defaults(func=run_identify)


def run_test(args: argparse.Namespace) -> int:
    """Simulate the tests, write the logs and the simulated motor."""
    from rplik._atomic import atomic_write, check_output_dir, output_set
    from rplik.commissioning import DriveSensors, motor_under_test, run_sequence
    from rplik.commissioning.identify import MOTOR_JSON_FORMAT, PARAMETER_NAMES
    from rplik.commissioning.nameplate import nameplate_of
    from rplik.datasets import save_encoder_log

    check_output_dir(args.out, (*TEST_FILES, TRUTH_FILE), overwrite=args.force, flag="--force")
    params = motor_under_test(args.motor, temperature_C=args.temperature)
    sensors = DriveSensors(sample_rate_Hz=args.sample_rate)
    logs = run_sequence(params, sensors=sensors, seed=args.seed)
    print(f"{params.name}: {len(logs)} tests at {sensors.sample_rate_Hz:g} Hz")
    for name, df in logs.items():
        print(f"  {name:14s} {df.index[-1]:7.3f} s  {len(df):7d} samples")
    truth = {
        "format": MOTOR_JSON_FORMAT,
        "name": params.name,
        "parameters": {key: getattr(params, f) for key, f in PARAMETER_NAMES.items()},
        "nameplate": nameplate_of(params).to_dict(),
        "source": f"simulated: {params.source}",
        "temperature_C": params.resistance_temperature_C,
    }
    text = json.dumps(truth, indent=2) + "\n"
    with output_set(args.out):  # all of them or none; one writer at a time
        for name, df in logs.items():
            save_encoder_log(df, args.out / f"{name}.csv", overwrite=args.force)
        atomic_write(args.out / TRUTH_FILE, text, overwrite=args.force)
    print(f"Wrote {', '.join(TEST_FILES)} and {TRUTH_FILE} to {args.out}")
    return 0


def _truth_row(folder: Path, result: Any) -> dict[str, float] | None:
    """The simulated motor of ``folder`` (if any) under the result's leakage convention."""
    from rplik.commissioning import read_motor_json, truth_under_convention

    path = folder / TRUTH_FILE
    if not path.is_file():
        return None
    return truth_under_convention(read_motor_json(path), result.convention["stator_share"])


def run_identify(args: argparse.Namespace) -> int:
    """Identify, print the table, write motor.json and parameters.csv."""
    from rplik._atomic import check_output_dir, output_set
    from rplik.commissioning import identify_motor

    check_output_dir(args.out, IDENTIFY_FILES, overwrite=args.force, flag="--force")
    convention: str | float = args.design if args.stator_share is None else args.stator_share
    result = identify_motor(
        args.logs, convention=convention, max_relative_std=args.max_relative_std
    )
    table = result.table()
    truth = _truth_row(args.logs, result)
    print(f"{result.nameplate.name}: leakage split {result.convention['source']}")
    head = f"{'parameter':10s} {'value':>13s} {'std':>11s} {'rel std':>9s}"
    if truth is not None:
        head += f" {'simulated':>13s} {'error':>9s}"
    print(head + "  tests")
    for key, row in table.iterrows():
        line = f"{key:10s} {row['value']:13.6g} {row['std']:11.3g} {row['relative_std']:9.2e}"
        if truth is not None:
            line += f" {truth[key]:13.6g} {row['value'] / truth[key] - 1.0:+9.2e}"
        print(line + "  " + row["tests"])
    if truth is not None:
        print(f"(simulated: {TRUTH_FILE}, its leakage split by the same convention)")
    with output_set(args.out):  # checked before the work; all of them or none, one writer
        files = result.write(args.out, overwrite=args.force)
    print(f"\nWrote {', '.join(f.name for f in files)} to {args.out}")
    return 0
