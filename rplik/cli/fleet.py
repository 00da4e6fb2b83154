"""``rplik identify`` on a fleet: a glob, a folder, or ``--workers`` / ``--scheduler``.

``rplik identify`` hands over here when a LOG argument is a folder or a glob pattern, or when
``--workers`` or ``--scheduler`` is given (several plain files without them keep their
meaning: one log joined column-wise). Writes ``fleet.parquet``, ``summary.csv``,
``outliers.csv`` and ``parameters.png`` with ``--out``.
"""

from __future__ import annotations

import argparse
from contextlib import ExitStack
from pathlib import Path
from typing import Any

from rplik._atomic import atomic_write, output_set
from rplik.exceptions import ParameterError

__all__ = ["add_arguments", "run", "wanted"]

#: Files written into ``--out``.
OUTPUTS = ("fleet.parquet", "summary.csv", "outliers.csv", "parameters.png")
#: The finished rows of a run in progress, in --out (removed when the run ends).
CHECKPOINT = ".rplik-fleet-progress.jsonl"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the fleet options to the ``identify`` parser."""
    group = parser.add_argument_group(
        "fleet (LOG is a glob such as 'logs/*.csv' or a folder: one row per log)"
    )
    group.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="identify the logs on a local Dask cluster of N worker processes "
        "(needs rplik[fleet]; default: serially, in this process)",
    )
    group.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="identify the logs on a running Dask scheduler, e.g. tcp://10.0.0.5:8786; Dask's "
        "protocol unpickles what the scheduler sends, so connect only to a scheduler you "
        "trust (default: none)",
    )
    group.add_argument(
        "--resume",
        action="store_true",
        help="continue an interrupted run into the same --out: its finished rows are kept "
        f"(in --out's {CHECKPOINT}) and only the other logs are identified (default: refuse "
        "to start while that file exists; --force starts over)",
    )


def wanted(args: argparse.Namespace) -> bool:
    """Whether the arguments describe a fleet run."""
    from rplik.fleet.inputs import is_pattern

    if getattr(args, "workers", None) is not None or getattr(args, "scheduler", None):
        return True
    return any(is_pattern(p) or Path(p).is_dir() for p in args.log)


def _options(args: argparse.Namespace) -> dict[str, Any]:
    opts: dict[str, Any] = {
        "velocity_threshold": args.velocity_threshold,
        "lam": args.lam,
        "P0": args.P0,
        "seed": args.seed,
    }
    if args.cutoff is not None:
        opts["cutoff_hz"] = args.cutoff
    if args.model == "rpp":
        opts.update(offsets=not args.no_offsets, weighting=args.weighting)
    elif args.model.startswith(("urdf:", "dh:")):  # a whole robot (rplik.identification.robot)
        opts.update(weighting=args.weighting)
        if getattr(args, "decimate", None):
            opts["decimate"] = args.decimate
    else:
        opts.update(joint=args.joint, gravity=args.gravity, offset=not args.no_offsets)
    return opts


def _check(args: argparse.Namespace) -> None:
    if args.target != "dynamics":
        raise ParameterError("rplik identify: a fleet run identifies dynamics only (--target).")
    if args.validate:
        raise ParameterError(
            "rplik identify: --validate names one validation log; a fleet run has none "
            "(use rplik.fleet.identify_many(validate=...) from Python)."
        )
    if args.workers is not None and args.scheduler:
        raise ParameterError("rplik identify: give --workers or --scheduler, not both.")
    if args.workers is not None and args.workers < 1:
        raise ParameterError(f"rplik identify: --workers must be >= 1. Got {args.workers}.")
    if getattr(args, "resume", False) and args.out is None:
        raise ParameterError("rplik identify: --resume continues a run into its --out; give it.")
    if args.out is not None:  # before any work: existing outputs are refused without --force
        from rplik._atomic import check_output_dir

        check_output_dir(
            args.out, OUTPUTS, overwrite=bool(getattr(args, "force", False)), flag="--force"
        )


def _client(args: argparse.Namespace, stack: ExitStack) -> Any:
    if args.workers is None and not args.scheduler:
        return None
    from rplik.fleet.runner import import_distributed

    distributed = import_distributed()
    if args.scheduler:
        return stack.enter_context(distributed.Client(args.scheduler))
    from rplik.fleet.runner import local_cluster

    cluster = stack.enter_context(local_cluster(args.workers))
    return stack.enter_context(distributed.Client(cluster))


def figure(table: Any, outliers: Any, path: Path, *, overwrite: bool = False) -> Path:
    """Each parameter across the logs (± one standard deviation), outliers in red, as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from rplik.fleet.outliers import parameter_columns

    ok = table[table["status"] == "ok"]
    names = parameter_columns(table)
    ncol = min(4, max(1, len(names)))
    nrow = max(1, -(-len(names) // ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.6 * ncol, 2.4 * nrow), squeeze=False)
    for ax, name in zip(axes.flat, names, strict=False):
        x = ok["index"].to_numpy()
        y = ok[name].to_numpy(dtype=float)
        err = ok[f"{name}_std"].to_numpy(dtype=float) if f"{name}_std" in ok else None
        ax.errorbar(x, y, yerr=err, fmt=".", ms=3, lw=0.6, color="C0")
        ax.axhline(np.nanmedian(y), color="0.5", lw=0.8)
        bad = outliers[outliers["parameter"] == name]
        if len(bad):
            ax.plot(bad["index"], bad["value"], "o", mfc="none", color="C3", ms=7)
        ax.set_title(name, fontsize=9)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(names) :]:
        ax.set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel("log index", fontsize=8)
    fig.suptitle("parameters across the fleet (red: outliers, grey: median)", fontsize=10)
    fig.tight_layout()
    try:
        return atomic_write(
            path, lambda fh: fig.savefig(fh, format="png", dpi=110), overwrite=overwrite
        )
    finally:
        plt.close(fig)


def run(args: argparse.Namespace, column_maps: dict[str, str]) -> int:
    """Identify every log, print the summary and outliers, write the files.

    ``column_maps``: ``--column-map`` choice -> name in :mod:`rplik.datasets.maps`.
    """
    from rplik.datasets import maps as known
    from rplik.fleet import fleet_outliers, fleet_summary, identify_many

    _check(args)
    cmap = getattr(known, column_maps[args.column_map]) if args.column_map else None
    with ExitStack() as stack:
        client = _client(args, stack)
        force = bool(getattr(args, "force", False))
        table = identify_many(
            [str(p) for p in args.log],
            model=args.model,
            method=args.method,
            client=client,
            column_map=cmap,
            checkpoint=None if args.out is None else args.out / CHECKPOINT,
            resume=bool(getattr(args, "resume", False)),
            overwrite=force,
            **_options(args),
        )
    ok = int((table["status"] == "ok").sum())
    print(f"{len(table)} logs: {ok} identified, {len(table) - ok} failed")
    for _, row in table[table["status"] != "ok"].iterrows():
        print(f"  failed: {row['log']}: {row['error_type']}: {row['error'].splitlines()[0]}")
    summary = fleet_summary(table) if ok else None
    outliers = fleet_outliers(table) if ok else None
    if summary is not None:
        print("\n" + summary[["n", "median", "mad", "min", "max", "n_outliers"]].to_string())
        if len(outliers):
            print("\noutliers (|robust z| > 3.5):")
            print(outliers[["file", "parameter", "value", "median", "z"]].to_string(index=False))
        else:
            print("\nno outliers (|robust z| > 3.5)")
    if args.out:
        from rplik.fleet import write_table

        with output_set(args.out):  # all of them or none; one writer at a time
            force = bool(getattr(args, "force", False))
            written = [write_table(table, args.out / "fleet.parquet", overwrite=force)]
            if summary is not None:
                written.append(
                    atomic_write(args.out / "summary.csv", summary.to_csv(), overwrite=force)
                )
                written.append(
                    atomic_write(
                        args.out / "outliers.csv", outliers.to_csv(index=False), overwrite=force
                    )
                )
                written.append(
                    figure(table, outliers, args.out / "parameters.png", overwrite=force)
                )
        print(f"\nWrote {', '.join(p.name for p in written)} to {args.out}")
    return 0 if ok else 1
