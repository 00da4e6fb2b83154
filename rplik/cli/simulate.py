"""``rplik simulate``: the arm with its induction-motor drives follows a reference; writes a log."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from rplik.cli._types import (
    HelpFormatter,
    nonneg_float,
    positive_float,
    positive_int,
    three_floats,
    three_nonneg_floats,
)

__all__ = ["register"]

CONTROLLERS = ("ff+pd", "ff+pid", "pd", "pid")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``simulate`` subcommand."""
    parser = subparsers.add_parser(
        "simulate",
        help="simulate the arm with its induction-motor drives and write an encoder log",
        description=(
            "Simulate the RPP arm driven by three field-oriented induction-motor drives "
            "(reduced linear drive model by default, full dq machine with --drive foc) "
            "following a joint reference under computed-torque feedforward and PD/PID "
            "feedback, and write the encoder log (counts, velocities, accelerations, joint "
            "torques/forces, motor currents, references) as CSV with a metadata header."
        ),
        formatter_class=HelpFormatter,
    )
    parser.add_argument(
        "--model",
        type=_model,
        default="rpp",
        help="rpp (the RPP arm, default), urdf:FILE[?lock=J1,J2] or dh:FILE.yaml (any serial "
        "robot, read as rplik identify --model reads it; its trajectory is 'excitation': "
        "rplik.simulate.fourier_reference(seed=0), or a CSV of its joints)",
    )
    parser.add_argument(
        "--trajectory",
        default="helix",
        metavar="helix|excitation|FILE.csv",
        help="'helix' (rplik.trajectory.helix), 'excitation' (the Fourier trajectory of "
        "rplik.identification.design_excitation(seed=0), period 10 s: a log that identifies "
        "the dynamics) or a CSV with t_s, q1_rad, q2_m, q3_m, qd1_rad_s, ..., qdd3_m_s2 "
        "columns (default helix)",
    )
    parser.add_argument("--out", type=Path, required=True, metavar="LOG.csv", help="output CSV")
    parser.add_argument(
        "--force", action="store_true", help="overwrite an existing --out (default: refuse)"
    )
    parser.add_argument(
        "--duration",
        type=positive_float,
        default=20.0,
        help="helix or excitation duration, s (default 20)",
    )
    parser.add_argument(
        "--rate",
        type=positive_float,
        default=1000.0,
        help="helix or excitation sample rate, Hz (default 1000)",
    )
    parser.add_argument(
        "--controller",
        choices=CONTROLLERS,
        default="ff+pd",
        help="computed-torque feedforward (ff) with PD or PID feedback, or feedback alone",
    )
    parser.add_argument(
        "--drive",
        choices=("reduced", "foc"),
        default="reduced",
        help="drive model: reduced linear (fast) or the full dq machine with field-oriented "
        "control (slow)",
    )
    parser.add_argument(
        "--motor", default="Imc112M04", help="motor parameter set (rplik.drives.list_motors())"
    )
    parser.add_argument(
        "--bandwidth-hz", type=positive_float, default=2.0, help="feedback bandwidth, Hz"
    )
    parser.add_argument(
        "--controller-rate",
        type=positive_float,
        default=None,
        metavar="HZ",
        help="run the controller sampled at this rate with a zero-order hold (reduced drive "
        "only; default: continuous-time)",
    )
    parser.add_argument(
        "--counts-per-rev", type=positive_int, default=8192, help="encoder counts per motor rev"
    )
    parser.add_argument(
        "--seed", type=int, default=None, help="seed of the sensor noise (default: fresh entropy)"
    )
    for name, unit in (
        ("position", "rad or m"),
        ("velocity", "rad/s or m/s"),
        ("acceleration", "rad/s^2 or m/s^2"),
        ("torque", "N m or N"),
        ("current", "A"),
    ):
        parser.add_argument(
            f"--noise-{name}",
            type=nonneg_float,
            default=0.0,
            metavar="STD",
            help=f"sensor noise standard deviation, {unit}",
        )
    arm = parser.add_argument_group(
        "the simulated arm",
        "friction of its joints and a constant bias of its logged efforts: what rplik identify "
        "estimates as FV, FC and OFF (default: none of them; not with --adapt)",
    )
    arm.add_argument(
        "--friction-viscous",
        type=three_nonneg_floats,
        metavar="FV1,FV2,FV3",
        help="viscous friction of joints 1-3, N m s/rad, N s/m, N s/m (default: 0,0,0)",
    )
    arm.add_argument(
        "--friction-coulomb",
        type=three_nonneg_floats,
        metavar="FC1,FC2,FC3",
        help="Coulomb friction of joints 1-3, N m, N, N (default: 0,0,0)",
    )
    arm.add_argument(
        "--effort-offset",
        type=three_floats,
        metavar="OFF1,OFF2,OFF3",
        help="constant added to the logged efforts tau1_Nm, f2_N, f3_N (a torque sensor's "
        "bias), N m, N, N (default: 0,0,0)",
    )
    adaptive = parser.add_argument_group(
        "adaptive computed torque",
        "with --adapt, the feedforward uses online estimates of the base parameters in a "
        "sampled-data controller (--controller-rate, default 1000 Hz) that reads quantised "
        "encoders and filters its own derivatives; writes LOG_estimates.csv, "
        "LOG_tracking.png and LOG_estimates.png beside the log",
    )
    adaptive.add_argument(
        "--adapt",
        choices=("rls", "slotine-li", "none"),
        default=None,
        help="indirect RLS (identifies the efforts), the direct Slotine-Li law, or 'none' "
        "(the fixed model, same sensors: the baseline); default: no adaptive loop (the "
        "simulation above)",
    )
    adaptive.add_argument(
        "--lam", type=positive_float, default=0.9995, help="RLS forgetting factor (default 0.9995)"
    )
    adaptive.add_argument(
        "--scenario",
        choices=("none", "payload", "friction", "wrong-model"),
        default="none",
        help="payload +30%% on link 3 at mid-run, viscous friction ramp, or a 20-30%% wrong "
        "initial model (rplik.simulate.scenarios; default none)",
    )
    adaptive.add_argument(
        "--on-alarm",
        choices=("log", "reset", "forget"),
        default="reset",
        help="what a change alarm does to the RLS (default reset its covariance)",
    )
    adaptive.add_argument(
        "--encoder-noise",
        type=nonneg_float,
        default=0.5,
        metavar="COUNTS",
        help="position noise before quantisation, counts (default 0.5)",
    )
    parser.set_defaults(func=run)


def _model(text: str) -> str:
    """``--model``: ``rpp`` or a robot spec, checked by rplik identify's own parser."""
    from rplik.cli.identify import _model as identify_model

    spec = identify_model(text)
    if spec != "rpp" and not spec.startswith(("urdf:", "dh:")):
        raise argparse.ArgumentTypeError(
            f"invalid choice: {text!r} (choose from rpp, urdf:FILE, dh:FILE.yaml)"
        )
    return spec


def _robot_reference(args: argparse.Namespace, robot: Any) -> tuple[Any, ...]:
    """The reference of a robot model: its Fourier series, or a CSV of its joints."""
    import numpy as np

    from rplik.exceptions import DataFormatError
    from rplik.simulate import fourier_reference, log_columns

    if args.trajectory in ("helix", "excitation"):
        if args.trajectory == "helix":
            raise DataFormatError(
                f"--trajectory helix is the RPP arm's; for --model {args.model} use "
                "'excitation' or a CSV of its joints."
            )
        t = np.linspace(0.0, args.duration, round(args.duration * args.rate) + 1)
        q, qd, qdd = fourier_reference(robot, t, seed=0)
        return t, q, qd, qdd, "rplik.simulate.fourier_reference(seed=0)"
    kinds = tuple(robot.joint_kinds)
    cols = log_columns(kinds)
    nj = len(kinds)
    qd_names, qdd_names = cols[nj : 2 * nj], cols[2 * nj : 3 * nj]
    q_names = [c.replace("_ref_", "_") for c in cols[5 * nj :]]
    return _csv_reference(Path(args.trajectory), [q_names, qd_names, qdd_names])


def _reference(args: argparse.Namespace) -> tuple[Any, ...]:
    import numpy as np

    if args.trajectory == "helix":
        from rplik.trajectory import helix

        traj = helix(duration=args.duration, rate_hz=args.rate)
        return traj.t, traj.q, traj.qd, traj.qdd, "rplik.trajectory.helix"
    if args.trajectory == "excitation":
        from rplik.identification import design_excitation

        fourier = design_excitation(seed=0).trajectory
        t = np.linspace(0.0, args.duration, round(args.duration * args.rate) + 1)
        q, qd, qdd = fourier.evaluate(t)
        return t, q, qd, qdd, "rplik.identification.design_excitation(seed=0)"
    names = [
        ["q1_rad", "q2_m", "q3_m"],
        ["qd1_rad_s", "qd2_m_s", "qd3_m_s"],
        ["qdd1_rad_s2", "qdd2_m_s2", "qdd3_m_s2"],
    ]
    return _csv_reference(Path(args.trajectory), names)


def _csv_reference(path: Path, names: list[list[str]]) -> tuple[Any, ...]:
    """``t, q, qd, qdd, source`` from a CSV with ``t_s`` and the columns ``names``."""
    import numpy as np

    from rplik.exceptions import DataFormatError

    if not path.is_file():
        raise DataFormatError(
            f"--trajectory must be 'helix' or an existing CSV file. Got {str(path)!r}."
        )
    import pandas as pd

    try:
        df = pd.read_csv(path, comment="#")
    except (ValueError, OSError) as exc:
        raise DataFormatError(f"{path}: cannot read the trajectory CSV: {exc}") from exc
    missing = [c for c in ["t_s", *(c for cols in names for c in cols)] if c not in df.columns]
    if missing:
        raise DataFormatError(
            f"{path}: the trajectory CSV lacks column(s) {missing}",
            [f"{path}: line 1: no column '{c}'" for c in missing],
        )
    arrays = []
    for cols in [["t_s"], *names]:
        try:
            arr = df[cols].to_numpy(dtype=float)
        except ValueError as exc:
            raise DataFormatError(f"{path}: non-numeric values in {cols}: {exc}") from exc
        bad = np.argwhere(~np.isfinite(arr))
        if bad.size:
            i, k = bad[0]
            raise DataFormatError(
                f"{path}: line {i + 2 + _comment_lines(path)}, column '{cols[k]}': "
                "missing or non-finite value"
            )
        arrays.append(arr)
    return arrays[0][:, 0], arrays[1], arrays[2], arrays[3], str(path)


def _comment_lines(path: Path) -> int:
    n = 0
    with path.open() as fh:
        for line in fh:
            if not line.startswith("#"):
                break
            n += 1
    return n


def run(args: argparse.Namespace) -> int:
    """Run the simulation and write the log; returns the exit code."""
    import math

    import numpy as np

    from rplik._atomic import check_output_file, file_lock_name, output_set
    from rplik.cli._progress import working
    from rplik.datasets import save_encoder_log
    from rplik.simulate import default_drives, simulate

    check_output_file(args.out, overwrite=args.force, flag="--force")  # before any work
    if args.model != "rpp":
        return _run_robot(args)
    with working(f"reference ({args.trajectory})"):
        t, q, qd, qdd, source = _reference(args)
    noise = _noise(args)
    plant = (args.friction_viscous, args.friction_coulomb, args.effort_offset)
    if args.adapt is not None:
        if any(p is not None for p in plant):
            from rplik.exceptions import ParameterError

            raise ParameterError(
                "--friction-viscous, --friction-coulomb and --effort-offset are not available "
                "with --adapt (its scenarios set the plant)."
            )
        return _run_adaptive(args, (t, q, qd, qdd), noise, source)
    from rplik.manipulator import CylindricalManipulator

    arm = CylindricalManipulator(
        viscous_friction=args.friction_viscous or (0.0, 0.0, 0.0),
        coulomb_friction=args.friction_coulomb or (0.0, 0.0, 0.0),
    )
    with working(f"simulating {t[-1] - t[0]:g} s of motion ({args.drive} drive)"):
        res = simulate(
            t,
            q,
            qd,
            qdd,
            arm=arm,
            drives=default_drives(args.motor),
            controller=args.controller,
            bandwidth=2.0 * math.pi * args.bandwidth_hz,
            drive=args.drive,
            controller_rate_hz=args.controller_rate,
            counts_per_rev=args.counts_per_rev,
            noise=noise,
            seed=args.seed,
            extra_metadata={"trajectory": source},
        )
    with output_set(Path(args.out).parent, lock_name=file_lock_name(args.out)):
        path = save_encoder_log(
            _with_offset(res.to_frame(), args.effort_offset), args.out, overwrite=args.force
        )
    rms = res.rms_error()
    print(
        f"wrote {path} ({t.size} samples); RMS tracking error "
        f"q1 {rms[0]:.3g} rad, q2 {rms[1]:.3g} m, q3 {rms[2]:.3g} m; "
        f"peak motor torques {np.abs(res.T_e).max(axis=0).round(3).tolist()} N m"
    )
    return 0


def _noise(args: argparse.Namespace) -> Any:
    from rplik.simulate import SensorNoise

    return SensorNoise(
        position=args.noise_position,
        velocity=args.noise_velocity,
        acceleration=args.noise_acceleration,
        torque=args.noise_torque,
        current=args.noise_current,
    )


def _run_robot(args: argparse.Namespace) -> int:
    """``--model urdf:/dh:``: the robot with one drive train per joint, PD/PID + computed torque."""
    import math

    import numpy as np

    from rplik._atomic import file_lock_name, output_set
    from rplik.cli._hints import load_model
    from rplik.cli._progress import working
    from rplik.datasets import save_encoder_log
    from rplik.exceptions import ParameterError
    from rplik.simulate import default_drives, simulate

    rpp_only = {
        "--adapt": args.adapt,
        "--friction-viscous": args.friction_viscous,
        "--friction-coulomb": args.friction_coulomb,
        "--effort-offset": args.effort_offset,
    }
    given = [flag for flag, value in rpp_only.items() if value is not None]
    if given:
        raise ParameterError(
            f"{', '.join(given)} act on the RPP arm; with --model {args.model} the friction is "
            "the model's own and --adapt is not available."
        )
    robot = load_model(args.model)
    with working(f"reference ({args.trajectory})"):
        t, q, qd, qdd, source = _robot_reference(args, robot)
    drives = default_drives(args.motor, joint_kinds=tuple(robot.joint_kinds))
    with working(f"simulating {t[-1] - t[0]:g} s of motion of {robot.n_joints} joints"):
        res = simulate(
            t,
            q,
            qd,
            qdd,
            arm=robot,
            drives=drives,
            controller=args.controller,
            bandwidth=2.0 * math.pi * args.bandwidth_hz,
            drive=args.drive,
            controller_rate_hz=args.controller_rate,
            counts_per_rev=args.counts_per_rev,
            noise=_noise(args),
            seed=args.seed,
            extra_metadata={"trajectory": source, "model": args.model},
        )
    with output_set(Path(args.out).parent, lock_name=file_lock_name(args.out)):
        path = save_encoder_log(res.to_frame(), args.out, overwrite=args.force)
    rms = res.rms_error()
    print(
        f"wrote {path} ({t.size} samples, {robot.n_joints} joints); RMS tracking error "
        + ", ".join(f"q{j + 1} {v:.3g}" for j, v in enumerate(rms))
        + f"; peak motor torques {np.abs(res.T_e).max(axis=0).round(3).tolist()} N m"
    )
    return 0


def _with_offset(frame: Any, offset: tuple[float, float, float] | None) -> Any:
    """``frame`` with ``offset`` (N m, N, N) added to its efforts tau1_Nm, f2_N, f3_N."""
    if offset is None:
        return frame
    frame = frame.copy()
    for column, value in zip(("tau1_Nm", "f2_N", "f3_N"), offset, strict=True):
        frame[column] = frame[column] + value
    frame.attrs["effort_offset"] = list(offset)
    return frame


def _run_adaptive(args: argparse.Namespace, ref: tuple, noise: Any, source: str) -> int:
    """``rplik simulate --adapt``: the adaptive loop, its log, estimates and figures."""
    import math

    from rplik._atomic import file_lock_name, output_set
    from rplik.cli._progress import working
    from rplik.exceptions import ParameterError
    from rplik.simulate import default_drives
    from rplik.simulate.adaptive import simulate_adaptive, write_outputs
    from rplik.simulate.scenarios import make_scenario

    if args.drive != "reduced":
        raise ParameterError("--adapt needs --drive reduced (the sampled loop's drive model).")
    if args.controller != "ff+pd":
        raise ParameterError(
            "--adapt runs computed torque with PD feedback: leave --controller at ff+pd. "
            f"Got --controller {args.controller}."
        )
    t, q, qd, qdd = ref
    rate = 1000.0 if args.controller_rate is None else args.controller_rate
    duration = float(t[-1] - t[0])
    scenario = make_scenario(args.scenario, duration=duration, seed=args.seed or 0)
    with working(f"simulating {duration:g} s of adaptive control ({args.adapt}, {args.scenario})"):
        res = simulate_adaptive(
            t, q, qd, qdd,
            adapt=args.adapt, scenario=scenario, drives=default_drives(args.motor),
            rate_hz=rate, bandwidth=2.0 * math.pi * args.bandwidth_hz, lam=args.lam,
            on_alarm=args.on_alarm, counts_per_rev=args.counts_per_rev,
            position_noise=args.encoder_noise, log_noise=noise, seed=args.seed,
            extra_metadata={"trajectory": source},
        )  # fmt: skip
    with output_set(Path(args.out).parent, lock_name=file_lock_name(args.out)):
        paths = write_outputs(res, args.out, overwrite=args.force)
    rms = res.rms_error()
    alarms = ", ".join(f"{ev.t:.3f} s" for ev in res.events) or "none"
    print(
        f"wrote {', '.join(str(p) for p in paths)}; RMS tracking error q1 {rms[0]:.3g} rad, "
        f"q2 {rms[1]:.3g} m, q3 {rms[2]:.3g} m; alarms: {alarms}"
    )
    return 0
