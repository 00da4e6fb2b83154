"""``rplik reproduce``: the paper's Section 5, its tables and figures, in one command."""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from pathlib import Path

from rplik.cli._types import HelpFormatter, positive_float, positive_int

__all__ = ["register"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``reproduce`` subcommand."""
    parser = subparsers.add_parser(
        "reproduce",
        help="reproduce the paper's experiment (Tables 3-5, figures, report)",
        description=(
            "Identify the RPP arm's inverse kinematics on a helix with LS, RLS (exhaustive P0 "
            "search) and RLSPSO, with and without noise; write tables, figures and a report. "
            "Prints the wall time of the whole command and of each phase."
        ),
        formatter_class=HelpFormatter,
    )
    parser.add_argument(
        "--out", type=Path, default=Path("results"), metavar="DIR", help="output folder"
    )
    parser.add_argument(
        "--force", action="store_true", help="overwrite existing files in --out (default: refuse)"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the noise and the swarm")
    parser.add_argument(
        "--quick",
        action="store_true",
        help="a small run (generated 100 Hz helix, 12 particles x 4 iterations x 2 runs, "
        "every 7th P0 of the grid) for smoke tests",
    )
    parser.add_argument(
        "--rlspso-study",
        action="store_true",
        help="also run the RLSPSO seed study (where a tuned P0 beats RLS and where it cannot: "
        "8 seeds, lam 0.9 and 1, records of 50, 200 and 2,001 samples; about 100 swarms) and "
        "add its section to report.md",
    )
    parser.add_argument(
        "--jobs",
        type=positive_int,
        default=None,
        metavar="N",
        help="processes that draw the figures beside the experiment "
        "(default: the CPUs this process may use)",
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
    method.add_argument(
        "--geometry",
        choices=("paper", "table2"),
        default="paper",
        help="kinematic geometry: the paper's Eq. 4-5 or its Table 2",
    )
    method.add_argument(
        "--regressor",
        choices=("affine", "cylindrical"),
        default="affine",
        help="regressor row: [Px, Py, Pz, 1] or the physically informed [theta1(p), Pz, r(p), 1]",
    )
    method.add_argument(
        "--noise-on",
        choices=("inputs", "outputs", "both"),
        default="both",
        help="what the noise corrupts: tip positions, joint values or both",
    )
    method.add_argument(
        "--sigma",
        type=positive_float,
        default=0.05,
        help="white-noise standard deviation of the noisy case, m and rad",
    )
    method.add_argument(
        "--smoothing",
        type=positive_float,
        default=None,
        metavar="S",
        help="Savitzky-Golay window that differentiates identified trajectories, s (default 0.5)",
    )
    method.add_argument(
        "--pso-preset",
        choices=("paper", "stable"),
        default="paper",
        help="PSO settings: the paper's (60 particles, c1 3.1, c2 3.9, w 1, 10 iterations, "
        "10 runs) or the stable constriction coefficients (rplik.filters.PSO_PRESETS)",
    )
    method.add_argument("--particles", type=positive_int, help="swarm size (default: the preset's)")
    method.add_argument(
        "--iterations", type=positive_int, help="iterations per run (default: the preset's)"
    )
    method.add_argument(
        "--runs", type=positive_int, help="independent swarm runs (default: the preset's)"
    )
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
    """Run the reproduction, print Tables 3 and 4 and the wall time by phase."""
    from tqdm import tqdm

    from rplik._atomic import atomic_write, check_output_dir, output_set
    from rplik.cli._progress import working
    from rplik.reproduce.experiment import run_experiment
    from rplik.reproduce.figures import figure_specs
    from rplik.reproduce.parallel import FigureWriter, available_cpus
    from rplik.reproduce.report import TABLE_COLUMNS, format_timing, write_report, write_tables
    from rplik.reproduce.timing import Phases, interpreter_start

    entered = time.time()
    started, start_source = interpreter_start()
    config = _config(args)
    out: Path = args.out
    outputs = ("report.md", "table3.csv", "table4.csv", "table5.csv", "timing.json", "figures")
    check_output_dir(out, outputs, overwrite=args.force, flag="--force")  # before the run
    # every output waits and appears at the end, together; one writer of the folder at a time
    with output_set(out):
        figures = out / "figures"
        figures.mkdir(parents=True, exist_ok=True)
        bars: dict[str, tqdm] = {}

        def progress(stage: str, done: int, total: int) -> None:
            bar = bars.get(stage)
            if bar is None:  # disable=None: a bar on a terminal, nothing in a file or a pipe
                bar = bars[stage] = tqdm(
                    total=total, desc=stage, unit="iter", file=sys.stderr, leave=False, disable=None
                )
            bar.update(done - bar.n)
            if done >= total:
                bar.close()

        def draw(result, label: str) -> None:  # type: ignore[no-untyped-def]
            writer.submit(figure_specs(result, figures, [label], helix=len(result.cases) == 1))

        jobs = args.jobs or available_cpus()
        with FigureWriter(jobs, overwrite=args.force) as writer:
            result = run_experiment(config, progress=progress, on_case=draw)
            for bar in bars.values():
                bar.close()
            waited = time.perf_counter()
            with working("drawing the last figures"):
                writer.close()
        phases = Phases()
        phases.add("start-up (interpreter, imports, options)", entered - started)
        for name, seconds in result.phases.items():
            phases.add(name, seconds)
        # what run_experiment timed includes nothing of the drawing done inside on_case
        # Figures: drawn here between cases (one process) and waited for after the experiment.
        phases.add("figures", writer.inline_s + time.perf_counter() - waited)
        command = "rplik reproduce " + " ".join(shlex.quote(a) for a in sys.argv[2:])
        study = None
        if args.rlspso_study:
            from rplik.reproduce.rlspso_study import rlspso_study, study_section, summarize_study

            with phases("RLSPSO seed study"), working("running the RLSPSO seed study"):
                study = study_section(summarize_study(rlspso_study()), command.strip())
        with phases("tables and report"):
            write_tables(result, out, overwrite=args.force)
            timing = {
                "total_s": time.time() - started,
                "phases_s": phases.seconds,
                "figure_drawing_s": writer.draw_s,
                "figure_workers": writer.workers,
                "start_up_from": start_source,
            }
            write_report(result, out, command.strip(), timing, overwrite=args.force, study=study)
        for label, title in (("noise-free", "Table 3 (noise-free)"), ("noisy", "Table 4 (noisy)")):
            if label not in result.cases:
                continue
            print(f"\n{title}")
            print("  ".join(f"{c:>10}" for c in TABLE_COLUMNS))
            for row in result.table(label):
                print(
                    "  ".join(
                        f"{row[c]:>10.4f}" if c != "method" else f"{row[c]:>10}"
                        for c in TABLE_COLUMNS
                    )
                )
        total = time.time() - started
        timing["total_s"] = total
        atomic_write(out / "timing.json", json.dumps(timing, indent=2) + "\n", overwrite=args.force)
    print(f"\nWrote tables, figures and report.md to {out} in {total:.1f} s (wall, whole command):")
    print(format_timing(timing))
    return 0
