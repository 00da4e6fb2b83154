"""``rplik identify LOG --model urdf:FILE|dh:FILE.yaml`` end to end on simulated logs."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
import yaml

import rplik.cli
from rplik.datasets import save_encoder_log
from rplik.robots import SerialManipulator
from rplik.robots.tables import panda_dh
from tests.robots.test_identify import fourier


def write_log(robot: SerialManipulator, path, seed: int):  # type: ignore[no-untyped-def]
    t = np.arange(3000) * 2e-3
    q, qd, qdd = fourier(t, robot.n_joints, seed)
    tau = robot.inverse_dynamics(q, qd, qdd) + 0.01 * np.random.default_rng(seed).normal(
        size=q.shape
    )
    cols = {"t_s": t}
    cols.update({f"q{j + 1}_rad": q[:, j] for j in range(robot.n_joints)})
    cols.update({f"tau{j + 1}_Nm": tau[:, j] for j in range(robot.n_joints)})
    return save_encoder_log(pd.DataFrame(cols).set_index("t_s"), path)


@pytest.fixture(scope="module")
def panda_yaml(tmp_path_factory):  # type: ignore[no-untyped-def]
    path = tmp_path_factory.mktemp("dh") / "panda.yaml"
    rows = [
        {k: (float(v) if k not in ("type", "name") else v) for k, v in r.items()}
        for r in panda_dh()
    ]
    path.write_text(yaml.safe_dump({"convention": "modified", "joints": rows}))
    return path


@pytest.mark.slow
def test_dh_model_identifies_and_writes_outputs(panda_yaml, tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    robot = SerialManipulator.from_urdf(
        "panda",
        locked_joints={"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0},
        drive_parameters=np.r_[np.full(7, 0.5), np.full(7, 0.3), np.zeros(7)],
    )
    a, b = write_log(robot, tmp_path / "a.csv", 1), write_log(robot, tmp_path / "b.csv", 2)
    out = tmp_path / "out"
    rc = rplik.cli.main(
        ["identify", str(a), "--model", f"dh:{panda_yaml}", "--validate", str(b),
         "--decimate", "4", "--out", str(out)]
    )  # fmt: skip
    text = capsys.readouterr().out
    assert rc == 0
    assert "64 base parameters" in text and "ZZ1R" in text and "validation" in text
    info = json.loads((out / "identification.json").read_text())
    assert info["settings"]["base_parameters"]["ZZ1R"].startswith("ZZ1 +")
    assert np.median(info["validation"]["rel_error"]) < 0.02
    assert (out / "parameters.csv").is_file() and (out / "torques.png").stat().st_size > 0


def test_bad_model_specs_are_named(panda_yaml, tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    robot = SerialManipulator.from_dh(panda_dh(), "modified")
    log = write_log(robot, tmp_path / "a.csv", 1)
    bad = tmp_path / "bad.yaml"
    bad.write_text("joints: [[0, 0, 0.3, 0, R]]\nlinkz: []\n")
    assert rplik.cli.main(["identify", str(log), "--model", f"dh:{bad}"]) == 2
    assert "bad.yaml" in capsys.readouterr().err
    # The log has 7 joints, the UR5 6: the extra column is named.
    assert rplik.cli.main(["identify", str(log), "--model", "urdf:ur5"]) == 2
    assert "q7_rad" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        rplik.cli.main(["identify", str(log), "--model", "nonsense"])
