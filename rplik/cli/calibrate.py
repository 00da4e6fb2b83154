"""``rplik calibrate``: geometric calibration of a serial robot from measured poses or points."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from rplik._atomic import atomic_open, atomic_write, check_output_dir, output_set
from rplik.cli._types import HelpFormatter, nonneg_float, positive_float, positive_int

__all__ = ["register"]

OUT_FILES = ("parameters.csv", "calibration.json", "residuals.png", "calibrated.urdf")
COLUMN_MAPS = ("ur10-figaroh", "tiago-mocap-figaroh")
METHODS = ("lm", "ls", "rls", "rlspso", "rls-sqrt")
LOSSES = ("linear", "huber", "soft_l1", "cauchy")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``calibrate`` subcommand."""
    parser = subparsers.add_parser(
        "calibrate",
        help="calibrate a robot's kinematics (joint offsets, geometry, base/tool frames, markers)",
        description=(
            "Estimate the identifiable kinematic errors of a serial robot (joint offsets, joint "
            "origins or DH parameters, the base and tool frames, marker points, planes) from a "
            "file of joint values with measured tool poses, marker positions or planar "
            "contacts. Prints the parameters with standard deviations, the parameters that "
            "cannot be identified and why, the poses the robust loss flags, and the errors "
            "before (nominal joints, frames fitted) and after; with --folds, the k-fold "
            "cross-validated held-out errors. With --out writes parameters.csv, "
            "calibration.json, residuals.png and calibrated.urdf."
        ),
        formatter_class=HelpFormatter,
    )
    parser.add_argument("measurements", type=Path, metavar="MEAS.csv", help="measurement file")
    parser.add_argument(
        "--model",
        required=True,
        help="urdf:FILE[?lock=J1,J2] (a URDF or an example-robot-data name: urdf:ur10) or "
        "dh:FILE.yaml",
    )
    parser.add_argument(
        "--measure",
        choices=("pose", "position", "plane"),
        help="use only this kind of measurement (default: everything the file holds)",
    )
    parser.add_argument(
        "--column-map",
        choices=COLUMN_MAPS,
        help="read a known foreign layout (default: rplik's columns <joint>_rad, p1x_m, ...)",
    )
    parser.add_argument(
        "--unknowns",
        help="comma-separated: joints, offsets, geometry, base, tool, markers, planes, glob "
        "patterns ('*.offset') or parameter names (default: joints and the frames the data "
        "need)",
    )
    parser.add_argument(
        "--convention",
        choices=("auto", "origin", "dh"),
        default="auto",
        help="joint parametrisation: URDF origins (xyz + rotations) and offsets, or the DH table",
    )
    parser.add_argument("--method", choices=METHODS, default="lm", help="solver")
    parser.add_argument("--loss", choices=LOSSES, default="linear", help="robust loss of poses")
    parser.add_argument(
        "--loss-scale",
        type=positive_float,
        default=3.0,
        help="where the robust loss bends, in medians of the poses' RMS residuals",
    )
    parser.add_argument(
        "--sigma-position", type=positive_float, default=1.0, help="position noise, mm"
    )
    parser.add_argument(
        "--sigma-orientation", type=positive_float, default=1.0, help="orientation noise, mrad"
    )
    parser.add_argument("--sigma-plane", type=positive_float, default=1.0, help="plane noise, mm")
    parser.add_argument(
        "--folds",
        type=int,
        default=5,
        help="k-fold cross-validation of the held-out errors (0: none)",
    )
    parser.add_argument(
        "--fold-seeds",
        type=int,
        nargs="+",
        default=[0],
        metavar="SEED",
        help="seeds of the fold shuffles (one split each)",
    )
    parser.add_argument(
        "--tolerance",
        type=nonneg_float,
        default=1e-8,
        help="identifiability threshold on |R_kk| of the unit-scaled Jacobian columns",
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the structural analysis")
    parser.add_argument(
        "--random-poses",
        type=positive_int,
        default=100,
        help="random configurations of the structural identifiability analysis",
    )
    parser.add_argument("--out", type=Path, metavar="DIR", help="output folder (default: none)")
    parser.add_argument(
        "--force", action="store_true", help="overwrite existing files in --out (default: refuse)"
    )
    parser.set_defaults(func=run)


def _errors_mm_deg(res: Any, meas: Any) -> dict[str, Any]:
    from rplik.calibration.validation import error_summary

    p, o = res.errors(meas)
    out: dict[str, Any] = {}
    if p is not None:
        out["position_error_mm"] = error_summary(p, 1e3)
    if o is not None:
        out["orientation_error_deg"] = error_summary(o, 180 / 3.141592653589793)
    return out


def _print_parameters(res: Any) -> None:
    rows = [r for r in res.table() if r["status"] == "estimated"]
    width = max(len(r["name"]) for r in rows)
    print(f"\n{'parameter':<{width}}  {'error':>12}  {'std':>10}  unit")
    for r in rows:
        scale, unit = (1e3, "mm") if r["unit"] == "m" else (1e3, "mrad")
        print(
            f"{r['name']:<{width}}  {scale * r['error']:>12.4f}  {scale * r['std']:>10.4f}  {unit}"
        )
    dropped = res.identifiability.dropped
    if dropped:
        print(
            f"\nnot identifiable ({len(dropped)}; tolerance |R_kk| > "
            f"{res.identifiability.tolerance:g}):"
        )
        for name, why in dropped.items():
            print(f"  {name}: {why}")


def _figure(
    fit: dict[str, Any], cv: Any, meas: Any, outliers: tuple[int, ...], path: Path, overwrite: bool
) -> None:
    import numpy as np
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    kinds = [k for k in ("position", "orientation") if fit["after"][k] is not None]
    cols = [("fit on every pose", fit)]
    if cv is not None:
        held = {
            "before": {
                "position": np.nanmean(cv.position["before"], axis=(0, 2)),
                "orientation": None
                if cv.orientation is None
                else np.mean(cv.orientation["before"], axis=0),
            },
            "after": {
                "position": np.nanmean(cv.position["after"], axis=(0, 2)),
                "orientation": None
                if cv.orientation is None
                else np.mean(cv.orientation["after"], axis=0),
            },
        }
        cols.append((f"held out ({cv.folds}-fold, {len(cv.seeds)} seed(s))", held))
    fig = Figure(figsize=(6 * len(cols), 2.6 * len(kinds) + 0.6), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(kinds), len(cols), squeeze=False, sharex=True)
    x = np.arange(meas.n_poses)
    for c, (title, data) in enumerate(cols):
        for r, kind in enumerate(kinds):
            ax = axes[r, c]
            scale, unit = (1e3, "mm") if kind == "position" else (180 / np.pi, "deg")
            for shift, when, color in ((-0.2, "before", "0.6"), (0.2, "after", "C1")):
                v = np.asarray(data[when][kind], dtype=float)
                if v.ndim == 2:
                    v = np.nanmean(v, axis=1)
                ax.bar(x + shift, scale * v, width=0.4, color=color, label=when)
            for k, row in enumerate(meas.rows):
                if int(row) in outliers:
                    ax.axvline(k, color="C3", lw=0.8, ls=":")
            ax.set_ylabel(f"{kind} error [{unit}]", fontsize=9)
            ax.set_title(title, fontsize=9)
        axes[-1, c].set_xlabel("pose (dotted: flagged by the robust loss)")
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="outside upper center", ncol=2)
    atomic_write(path, lambda fh: fig.savefig(fh, format="png", dpi=110), overwrite=overwrite)


def run(args: argparse.Namespace) -> int:
    """Calibrate, print, cross-validate, write the files."""
    import numpy as np

    from rplik.calibration.export import write_calibrated_urdf
    from rplik.calibration.io import load_measurements
    from rplik.calibration.maps import COLUMN_MAPS as MAPS
    from rplik.calibration.solve import calibrate
    from rplik.calibration.unknowns import default_unknowns, frame_unknowns
    from rplik.calibration.validation import cross_validate
    from rplik.cli._hints import load_model
    from rplik.exceptions import ParameterError

    if args.folds == 1 or args.folds < 0:
        raise ParameterError(f"--folds must be 0 (none) or at least 2. Got {args.folds}.")
    if args.out:
        check_output_dir(args.out, OUT_FILES, overwrite=args.force, flag="--force")
    # geometric calibration never uses the nominal inertials: an impossible one only warns
    robot = load_model(args.model, inertia="warn")
    cmap = MAPS[args.column_map] if args.column_map else None
    meas = load_measurements(args.measurements, robot, columns=cmap, measure=args.measure)
    unknowns = (
        tuple(u.strip() for u in args.unknowns.split(",") if u.strip())
        if args.unknowns
        else default_unknowns(meas)
    )
    options: dict[str, Any] = {
        "method": args.method,
        "loss": args.loss,
        "loss_scale": args.loss_scale,
        "convention": args.convention,
        "tolerance": args.tolerance,
        "n_random": args.random_poses,
        "seed": args.seed,
        "sigma": {
            "position": 1e-3 * args.sigma_position,
            "orientation": 1e-3 * args.sigma_orientation,
            "plane": 1e-3 * args.sigma_plane,
        },
    }
    if cmap is not None:
        for col, what in cmap.describe().items():
            if what.startswith("ignored"):
                print(f"column {col}: {what}")
    print(
        f"model {args.model}: {robot.n_joints} joints; {meas.n_poses} poses of "
        f"{', '.join(meas.kinds)} from {args.measurements}"
    )
    res = calibrate(robot, meas, unknowns=unknowns, **options)
    before_words = frame_unknowns(unknowns)
    before = calibrate(robot, meas, unknowns=before_words, **options) if before_words else None
    print(
        f"{len(res.identifiability.kept)} identifiable parameters of {len(unknowns)} unknown "
        f"group(s) {', '.join(unknowns)} ({res.model.convention} convention)"
    )
    _print_parameters(res)
    if res.outliers:
        print(
            f"\nposes flagged by the {args.loss} loss (rows of {args.measurements}): "
            f"{', '.join(map(str, res.outliers))}"
        )
    after = _errors_mm_deg(res, meas)
    prior = _errors_mm_deg(before, meas) if before is not None else {}
    fit = {key: {"before": prior.get(key), "after": entry} for key, entry in after.items()}
    print("\nerrors on every pose (fit):")
    for key, entry in fit.items():
        b = entry["before"]
        text = f"before mean {b['mean']:.4g}, rms {b['rms']:.4g}; " if b else ""
        a = entry["after"]
        print(f"  {key}: {text}after mean {a['mean']:.4g}, rms {a['rms']:.4g}")
    cv = None
    summary = None
    if args.folds:
        cv = cross_validate(
            robot, meas, folds=args.folds, seeds=args.fold_seeds, unknowns=unknowns, **options
        )
        summary = cv.summary()
        print(f"\nheld out ({args.folds}-fold, seeds {', '.join(map(str, args.fold_seeds))}):")
        for key in ("position_error_mm", "orientation_error_deg"):
            if key in summary:
                b, a = summary[key]["before"], summary[key]["after"]
                print(
                    f"  {key}: before mean {b['mean']:.4g}, rms {b['rms']:.4g}; "
                    f"after mean {a['mean']:.4g}, rms {a['rms']:.4g}"
                )
        if cv.flagged:
            print(f"  flagged in the folds' fits (rows): {', '.join(map(str, cv.flagged))}")
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        doc: dict[str, Any] = {
            "model": args.model,
            "measurements": str(args.measurements),
            "column_map": args.column_map,
            "measure": list(meas.kinds),
            "n_poses": meas.n_poses,
            "unknowns": list(unknowns),
            **res.to_dict(),
            "fit": fit,
        }
        if summary is not None and cv is not None:
            summary["splits"] = [
                [[int(meas.rows[i]) for i in part] for part in parts] for parts in cv.splits
            ]
            summary["flagged_rows"] = list(cv.flagged)
            summary["poses"] = cv.pose_table()
            doc["cross_validation"] = summary
        with output_set(args.out):  # all of them or none; one writer at a time
            atomic_write(
                args.out / "calibration.json",
                json.dumps(_clean(doc), indent=2, allow_nan=False) + "\n",
                overwrite=args.force,
            )
            with atomic_open(
                args.out / "parameters.csv", "w", overwrite=args.force, newline=""
            ) as fh:
                import csv

                writer = csv.writer(fh)
                writer.writerow(
                    ["name", "group", "unit", "nominal", "error", "value", "std", "status"]
                )
                for r in res.table():
                    writer.writerow(
                        [r[k] for k in ("name", "group", "unit")]
                        + [repr(float(r[k])) for k in ("nominal", "error", "value", "std")]
                        + [r["status"]]
                    )
            curves = {"after": {"position": None, "orientation": None}}
            for when, fitted in (("after", res), ("before", before)):
                if fitted is None:
                    continue
                p, o = fitted.errors(meas)
                curves[when] = {"position": p, "orientation": o}
            if "before" not in curves:
                curves["before"] = {k: np.full(meas.n_poses, np.nan) for k in curves["after"]}
            _figure(curves, cv, meas, res.outliers, args.out / "residuals.png", args.force)
            write_calibrated_urdf(res, args.out / "calibrated.urdf", overwrite=args.force)
        print(f"\nWrote {', '.join(OUT_FILES)} to {args.out}")
    return 0


def _clean(value: Any) -> Any:
    """``value`` with numpy scalars and arrays made plain, NaN and infinity made null."""
    import math

    import numpy as np

    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if isinstance(value, np.ndarray):
        return _clean(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
