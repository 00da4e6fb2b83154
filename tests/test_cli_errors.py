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
