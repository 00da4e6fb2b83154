"""``rplik reproduce``: the paper's Section 5, its tables and figures, in one command."""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from rplik.cli._types import positive_float, positive_int

__all__ = ["register"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``reproduce`` subcommand."""
    parser = subparsers.add_parser(
        "reproduce",
        help="reproduce the paper's experiment (Tables 3-5, figures, report)",
        description=(
            "Identify the RPP arm's inverse kinematics on a helix with LS, RLS (exhaustive P0 "
            "search) and RLSPSO, with and without noise; write tables, figures and a report."
        ),
    )
    parser.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder")
    parser.add_argument(
        "--force", action="store_true", help="overwrite existing files in --out (default: refuse)"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the noise and the swarm")
    parser.add_argument(
        "--quick", action="store_true", help="a small run (100 Hz, a small swarm) for smoke tests"
    )
    parser.add_argument(
        "--trajectory",
        choices=("shipped", "generated"),
        default=None,
        help="the noise-free helix: the shipped dataset 'helix' (default; paper geometry) or "
        "generated from the helix options below (default with --quick)",
    )
    helix = parser.add_argument_group(
        "helix (the paper gives none of these; they need --trajectory generated)"
    )
    helix.add_argument(
        "--centre",
        type=float,
        nargs=3,
        metavar=("X", "Y", "Z"),
        help="helix axis at the start height, m (default 0 0.7 0.4)",
    )
    helix.add_argument("--radius", type=positive_float, help="m (default 0.2)")
    helix.add_argument("--pitch", type=float, help="rise per turn, m (default 0.1)")
    helix.add_argument("--turns", type=positive_float, help="default 3")
    helix.add_argument("--duration", type=positive_float, help="s (default 20)")
    helix.add_argument("--rate", type=positive_float, help="sample rate, Hz (default 1000)")
    method = parser.add_argument_group("identification")
    method.add_argument("--geometry", choices=("paper", "table2"), default="paper")
    method.add_argument("--regressor", choices=("affine", "cylindrical"), default="affine")
    method.add_argument("--noise-on", choices=("inputs", "outputs", "both"), default="both")
    method.add_argument(
        "--sigma",
        type=positive_float,
        default=0.05,
        help="white-noise standard deviation of the noisy case (default 0.05)",
    )
    method.add_argument(
        "--smoothing",
        type=positive_float,
        default=None,
        metavar="S",
        help="Savitzky-Golay window that differentiates identified trajectories, s (default 0.5)",
    )
    method.add_argument("--pso-preset", choices=("paper", "stable"), default="paper")
    method.add_argument("--particles", type=positive_int, help="override the preset")
    method.add_argument("--iterations", type=positive_int, help="override the preset")
    method.add_argument("--runs", type=positive_int, help="override the preset")
    parser.set_defaults(func=run)


def _config(args: argparse.Namespace):  # type: ignore[no-untyped-def]
    from rplik.exceptions import ParameterError
    from rplik.noise import NoiseSpec
    from rplik.reproduce.experiment import ExperimentConfig
    from rplik.trajectory import HelixSpec

    base = ExperimentConfig.quick() if args.quick else ExperimentConfig()
    helix_changes = {
        name: value
        for name, value in (
            ("centre", tuple(args.centre) if args.centre else None),
            ("radius", args.radius),
            ("pitch", args.pitch),
            ("turns", args.turns),
            ("duration", args.duration),
            ("rate_hz", args.rate),
        )
        if value is not None
    }
    trajectory = args.trajectory or (
        "generated" if helix_changes or args.geometry != "paper" else base.trajectory
    )
    if trajectory == "shipped" and (helix_changes or args.geometry != "paper"):
        raise ParameterError(
            "--trajectory shipped reads the shipped paper-geometry helix; the helix options "
            "and --geometry table2 need --trajectory generated."
        )
    spec = HelixSpec(**{**base.helix.__dict__, **helix_changes})
    cases = tuple(
        (
            label,
            NoiseSpec(
                noise.kind,
                sigma=args.sigma,
                snr_db=noise.snr_db,
                outlier_fraction=noise.outlier_fraction,
                outlier_scale=noise.outlier_scale,
            ),
        )
        for label, noise in base.cases
    )
    overrides = {
        "pso_particles": args.particles,
        "pso_iterations": args.iterations,
        "pso_runs": args.runs,
    }
    return ExperimentConfig(
        trajectory=trajectory,
        helix=spec,
        geometry=args.geometry,
        regressor=args.regressor,
        cases=cases,
        noise_on=args.noise_on,
        p0_grid=base.p0_grid,
        pso_preset=args.pso_preset,
        savgol_window=args.smoothing if args.smoothing is not None else base.savgol_window,
        seed=args.seed,
        **{k: (v if v is not None else getattr(base, k)) for k, v in overrides.items()},
    )


def run(args: argparse.Namespace) -> int:
    """Run the reproduction and print Tables 3 and 4."""
    from tqdm import tqdm

    from rplik._atomic import check_output_dir
    from rplik.reproduce.experiment import run_experiment
    from rplik.reproduce.figures import write_figures
    from rplik.reproduce.report import TABLE_COLUMNS, write_report, write_tables

    config = _config(args)
    outputs = ("report.md", "table3.csv", "table4.csv", "table5.csv", "figures")
    check_output_dir(args.out, outputs, overwrite=args.force, flag="--force")  # before the run
    bars: dict[str, tqdm] = {}

    def progress(stage: str, done: int, total: int) -> None:
        bar = bars.get(stage)
        if bar is None:
            bar = bars[stage] = tqdm(
                total=total, desc=stage, unit="iter", file=sys.stderr, leave=False
            )
        bar.update(done - bar.n)
        if done >= total:
            bar.close()

    result = run_experiment(config, progress=progress)
    for bar in bars.values():
        bar.close()
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    write_tables(result, out, overwrite=args.force)
    write_figures(result, out / "figures", overwrite=args.force)
    command = "rplik reproduce " + " ".join(shlex.quote(a) for a in sys.argv[2:])
    write_report(result, out, command.strip(), overwrite=args.force)
    for label, title in (("noise-free", "Table 3 (noise-free)"), ("noisy", "Table 4 (noisy)")):
        print(f"\n{title}")
        print("  ".join(f"{c:>10}" for c in TABLE_COLUMNS))
        for row in result.table(label):
            print(
                "  ".join(
                    f"{row[c]:>10.4f}" if c != "method" else f"{row[c]:>10}" for c in TABLE_COLUMNS
                )
            )
    print(f"\nWrote tables, figures and report.md to {out} in {result.wall_s:.1f} s.")
    return 0
