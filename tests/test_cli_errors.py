"""The CLI never shows a traceback for a user's mistake (issue 14): exit 2 and one message.

Every row of :data:`BAD` is a real invocation on real files (a FIFO, a log with ``gear_ratio:
fifty``, an output that exists, a missing folder, a full device through ``/dev/full``, values
that break the numerics); each must exit with 2, print ``rplik <command>: error: ...`` naming
the problem, and no traceback. Unexpected errors exit 1 with one line and the ``--debug`` hint.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from rplik import _atomic
from rplik.cli import main


def _log(folder: Path, name: str = "log.csv", *, header: str = "", scale: float = 1.0) -> Path:
    """A short RPP log with positions, velocities, accelerations and efforts."""
    t = np.arange(301) * 0.01
    cols = {
        "q1_rad": np.sin(1.3 * t),
        "q2_m": 0.2 + 0.05 * np.sin(2.1 * t),
        "q3_m": 0.3 + 0.05 * np.cos(1.7 * t),
    }
    cols["qd1_rad_s"] = 1.3 * np.cos(1.3 * t)
    cols["qd2_m_s"] = 0.105 * np.cos(2.1 * t)
    cols["qd3_m_s"] = -0.085 * np.sin(1.7 * t)
    cols["qdd1_rad_s2"] = -1.69 * np.sin(1.3 * t)
    cols["qdd2_m_s2"] = -0.2205 * np.sin(2.1 * t)
    cols["qdd3_m_s2"] = -0.1445 * np.cos(1.7 * t)
    rng = np.random.default_rng(14)
    effort = "tau_m1_Nm" if "gear_ratio" in header else "tau1_Nm"
    cols[effort] = rng.normal(size=t.size) + 2.0 * cols["qdd1_rad_s2"]
    cols["f2_N"] = rng.normal(size=t.size) + 9.81 * 5 + 5 * cols["qdd2_m_s2"]
    cols["f3_N"] = rng.normal(size=t.size) + 3 * cols["qdd3_m_s2"]
    lines = [header, "t_s," + ",".join(cols)]
    for i in range(t.size):
        lines.append(
            ",".join(repr(float(v)) for v in [t[i], *(c[i] * scale for c in cols.values())])
        )
    path = folder / name
    path.write_text("\n".join(line for line in lines if line) + "\n")
    return path


def _fifo(d: Path) -> list[str]:
    os.mkfifo(d / "pipe.csv")
    return ["identify", str(d / "pipe.csv")]


def _existing_outputs(d: Path) -> list[str]:
    (d / "out").mkdir()
    (d / "out" / "parameters.csv").write_text("mine\n")
    return ["identify", str(_log(d)), "--out", str(d / "out")]


def _file(d: Path, name: str = "taken") -> Path:
    (d / name).write_text("mine\n")
    return d / name


def _report_exists(d: Path) -> list[str]:
    (d / "out").mkdir()
    (d / "out" / "report.md").write_text("mine\n")
    return ["reproduce", "--quick", "--out", str(d / "out")]


SIM = ["simulate", "--duration", "2.5", "--rate", "50"]

# (id, argv builder(tmp folder), words the message must hold)
BAD = [
    (
        "identify_gear_ratio_fifty",
        lambda d: ["identify", str(_log(d, header="# joints: {1: {gear_ratio: fifty}}"))],
        "joints.1.gear_ratio must be a finite non-zero number. Got 'fifty'",
    ),
    (
        "identify_out_is_a_file",
        lambda d: ["identify", str(_log(d)), "--out", str(_file(d))],
        "exists and is not a folder",
    ),
    ("identify_out_would_overwrite", _existing_outputs, "would overwrite parameters.csv"),
    (
        "identify_out_below_a_file",
        lambda d: ["identify", str(_log(d)), "--out", str(_file(d) / "sub")],
        "is not a folder",
    ),
    ("identify_missing_log", lambda d: ["identify", str(d / "nope.csv")], "cannot read file"),
    ("identify_fifo_log", _fifo, "named pipe"),
    (
        "identify_huge_values",
        lambda d: ["identify", str(_log(d, scale=1e300))],
        "above 1e+15: not a measurement of a robot",  # the loader names line and column
    ),
    (
        "identify_large_efforts",
        lambda d: ["identify", str(_log(d, scale=1e120))],
        "above 1e+15: not a measurement of a robot",
    ),
    ("simulate_out_exists", lambda d: [*SIM, "--out", str(_file(d))], "--force"),
    (
        "simulate_out_missing_folder",
        lambda d: [*SIM, "--out", str(d / "missing" / "x.csv")],
        "does not exist",
    ),
    ("simulate_out_is_a_folder", lambda d: [*SIM, "--out", str(d)], "is a folder"),
    (
        "simulate_trajectory_missing",
        lambda d: [*SIM, "--trajectory", str(d / "nope.csv"), "--out", str(d / "x.csv")],
        "--trajectory must be",
    ),
    (
        "reproduce_out_is_a_file",
        lambda d: ["reproduce", "--quick", "--out", str(_file(d))],
        "not a folder",
    ),
    ("reproduce_out_would_overwrite", _report_exists, "would overwrite report.md"),
]


@pytest.fixture
def no_experiment(monkeypatch):
    """``reproduce`` must refuse its --out before the (long) experiment runs."""
    import rplik.reproduce.experiment as experiment

    def refuse(*args, **kwargs):
        raise AssertionError("the experiment ran although --out was unusable")

    monkeypatch.setattr(experiment, "run_experiment", refuse)


@pytest.mark.parametrize(("argv", "words"), [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_a_users_mistake_exits_2_without_a_traceback(tmp_path, capsys, no_experiment, argv, words):
    args = argv(tmp_path)
    code = main(args)
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err
    assert err.startswith(f"rplik {args[0]}: error: ")
    assert words in err


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full (Linux)")
def test_a_full_device_exits_2_and_leaves_no_file(tmp_path, capsys, monkeypatch):
    opened = []

    def to_dev_full(handle, path):
        opened.append(open("/dev/full", "wb", buffering=0))
        return opened[-1]

    monkeypatch.setattr(_atomic.files, "_opened", to_dev_full)
    code = main([*SIM, "--out", str(tmp_path / "log.csv")])
    for fh in opened:
        fh.close()
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err and "the device is full" in err
    assert list(tmp_path.iterdir()) == []


def test_force_overwrites(tmp_path, capsys):
    out = _file(tmp_path, "log.csv")
    assert main([*SIM, "--out", str(out), "--force"]) == 0
    assert out.read_text().startswith("#@rplik-log v1 rows=")


def test_an_unexpected_error_exits_1_with_one_line_and_the_debug_hint(capsys, monkeypatch):
    import rplik.cli.simulate as sim

    def boom(args):
        raise TypeError("an rplik bug")

    monkeypatch.setattr(sim, "run", boom)
    from rplik.cli import build_parser

    monkeypatch.setattr(
        "rplik.cli.build_parser",
        lambda: _with_func(build_parser(), "simulate", boom),
    )
    assert main(["simulate", "--out", "x.csv"]) == 1
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert "TypeError: an rplik bug" in err and "--debug" in err
    for argv in (
        ["--debug", "simulate", "--out", "x.csv"],
        ["simulate", "--out", "x.csv", "--debug"],
    ):
        with pytest.raises(TypeError, match="an rplik bug"):
            main(argv)


def _with_func(parser, command, func):
    sub = next(a for a in parser._actions if a.dest == "command").choices[command]
    sub.set_defaults(func=func)
    return parser


# --- Hints that speak command line (issue 28): the flag to type, not the Python API ---------


def _panda_header_log(d: Path) -> Path:
    """A short log with the Franka Panda log's own header (from the ``panda`` column map)."""
    from rplik.datasets.maps import PANDA_GAZ2019

    names = list(PANDA_GAZ2019.columns)
    rows = [",".join(f"{0.001 * i + 0.01 * k:.4f}" for k in range(len(names))) for i in range(20)]
    path = d / "panda.csv"
    path.write_text("\n".join([",".join(names), *rows]) + "\n")
    return path


def _seven_joint_log(d: Path) -> Path:
    """A 7-joint log in rplik's own columns (what ``--column-map panda`` makes of the Panda's)."""
    n, t = 7, np.arange(200) * 0.01
    cols = {"t_s": t}
    for j in range(1, n + 1):
        cols[f"q{j}_rad"] = 0.3 * np.sin((0.5 + 0.1 * j) * t)
    for j in range(1, n + 1):
        cols[f"tau{j}_Nm"] = np.cos((0.5 + 0.1 * j) * t)
    path = d / "seven.csv"
    lines = [
        ",".join(cols),
        *(",".join(repr(float(c[i])) for c in cols.values()) for i in range(t.size)),
    ]
    path.write_text("\n".join(lines) + "\n")
    return path


def _needs_panda_urdf() -> None:
    pytest.importorskip("pinocchio")
    from rplik.robots.build import example_robot_urdf

    try:
        example_robot_urdf("panda")
    except Exception as exc:  # not installed, or no Panda in it
        pytest.skip(f"needs example-robot-data's Panda: {exc}")


def _planar_urdf(d: Path) -> Path:
    """A two-joint URDF whose second joint is planar (not one degree of freedom)."""
    inertial = (
        '<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" '
        'izz="0.01"/></inertial>'
    )
    links = "".join(f'<link name="l{k}">{inertial if k else ""}</link>' for k in range(3))
    joints = (
        '<joint name="j1" type="revolute"><parent link="l0"/><child link="l1"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        '<joint name="slide" type="planar"><parent link="l1"/><child link="l2"/>'
        '<axis xyz="0 0 1"/></joint>'
    )
    path = d / "planar.urdf"
    path.write_text(f'<robot name="p">{links}{joints}</robot>')
    return path


LOCK = "--model 'urdf:panda?lock=panda_finger_joint1,panda_finger_joint2'"

# (id, argv builder(tmp folder), needs, words the message must hold, most lines of stderr)
HINTS = [
    (
        "identify_panda_header_without_column_map",
        lambda d: ["identify", str(_panda_header_log(d)), "--out", str(d / "out")],
        None,
        [
            "22 columns are not schema column names: 't', 'q1'..'q7', 'dq1'..'dq7', "
            "'tau1'..'tau7' (columns 1-22)",
            "try --column-map panda",
        ],
        4,
    ),
    (
        "identify_panda_urdf_without_lock",
        lambda d: ["identify", str(_seven_joint_log(d)), "--model", "urdf:panda", "--out", "out"],
        _needs_panda_urdf,
        [
            "its joints 8-9 (panda_finger_joint1, panda_finger_joint2) have no columns",
            f"Lock them at 0 with {LOCK}",
        ],
        1,
    ),
    (
        "identify_lock_added_to_other_options",
        lambda d: [
            "identify",
            str(_seven_joint_log(d)),
            "--model",
            "urdf:panda?inertia=warn&lock=panda_finger_joint1",
            "--out",
            "out",
        ],
        _needs_panda_urdf,
        [
            "its joint 8 (panda_finger_joint2) has no columns",
            "--model 'urdf:panda?inertia=warn&lock=panda_finger_joint1,panda_finger_joint2'",
        ],
        1,
    ),
]


HINTS.append(
    (
        "identify_urdf_with_a_planar_joint",
        lambda d: [
            "identify",
            str(_seven_joint_log(d)),
            "--model",
            f"urdf:{_planar_urdf(d)}",
            "--out",
            "out",
        ],
        lambda: pytest.importorskip("pinocchio"),
        ["is a JointModelPlanar", "Lock it with --model 'urdf:", "planar.urdf?lock=slide'"],
        1,
    )
)


@pytest.mark.parametrize(
    ("argv", "needs", "words", "most"), [h[1:] for h in HINTS], ids=[h[0] for h in HINTS]
)
def test_a_hint_names_the_flag(tmp_path, capsys, monkeypatch, argv, needs, words, most):
    if needs is not None:
        needs()
    monkeypatch.chdir(tmp_path)
    args = argv(tmp_path)
    code = main(args)
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.startswith(f"rplik {args[0]}: error: ") and "Traceback" not in err
    for w in words:
        assert w in err
    assert len(err.strip().splitlines()) <= most, err
    assert not (tmp_path / "out").exists()  # nothing written


def test_the_lock_hint_is_a_model_that_loads():
    _needs_panda_urdf()
    import shlex

    from rplik.robots.spec import load_model_spec

    spec = shlex.split(LOCK)[1]
    assert load_model_spec(spec).n_joints == 7


def _gappy_log(d: Path) -> Path:
    """An RPP log with rows 100-104 cut out: the loader warns of a gap."""
    path = _log(d)
    lines = path.read_text().splitlines()
    path.write_text("\n".join(lines[:100] + lines[105:]) + "\n")
    return path


def test_every_warning_is_one_line_and_python_s_format_comes_back(tmp_path, capsys):
    import warnings

    before = warnings.showwarning
    assert main(["identify", str(_gappy_log(tmp_path))]) == 0
    captured = capsys.readouterr()
    shown = [line for line in captured.err.splitlines() if line]
    assert shown and all(line.startswith("warning: ") for line in shown), captured.err
    assert any("gap(s) longer than 2 median steps" in line for line in shown)
    assert ".py:" not in captured.err and "Warning:" not in captured.err
    assert "warning:" not in captured.out  # stdout keeps the results alone
    assert warnings.showwarning is before  # library users get Python's format back


def test_a_warning_from_any_subcommand_is_one_line(tmp_path, capsys, monkeypatch):
    import warnings

    import rplik.cli.simulate as sim
    from rplik.cli import build_parser
    from rplik.exceptions import RplikWarning

    def warn(args):
        warnings.warn("Physically impossible estimate: FV6 = -0.004 < 0", RplikWarning, 2)
        warnings.warn("a second\nline", UserWarning, 2)
        return 0

    monkeypatch.setattr(sim, "run", warn)
    monkeypatch.setattr(
        "rplik.cli.build_parser", lambda: _with_func(build_parser(), "simulate", warn)
    )
    assert main(["simulate", "--out", "x.csv"]) == 0
    err = capsys.readouterr().err
    assert (
        err == "warning: Physically impossible estimate: FV6 = -0.004 < 0\nwarning: a second line\n"
    )
