"""``rplik identify`` end to end on simulated log files."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

import rplik.cli
from rplik.datasets import save_encoder_log
from rplik.identification import simulate_rpp_log
from rplik.manipulator import CylindricalManipulator
from tests.identification.conftest import TRUE_BETA


@pytest.fixture
def main():  # type: ignore[no-untyped-def]
    """``rplik.cli.main``, which registers the identify subcommand."""
    assert "identify" in rplik.cli.SUBCOMMANDS
    return rplik.cli.main


@pytest.fixture
def logs(tmp_path, true_arm, excitation):  # type: ignore[no-untyped-def]
    from rplik.identification import design_excitation

    noise = (0.2, 1.0, 0.5)
    a = simulate_rpp_log(
        true_arm, excitation.trajectory, duration=20.0, effort_noise_std=noise, seed=1
    )
    other = design_excitation(true_arm, seed=5, maxiter=5).trajectory
    b = simulate_rpp_log(true_arm, other, duration=10.0, effort_noise_std=noise, seed=2)
    # an accelerometer-free log: rplik differentiates the velocities
    a, b = (df.drop(columns=["qdd1_rad_s2", "qdd2_m_s2", "qdd3_m_s2"]) for df in (a, b))
    return save_encoder_log(a, tmp_path / "a.csv"), save_encoder_log(b, tmp_path / "b.csv")


def test_identify_rpp_prints_and_writes_table_json_csv_and_figure(main, logs, tmp_path, capsys):  # type: ignore[no-untyped-def]
    out = tmp_path / "out"
    rc = main(
        [
            "identify",
            str(logs[0]),
            "--model",
            "rpp",
            "--method",
            "ls",
            "--validate",
            str(logs[1]),
            "--out",
            str(out),
        ]
    )
    assert rc == 0
    text = capsys.readouterr().out
    assert "condition number" in text and "validation" in text and "ZZR" in text
    for name in ("parameters.csv", "identification.json", "torques.png"):
        assert (out / name).stat().st_size > 0
    table = pd.read_csv(out / "parameters.csv", index_col="name")
    assert list(table.index[:11]) == list(CylindricalManipulator().base_parameter_names)
    # Central differences of exact velocities at 100 Hz: M3 within a few percent.
    assert abs(table.loc["M3", "estimate"] / TRUE_BETA[4] - 1) < 0.05
    info = json.loads((out / "identification.json").read_text())
    assert info["method"] == "ls" and len(info["validation"]["rel_error"]) == 3
    assert max(info["validation"]["rel_error"]) < 0.2
    assert (
        "joint 3 acceleration: central differences of the velocity" in info["settings"]["signals"]
    )


@pytest.mark.parametrize("method", ["rls", "rlspso", "rls-sqrt"])
def test_identify_recursive_methods_run(main, logs, tmp_path, method, capsys):  # type: ignore[no-untyped-def]
    rc = main(["identify", str(logs[0]), "--method", method, "--seed", "1"])
    assert rc == 0
    assert "FC3" in capsys.readouterr().out


def test_square_root_rls_gives_the_rls_estimates(main, logs, tmp_path):  # type: ignore[no-untyped-def]
    """Carlson's factor update is another numerics of the same recursion: the same estimates,
    and no further from the batch solution than the explicit-P update (both start from the
    weak prior P0 = 1e8 I, where the explicit update loses digits first)."""
    est = {}
    for method in ("ls", "rls", "rls-sqrt"):
        out = tmp_path / method
        assert main(["identify", str(logs[0]), "--method", method, "--out", str(out)]) == 0
        table = pd.read_csv(out / "parameters.csv", index_col="name")
        est[method] = table["estimate"].to_numpy()
        assert json.loads((out / "identification.json").read_text())["method"] == method
    np.testing.assert_allclose(est["rls-sqrt"], est["rls"], rtol=1e-4, atol=1e-9)
    off_sqrt = np.abs(est["rls-sqrt"] - est["ls"])
    off_rls = np.abs(est["rls"] - est["ls"])
    assert np.all(off_sqrt <= off_rls + 1e-9 * np.abs(est["ls"])), (off_sqrt, off_rls)


def test_identify_one_axis_of_the_log(main, logs, capsys):  # type: ignore[no-untyped-def]
    rc = main(["identify", str(logs[0]), "--model", "prismatic-axis", "--joint", "3"])
    assert rc == 0
    out = capsys.readouterr().out
    assert "relative effort error" in out and "\nM " in out


def test_identify_kinematics_target(main, tmp_path, capsys):  # type: ignore[no-untyped-def]
    arm = CylindricalManipulator()
    t = np.linspace(0, 10, 500)
    q = np.column_stack([0.5 * np.sin(t), 0.3 + 0.1 * np.cos(t), 0.4 + 0.2 * np.sin(0.5 * t)])
    p = arm.fkine(q)
    df = pd.DataFrame(
        {
            "q1_rad": q[:, 0],
            "q2_m": q[:, 1],
            "q3_m": q[:, 2],
            "px_m": p[:, 0],
            "py_m": p[:, 1],
            "pz_m": p[:, 2],
        },
        index=pd.Index(t, name="t_s"),
    )
    path = save_encoder_log(df, tmp_path / "ik.csv")
    rc = main(
        [
            "identify",
            str(path),
            "--target",
            "kinematics",
            "--regressor",
            "cylindrical",
            "--out",
            str(tmp_path / "k"),
        ]
    )
    assert rc == 0
    info = json.loads((tmp_path / "k" / "kinematics.json").read_text())
    assert min(info["r2"]) > 1 - 1e-9


def test_bad_log_exits_2_with_the_file_named(main, tmp_path, capsys):  # type: ignore[no-untyped-def]
    bad = tmp_path / "bad.csv"
    bad.write_text("t_s,q1_rad\n0.0,0.1\n0.01,abc\n")
    assert main(["identify", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "bad.csv" in err


def test_missing_effort_exits_2(main, tmp_path, capsys):  # type: ignore[no-untyped-def]
    df = pd.DataFrame({"q1_rad": [0.0, 0.1, 0.2]}, index=pd.Index([0.0, 0.1, 0.2], name="t_s"))
    path = save_encoder_log(df, tmp_path / "noeffort.csv")
    assert main(["identify", str(path), "--model", "revolute-axis"]) == 2
    assert "no effort for joint 1" in capsys.readouterr().err


def test_parameters_the_log_does_not_identify_are_named_not_printed(main, capsys):  # type: ignore[no-untyped-def]
    from pathlib import Path

    from rplik.cli.identify import UNIDENTIFIED_REL_STD

    # The shipped closed-loop excitation: the simulated arm has no friction, so the friction
    # terms are estimated as noise around zero.
    log = Path(__file__).resolve().parents[2] / "datasets/excitation_closed_loop"
    assert main(["identify", str(log / "excitation_closed_loop.csv")]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    header = next(i for i, line in enumerate(lines) if line.startswith("parameter"))
    rows = {line.split()[0]: line for line in lines[header + 1 : header + 15]}
    assert len(rows) == 14 and "ZZR" in rows and "OFF3" in rows
    (note,) = [line for line in out.splitlines() if line.startswith("Not identified")]
    assert f"above {UNIDENTIFIED_REL_STD:g} %" in note
    for name, line in rows.items():
        rel = float(line.split()[-1])
        assert ("not identified" in line) == (rel > UNIDENTIFIED_REL_STD), line
        assert (name in note) == (rel > UNIDENTIFIED_REL_STD)
    assert "M3" not in note and "FC2" in note


def test_sample_counts_are_not_rows_of_the_error_table(main, logs, capsys):  # type: ignore[no-untyped-def]
    assert main(["identify", str(logs[0]), "--validate", str(logs[1])]) == 0
    lines = capsys.readouterr().out.splitlines()
    errors = lines.index(next(line for line in lines if line.startswith("relative effort error")))
    samples = lines.index(next(line for line in lines if line.startswith("samples")))
    assert samples < errors
    assert lines[errors + 1].startswith("identification") and lines[errors + 2].startswith(
        "validation"
    )
    assert all("excluded" not in line for line in lines[errors:])
    assert any("excluded" in line for line in lines[samples:errors])
