"""``rplik calibrate MEAS.csv --model ...`` end to end: outputs, and located errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

import rplik.cli
from rplik.calibration import (
    CalibrationModel,
    random_configurations,
    random_errors,
    simulate_measurements,
)
from rplik.calibration.io import save_measurements
from rplik.robots import SerialManipulator
from tests.calibration.conftest import structural

UR10_FILE = "figaroh_tiago_tx40/ur10_calibration/calibration.csv"


@pytest.fixture(scope="module")
def ur10_file(tmp_path_factory, ur10):  # type: ignore[no-untyped-def]
    """25 simulated camera poses of a UR10 with known errors, in rplik's layout."""
    model = CalibrationModel(ur10)
    ident = structural(model, ur10, "pose")
    truth = random_errors(model, ident.kept, seed=1)
    truth[model.index("base.z")] += 0.9
    q = random_configurations(ur10, 25, seed=2)
    noise = {"position": 1e-4, "orientation": 1e-4}
    meas = simulate_measurements(model, truth, q, "pose", noise=noise, seed=3)
    path = save_measurements(meas, tmp_path_factory.mktemp("meas") / "poses.csv", ur10)
    return path, model, truth


def test_calibrate_writes_its_files(ur10_file, tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    path, model, truth = ur10_file
    out = tmp_path / "out"
    words = ["calibrate", str(path), "--model", "urdf:ur10", "--folds", "0", "--out", str(out),
             "--sigma-position", "0.1", "--sigma-orientation", "0.1"]  # fmt: skip
    assert rplik.cli.main(words) == 0
    text = capsys.readouterr().out
    assert "30 identifiable parameters" in text and "tool.ry: confounded" in text
    assert sorted(p.name for p in out.iterdir()) == [
        "calibrated.urdf", "calibration.json", "parameters.csv", "residuals.png"
    ]  # fmt: skip
    doc = json.loads((out / "calibration.json").read_text())
    assert "cross_validation" not in doc
    fit = doc["fit"]["position_error_mm"]
    assert fit["after"]["mean"] < 0.3 < fit["before"]["mean"]  # 0.1 mm noise per coordinate
    params = {p["name"]: p for p in doc["parameters"]}
    assert len(params) == 30 and params["elbow_joint.offset"]["std"] > 0
    assert doc["identifiability"]["tolerance"] == 1e-8
    back = SerialManipulator.from_urdf(out / "calibrated.urdf")
    q = random_configurations(back, 5, seed=9)
    np.testing.assert_allclose(
        back.pose(q)[:, :3, 3], model.tool_pose(truth, q)[:, :3, 3], atol=1e-3
    )
    assert rplik.cli.main(words) == 2  # the outputs exist: refused without --force
    assert "would overwrite" in capsys.readouterr().err


def test_errors_name_the_file_column_or_parameter(ur10_file, tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    path, _, _ = ur10_file
    base = ["calibrate", str(path), "--folds", "0"]
    lock = "?lock=head_1_joint,head_2_joint,wheel_left_joint,wheel_right_joint"
    assert rplik.cli.main([*base, "--model", f"urdf:tiago_no_hand{lock}"]) == 2
    err = capsys.readouterr().err
    assert "poses.csv: its joint columns do not match the model 'tiago_no_hand'" in err
    assert "no column for torso_lift_joint, arm_1_joint" in err
    words = [
        *base,
        "--model",
        "urdf:ur10",
        "--measure",
        "position",
        "--unknowns",
        "joints,base,tool.rx",
    ]
    assert rplik.cli.main(words) == 2
    err = capsys.readouterr().err
    assert "The parameter 'tool.rx' was asked for" in err and "no effect" in err
    assert rplik.cli.main([*base, "--model", "urdf:ur10", "--measure", "plane"]) == 2
    assert "measure='plane' needs planes, which the data lack" in capsys.readouterr().err


@pytest.mark.slow
def test_cross_validation_in_the_json(ur10_file, tmp_path) -> None:  # type: ignore[no-untyped-def]
    path, _, _ = ur10_file
    out = tmp_path / "cv"
    words = ["calibrate", str(path), "--model", "urdf:ur10", "--folds", "3", "--fold-seeds", "0",
             "4", "--sigma-position", "0.1", "--sigma-orientation", "0.1", "--out", str(out)]  # fmt: skip
    assert rplik.cli.main(words) == 0
    cv = json.loads((out / "calibration.json").read_text())["cross_validation"]
    assert cv["folds"] == 3 and cv["seeds"] == [0, 4] and len(cv["splits"]) == 2
    for key in ("position_error_mm", "orientation_error_deg"):
        assert set(cv[key]) == {"before", "after"}
        assert {"mean", "rms", "per_seed"} <= set(cv[key]["after"])
        assert cv[key]["after"]["mean"] < 0.3 * cv[key]["before"]["mean"]
    assert len(cv["poses"]) == 25


@pytest.mark.realdata
@pytest.mark.slow
def test_the_real_ur10_file(realdata, tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "ur10"
    words = ["calibrate", str(realdata / UR10_FILE), "--model", "urdf:ur10", "--column-map",
             "ur10-figaroh", "--measure", "pose", "--folds", "5", "--out", str(out)]  # fmt: skip
    assert rplik.cli.main(words) == 0
    doc = json.loads((out / "calibration.json").read_text())
    cv = doc["cross_validation"]
    assert [len(f) for f in cv["splits"][0]] == [5, 5, 5, 4, 4]
    assert cv["position_error_mm"]["after"]["mean"] < 4.0
    assert cv["orientation_error_deg"]["after"]["mean"] < 0.40
