"""``rplik simulate`` on the command line."""

from __future__ import annotations

import argparse

import numpy as np
import pandas as pd
import pytest

from rplik.cli import simulate as cli
from rplik.datasets import load_encoder_log
from rplik.simulate import demo_helix


def run(argv):
    parser = argparse.ArgumentParser(prog="rplik")
    sub = parser.add_subparsers(dest="command", required=True)
    cli.register(sub)
    args = parser.parse_args(argv)
    return args.func(args)


def test_helix_log_is_written(tmp_path, capsys):
    out = tmp_path / "log.csv"
    code = run(
        [
            "simulate",
            "--trajectory",
            "helix",
            "--duration",
            "4",
            "--rate",
            "100",
            "--out",
            str(out),
            "--seed",
            "1",
            "--noise-current",
            "0.01",
        ]
    )
    assert code == 0
    df = load_encoder_log(out)
    assert len(df) == 401
    assert df.attrs["trajectory"] == "rplik.trajectory.helix"
    assert df.attrs["sample_rate_Hz"] == 100.0  # not 1/dt's 100.00000000000001
    assert "RMS tracking error" in capsys.readouterr().out


def test_user_trajectory_csv(tmp_path):
    t, q, qd, qdd = demo_helix(1.0, 100.0, turns=0.05, rise=0.05)
    cols = {"t_s": t}
    for j, u in enumerate(("rad", "m", "m")):
        cols[f"q{j + 1}_{u}"] = q[:, j]
    for j, u in enumerate(("rad_s", "m_s", "m_s")):
        cols[f"qd{j + 1}_{u}"] = qd[:, j]
    for j, u in enumerate(("rad_s2", "m_s2", "m_s2")):
        cols[f"qdd{j + 1}_{u}"] = qdd[:, j]
    ref = tmp_path / "ref.csv"
    pd.DataFrame(cols).to_csv(ref, index=False)
    out = tmp_path / "log.csv"
    assert run(["simulate", "--trajectory", str(ref), "--out", str(out), "--controller", "pd"]) == 0
    assert np.allclose(load_encoder_log(out)["q3_ref_m"].to_numpy(), q[:, 2])


def test_trajectory_csv_with_missing_column_names_it(tmp_path):
    from rplik.exceptions import DataFormatError

    ref = tmp_path / "ref.csv"
    pd.DataFrame({"t_s": [0.0, 0.1], "q1_rad": [0.0, 0.0]}).to_csv(ref, index=False)
    with pytest.raises(DataFormatError, match="q2_m"):
        run(["simulate", "--trajectory", str(ref), "--out", str(tmp_path / "x.csv")])


@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", "--out", "x.csv", "--controller", "lqr"],
        ["simulate", "--out", "x.csv", "--noise-position", "-1"],
        ["simulate", "--out", "x.csv", "--counts-per-rev", "0"],
        ["simulate", "--out", "x.csv", "--duration", "abc"],
        ["simulate"],
    ],
)
def test_bad_options_exit_2(argv):
    with pytest.raises(SystemExit) as info:
        run(argv)
    assert info.value.code == 2


def test_sampled_controller_option(tmp_path, capsys):
    from rplik.cli import main

    out = tmp_path / "sampled.csv"
    argv = ["simulate", "--duration", "3", "--rate", "200", "--out", str(out)]
    assert main([*argv, "--controller-rate", "100"]) == 0
    assert load_encoder_log(out).attrs["controller_rate_Hz"] == 100.0
    assert main([*argv, "--controller-rate", "100", "--drive", "foc", "--force"]) == 2
    assert "drive='reduced'" in capsys.readouterr().err


def test_friction_and_effort_offsets_reach_the_log(tmp_path, capsys):
    """The plant's friction and the efforts' bias are what identify then finds (README)."""
    from rplik.cli import main

    base = ["simulate", "--trajectory", "excitation", "--duration", "2", "--rate", "200"]
    assert main([*base, "--out", str(tmp_path / "plain.csv")]) == 0
    plant = ["--friction-viscous", "0.5,20,15", "--friction-coulomb", "0.3,8,5"]
    argv = [*base, *plant, "--effort-offset", "0.1,3,-2", "--out", str(tmp_path / "f.csv")]
    assert main(argv) == 0
    plain, fric = load_encoder_log(tmp_path / "plain.csv"), load_encoder_log(tmp_path / "f.csv")
    qd2, diff = fric["qd2_m_s"].to_numpy(), (fric["f2_N"] - plain["f2_N"]).to_numpy()
    moving = np.abs(qd2) > 0.02
    expected = 20 * qd2 + 8 * np.sign(qd2) + 3  # viscous, Coulomb, offset of joint 2
    assert np.median(np.abs(diff - expected)[moving]) < 0.05  # N; the start-up transient aside
    assert main([*base, *plant, "--adapt", "rls", "--out", str(tmp_path / "a.csv")]) == 2
    assert "not available with --adapt" in capsys.readouterr().err
