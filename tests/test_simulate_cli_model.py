"""``rplik simulate --model urdf:FILE?lock=...|dh:FILE.yaml``: any serial robot on the command line.

The model is read by the parser ``rplik identify --model`` uses; the log written is the
robot's, and it reads back through the loader and ``rplik identify --model`` itself.
"""

from __future__ import annotations

import argparse

import numpy as np
import pytest

pytest.importorskip("pinocchio")

import rplik.cli
from rplik.cli import simulate as cli
from rplik.datasets import load_encoder_log
from rplik.robots import SerialManipulator

LOCK = "panda_finger_joint1,panda_finger_joint2"


def run(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="rplik")
    sub = parser.add_subparsers(dest="command", required=True)
    cli.register(sub)
    args = parser.parse_args(argv)
    return int(args.func(args))


@pytest.fixture(scope="module")
def panda_urdf() -> str:
    """The Panda's URDF file of example-robot-data, as a path on disk."""
    path = SerialManipulator.from_urdf("panda", locked_joints=dict.fromkeys(LOCK.split(","), 0.0))
    return str(path.urdf_path)


@pytest.mark.slow  # about 10 s: the Panda simulated, then identified by rplik identify
def test_a_urdf_file_is_simulated_and_its_log_reads_back(panda_urdf, tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "panda.csv"
    spec = f"urdf:{panda_urdf}?lock={LOCK}"
    argv = ["simulate", "--model", spec, "--trajectory", "excitation", "--duration", "0.4"]
    argv += ["--controller-rate", "1000", "--seed", "3", "--out", str(out)]
    assert run(argv) == 0
    printed = capsys.readouterr().out
    assert "7 joints" in printed and "q7" in printed
    df = load_encoder_log(out)
    assert len(df) == 401
    assert [f"q{j}_rad" for j in range(1, 8)] == [
        c for c in df.columns if c.endswith("_rad") and "_ref" not in c
    ]
    assert df.attrs["model"] == spec
    assert df.attrs["robot"].startswith("panda (7 joints")
    # the reference it followed is the seeded Fourier series inside the joint ranges
    robot = SerialManipulator.from_urdf(
        panda_urdf, locked_joints=dict.fromkeys(LOCK.split(","), 0.0)
    )
    from rplik.simulate import fourier_reference

    q_ref, _, _ = fourier_reference(robot, df.index.to_numpy(), seed=0)
    refs = df[[f"q{j}_ref_rad" for j in range(1, 8)]].to_numpy()
    np.testing.assert_allclose(refs, q_ref, rtol=0, atol=1e-12)
    q = df[[f"q{j}_rad" for j in range(1, 8)]].to_numpy()
    assert np.abs(q - q_ref).max() < 5e-3  # the loop tracked it
    # the written log is one that rplik identify --model reads
    code = rplik.cli.main(["identify", str(out), "--model", spec, "--decimate", "1"])
    assert code == 0, capsys.readouterr().err


DH_ARM = """\
convention: standard
friction: [viscous]
joints:
  - {a: 0.0, alpha: -1.5707963267948966, d: 0.4, theta: 0.0, type: R, name: yaw, qlim: [-2.0, 2.0]}
  - {a: 0.5, alpha: 0.0, d: 0.0, theta: 0.0, type: R, name: pitch, qlim: [-1.0, 1.0]}
links:
  - {mass: 4.0, com: [0.0, 0.1, 0.0], inertia: [[0.05, 0, 0], [0, 0.04, 0], [0, 0, 0.05]]}
  - {mass: 2.0, com: [-0.25, 0.0, 0.0], inertia: [[0.01, 0, 0], [0, 0.05, 0], [0, 0, 0.05]]}
"""


def test_a_dh_file_of_two_joints_is_simulated(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "arm.yaml"
    path.write_text(DH_ARM)
    out = tmp_path / "dh.csv"
    argv = ["simulate", "--model", f"dh:{path}", "--trajectory", "excitation", "--duration", "0.5"]
    assert run([*argv, "--controller-rate", "1000", "--out", str(out)]) == 0
    assert "2 joints" in capsys.readouterr().out
    df = load_encoder_log(out)
    assert df.shape[0] == 501
    assert {"q1_rad", "q2_rad", "tau2_Nm"} <= set(df.columns) and "q3_rad" not in df.columns


def test_rpp_only_options_and_bad_models_are_refused(panda_urdf, tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    spec = f"urdf:{panda_urdf}?lock={LOCK}"
    out = str(tmp_path / "x.csv")
    code = rplik.cli.main(
        ["simulate", "--model", spec, "--friction-viscous", "1,1,1", "--out", out]
    )
    assert code == 2
    assert "--friction-viscous act on the RPP arm" in capsys.readouterr().err
    code = rplik.cli.main(["simulate", "--model", spec, "--out", out])  # helix is the RPP arm's
    assert code == 2
    assert "--trajectory helix is the RPP arm's" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        rplik.cli.main(["simulate", "--model", "nonsense", "--out", out])
    assert "invalid choice: 'nonsense'" in capsys.readouterr().err
