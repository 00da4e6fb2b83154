"""``rplik identify``: dynamic (or inverse-kinematic) parameters of a logged robot."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from rplik._atomic import atomic_open, atomic_write, check_output_dir, output_set
from rplik.cli._hints import column_map_hint, load_model, lock_hint
from rplik.cli._types import HelpFormatter, nonneg_float, positive_float
from rplik.filters.factory import METHODS

__all__ = ["register"]

MODELS = ("rpp", "prismatic-axis", "revolute-axis")
OUT_FILES = {
    "dynamics": ("parameters.csv", "identification.json", "torques.png"),
    "kinematics": ("kinematics.json", "theta.csv"),
}

#: A parameter whose standard deviation exceeds this share of its estimate, in %, is one the
#: log does not identify (its estimate is noise or an arbitrary split of a combination).
UNIDENTIFIED_REL_STD = 100.0
COLUMN_MAPS = {
    "kuka-kr300": "KUKA_KR300_WEIGAND2021",
    "tiago": "TIAGO_FIGAROH",
    "panda": "PANDA_GAZ2019",
}


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``identify`` subcommand."""
    parser = subparsers.add_parser(
        "identify",
        help="identify dynamic parameters (or the inverse kinematics) from an encoder log",
        description=(
            "Identify the RPP arm's base dynamic parameters, friction and offsets, or one joint "
            "axis, from a log with joint positions and efforts (torques/forces, motor torques "
            "or currents with gear ratio and torque constant in the metadata), by LS, RLS or "
            "PSO-tuned RLS. Prints the parameters with standard deviations, the condition "
            "number and the relative effort errors; writes parameters.csv, identification.json "
            "and torques.png with --out. Parameters whose relative standard deviation exceeds "
            f"{UNIDENTIFIED_REL_STD:g} % are reported as not identified by the log."
        ),
        formatter_class=HelpFormatter,
    )
    parser.add_argument(
        "log",
        type=Path,
        nargs="+",
        metavar="LOG.csv",
        help="encoder log (several files are joined column-wise)",
    )
    parser.add_argument(
        "--model",
        type=_model,
        default="rpp",
        help=f"{', '.join(MODELS)} (the RPP arm's 11 base parameters with friction and offsets, "
        "or one axis), urdf:FILE[?lock=J1,J2] or dh:FILE.yaml (any serial robot)",
    )
    parser.add_argument(
        "--method",
        choices=METHODS,
        default="ls",
        help="weighted batch least squares, RLS, RLS with P0 tuned by PSO, or the square-root "
        "RLS (rls-sqrt: P kept positive definite by construction, for long or ill-conditioned "
        "logs)",
    )
    parser.add_argument(
        "--target",
        choices=("dynamics", "kinematics"),
        default="dynamics",
        help="kinematics: the paper's inverse-kinematics identification "
        "(needs px_m, py_m, pz_m and the joint positions)",
    )
    parser.add_argument(
        "--validate",
        type=Path,
        nargs="+",
        metavar="LOG2.csv",
        help="validation log (default: none; the errors are then those of the fit)",
    )
    parser.add_argument(
        "--out", type=Path, metavar="DIR", help="output folder (default: print only)"
    )
    parser.add_argument(
        "--force", action="store_true", help="overwrite existing files in --out (default: refuse)"
    )
    parser.add_argument(
        "--column-map",
        choices=sorted(COLUMN_MAPS),
        help="read a known foreign log format (default: rplik's own column names)",
    )
    axis = parser.add_argument_group("single axis")
    axis.add_argument("--joint", type=int, default=1, help="joint number in the log")
    axis.add_argument(
        "--gravity",
        action="store_true",
        help="vertical prismatic axis / revolute axis in a vertical plane",
    )
    est = parser.add_argument_group("estimation")
    est.add_argument("--no-offsets", action="store_true", help="no constant effort offsets")
    est.add_argument(
        "--velocity-threshold",
        type=nonneg_float,
        default=0.01,
        help="exclude samples with |qd| below this, rad/s or m/s",
    )
    est.add_argument(
        "--cutoff",
        type=positive_float,
        metavar="HZ",
        help="zero-phase low-pass of the motion before differentiation, Hz; the efforts stay "
        "as logged (default: no filter)",
    )
    est.add_argument(
        "--weighting",
        choices=("joint", "none"),
        default="joint",
        help="RPP: per-joint noise weighting (Gautier) or none",
    )
    est.add_argument(
        "--lam", type=positive_float, default=1.0, help="RLS forgetting factor, in (0, 1]"
    )
    est.add_argument(
        "--P0", type=positive_float, default=1e8, help="RLS initial covariance P0 = p I"
    )
    est.add_argument(
        "--regressor",
        choices=("affine", "cylindrical"),
        default="affine",
        help="--target kinematics: regressor rows [Px, Py, Pz, 1] or [theta1(p), Pz, r(p), 1]",
    )
    est.add_argument("--seed", type=int, default=0, help="seed of the swarm")
    est.add_argument(
        "--decimate",
        type=int,
        metavar="N",
        help="urdf:/dh: models: parallel filter and keep 1 sample in N (default 10)",
    )
    from rplik.cli import fleet

    fleet.add_arguments(parser)
    parser.set_defaults(func=run)


def _model(text: str) -> str:
    from rplik.robots.spec import is_robot_spec

    if text in MODELS or is_robot_spec(text):
        return text
    raise argparse.ArgumentTypeError(
        f"invalid choice: {text!r} (choose from {', '.join(MODELS)}, urdf:FILE, dh:FILE.yaml)"
    )


def _robot(df: Any, args: argparse.Namespace) -> int:
    """``--model urdf:/dh:``: whole-robot IDIM-LS (rplik.identification.robot)."""
    import numpy as np

    from rplik.identification.robot import identify_robot, validate_robot

    robot = load_model(args.model)
    log = _robot_log(df, robot, args.model, args.log)
    res = identify_robot(
        robot,
        log,
        method=args.method,
        cutoff_hz=args.cutoff or 10.0,
        decimate=args.decimate or 10,
        weighting=args.weighting,
        velocity_threshold=args.velocity_threshold,
        lam=args.lam,
        P0=args.P0,
        seed=args.seed,
    )
    val, tv = None, None
    if args.validate:
        vlog = _robot_log(_load(args.validate, args.column_map), robot, args.model, args.validate)
        val = validate_robot(res, vlog)
        tv = vlog.t[0] + res.settings["dt_grid_s"] * res.settings["decimate"] * np.arange(
            len(val.tau)
        )
    print(f"model {args.model}: {robot.n_joints} joints, {len(res.names)} base parameters")
    _print_table(res, val)
    if args.out:
        with output_set(args.out):  # all of them or none; one writer at a time
            files = res.write(args.out, val, overwrite=args.force)
            fig = args.out / "torques.png"
            t = log.t[0] + res.settings["dt_grid_s"] * res.settings["decimate"] * np.arange(
                len(res.identification.tau)
            )
            _figure(res, t, val, tv, fig, args.force)
        print(f"\nWrote {', '.join(f.name for f in [*files, fig])} to {args.out}")
    return 0


def _robot_log(df: Any, robot: Any, spec: str, paths: list[Path]) -> Any:
    """The :class:`RobotLog` of ``df`` for ``robot``; a missing joint gets the ``?lock=`` hint."""
    from rplik.exceptions import DataFormatError
    from rplik.identification.robot_log import log_from_frame

    try:
        return log_from_frame(
            df, robot.n_joints, source=", ".join(map(str, paths)), joint_kinds=robot.joint_kinds
        )
    except DataFormatError as exc:
        hint = lock_hint(spec, robot, list(df.columns))
        if hint is None:
            raise
        raise DataFormatError(f"{exc} {hint}") from exc


def _load(paths: list[Path], column_map: str | None) -> Any:
    import warnings

    from rplik.datasets import load_encoder_log
    from rplik.datasets import maps as known
    from rplik.exceptions import DataFormatError, DataFormatWarning

    cmap = getattr(known, COLUMN_MAPS[column_map]) if column_map else None
    with warnings.catch_warnings():
        warnings.simplefilter("always", DataFormatWarning)  # each log's own, even if alike
        try:
            return load_encoder_log(paths if len(paths) > 1 else paths[0], column_map=cmap)
        except DataFormatError as exc:
            hint = None if cmap else column_map_hint(paths, COLUMN_MAPS)
            if hint is None:
                raise
            raise DataFormatError(f"{exc}\n{hint}") from exc


def _signals(df: Any, args: argparse.Namespace) -> tuple[Any, ...]:
    from rplik.identification import axis_signals, rpp_signals

    if args.model == "rpp":
        return rpp_signals(df, cutoff_hz=args.cutoff)
    kind = args.model.split("-")[0]
    return axis_signals(df, args.joint, kind, cutoff_hz=args.cutoff)


def _identify(sig: tuple[Any, ...], args: argparse.Namespace) -> Any:
    from rplik.identification import identify_axis, identify_rpp

    _, q, qd, qdd, tau, _ = sig
    common = {
        "method": args.method,
        "velocity_threshold": args.velocity_threshold,
        "lam": args.lam,
        "P0": args.P0,
        "seed": args.seed,
    }
    if args.model == "rpp":
        return identify_rpp(
            q, qd, qdd, tau, offsets=not args.no_offsets, weighting=args.weighting, **common
        )
    kind = args.model.split("-")[0]
    return identify_axis(
        q, qd, qdd, tau, kind=kind, gravity=args.gravity, offset=not args.no_offsets, **common
    )


def _print_table(res: Any, val: Any) -> None:
    import math

    print(f"{'parameter':<10} {'unit':<10} {'estimate':>14} {'std':>12} {'rel std %':>10}")
    unidentified = []
    for n, u, e, s, p in zip(
        res.names, res.units, res.estimate, res.std, res.rel_std_percent, strict=True
    ):
        if not math.isfinite(p) or p > UNIDENTIFIED_REL_STD:
            unidentified.append(n)
            print(f"{n:<10} {u:<10} {'not identified':>14} {s:>12.4g} {p:>10.3g}")
        else:
            print(f"{n:<10} {u:<10} {e:>14.6g} {s:>12.4g} {p:>10.3g}")
    if unidentified:
        print(
            f"\nNot identified by this log (relative std above {UNIDENTIFIED_REL_STD:g} %): "
            f"{', '.join(unidentified)}. Their standard deviation exceeds their magnitude: the "
            "log does not tell them from zero (parameters.csv keeps the numbers; +-3 std bounds "
            "them)."
        )
    print(
        f"\ncondition number {res.condition_number:.4g} "
        f"(column-normalised {res.condition_number_scaled:.4g})"
    )
    labels = [_effort_label(lab).split(" [")[0].split()[-1] for lab in res.model.joint_labels]
    head = "  ".join(f"{lab:>10}" for lab in labels)
    print(f"\n{'samples':<24}{head}")
    print(f"{'rows used (all joints)':<24}{res.n_rows:>10d}")
    print(
        f"{f'excluded, |qd| < {res.velocity_threshold[0]:g}':<24}"
        + "  ".join(f"{n:>10d}" for n in res.identification.n_excluded)
    )
    print(f"\n{'relative effort error':<24}{head}")
    print(
        f"{'identification':<24}" + "  ".join(f"{e:>10.4f}" for e in res.identification.rel_error)
    )
    if val is not None:
        print(f"{'validation':<24}" + "  ".join(f"{e:>10.4f}" for e in val.rel_error))


def _effort_label(column: str) -> str:
    """``tau1_Nm`` -> ``joint 1 torque τ1 [N·m]``, ``f2_N`` -> ``joint 2 force f2 [N]``."""
    import re

    match = re.fullmatch(r"(tau|f)([0-9]*)_(Nm|N)", column)
    if match is None:
        return column
    kind, joint, _ = match.groups()
    where = f"joint {joint} " if joint else ""
    if kind == "tau":
        return f"{where}torque τ{joint} [N·m]"
    return f"{where}force f{joint} [N]"


def _figure(res: Any, t: Any, val: Any, tv: Any, path: Path, overwrite: bool) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator, ScalarFormatter

    from rplik.reproduce.display import envelope

    sets = [("identification", t, res.identification)]
    if val is not None:
        sets.append(("validation", tv, val))
    r = len(res.model.joint_labels)
    fig = Figure(figsize=(6 * len(sets), 2.4 * r + 0.4), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(r, len(sets), squeeze=False, sharex="col")
    bins = 6 * 120  # the panel's width in pixels, at most
    for c, (title, tt, v) in enumerate(sets):
        for j in range(r):
            ax = axes[j, c]
            ax.plot(*envelope(tt, v.tau[:, j], bins), lw=0.8, color="0.3", label="measured")
            ax.plot(
                *envelope(tt, v.tau_pred[:, j], bins), "--", lw=0.9, color="C1", label="predicted"
            )
            ax.set_ylabel(_effort_label(res.model.joint_labels[j]), fontsize=9)
            ax.set_title(f"{title}: relative error {v.rel_error[j]:.3g}", fontsize=9)
            formatter = ScalarFormatter(useOffset=False)
            formatter.set_scientific(False)
            ax.yaxis.set_major_formatter(formatter)
            ax.yaxis.set_major_locator(MaxNLocator(nbins=5))
        axes[-1, c].set_xlabel("t [s]")
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="outside upper center", ncol=2)
    atomic_write(path, lambda fh: fig.savefig(fh, format="png", dpi=120), overwrite=overwrite)


def _kinematics(df: Any, args: argparse.Namespace) -> int:
    import numpy as np

    from rplik.exceptions import DataFormatError
    from rplik.identification.kinematic import identify_kinematics

    def arrays(frame: Any) -> tuple[Any, Any]:
        need = ["px_m", "py_m", "pz_m", "q1_rad", "q2_m", "q3_m"]
        missing = [c for c in need if c not in frame.columns]
        if missing:
            raise DataFormatError(f"--target kinematics needs the columns {missing}")
        return frame[need[:3]].to_numpy(float), frame[need[3:]].to_numpy(float)

    p, q = arrays(df)
    res = identify_kinematics(
        p, q, regressor=args.regressor, method=args.method, lam=args.lam, seed=args.seed
    )
    out: dict[str, Any] = {
        "theta": res.theta.tolist(),
        "r2": res.r2.tolist(),
        "rmse": res.rmse.tolist(),
        "settings": res.settings,
    }
    print("theta (rows: regressor features, columns: joints 1-3)")
    for row in res.theta:
        print("  ".join(f"{v:>12.6g}" for v in row))
    print("R² " + "  ".join(f"{v:.6f}" for v in res.r2))
    if args.validate:
        vp, vq = arrays(_load(args.validate, args.column_map))
        r2, rmse = res.validate(vp, vq)
        out["validation"] = {"r2": r2.tolist(), "rmse": rmse.tolist()}
        print("validation R² " + "  ".join(f"{v:.6f}" for v in r2))
    if args.out:
        with output_set(args.out):  # all of them or none; one writer at a time
            text = json.dumps(out, indent=2) + "\n"
            atomic_write(args.out / "kinematics.json", text, overwrite=args.force)
            with atomic_open(args.out / "theta.csv", "w", overwrite=args.force) as fh:
                np.savetxt(fh, res.theta, delimiter=",", header="joint1,joint2,joint3", comments="")
        print(f"\nWrote kinematics.json and theta.csv to {args.out}")
    return 0


def run(args: argparse.Namespace) -> int:
    """Identify, print the table, write the files."""
    from rplik.cli import fleet

    if fleet.wanted(args):  # a glob, a folder, --workers or --scheduler: one row per log
        return fleet.run(args, COLUMN_MAPS)
    if args.out:  # before any work: an existing output is refused without --force
        names = OUT_FILES[args.target]
        check_output_dir(args.out, names, overwrite=args.force, flag="--force")
    df = _load(args.log, args.column_map)
    if args.target == "kinematics":
        return _kinematics(df, args)
    if args.model not in MODELS:
        return _robot(df, args)
    sig = _signals(df, args)
    import dataclasses

    res = _identify(sig, args)
    res = dataclasses.replace(
        res, settings={**res.settings, "signals": sig[5], "log": [str(p) for p in args.log]}
    )
    val, tv = None, None
    if args.validate:
        vsig = _signals(_load(args.validate, args.column_map), args)
        tv = vsig[0]
        val = res.validate(*vsig[1:5])
    print("signals: " + "; ".join(sig[5]))
    _print_table(res, val)
    if args.out:  # checked before the work; all of them or none, one writer at a time
        with output_set(args.out):
            files = res.write(args.out, val, overwrite=args.force)
            fig = args.out / "torques.png"
            _figure(res, sig[0], val, tv, fig, args.force)
        print(f"\nWrote {', '.join(f.name for f in [*files, fig])} to {args.out}")
    return 0
