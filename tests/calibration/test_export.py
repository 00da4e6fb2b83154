"""The calibrated URDF: Pinocchio loads it back to the calibrated forward kinematics."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

from rplik.calibration import (
    CalibrationModel,
    calibrate,
    random_configurations,
    random_errors,
    simulate_measurements,
)
from rplik.calibration.export import write_calibrated_urdf
from rplik.exceptions import OutputExistsError
from rplik.robots import SerialManipulator
from tests.calibration.conftest import structural

MARKERS = np.array([[0.05, 0.0, 0.1], [0.0, 0.06, 0.12], [0.04, 0.05, 0.15]])


@pytest.mark.parametrize(
    ("name", "measure", "markers"),
    [
        ("ur10", "pose", None),
        ("panda", "pose", None),
        ("rpp", "position", None),
        ("tiago", "position", MARKERS),
    ],
)
def test_the_exported_urdf_has_the_calibrated_kinematics(
    request, tmp_path, name, measure, markers
) -> None:  # type: ignore[no-untyped-def]
    robot = request.getfixturevalue(name)
    model = CalibrationModel(robot, markers=markers)
    ident = structural(model, robot, measure)
    truth = random_errors(model, ident.kept, length=5e-3, angle=1e-2, seed=2)
    truth[model.index("base.z")] += 0.5  # the robot on a pedestal, seen from elsewhere
    q = random_configurations(robot, 40, seed=1)
    res = calibrate(robot, simulate_measurements(model, truth, q, measure))
    out = write_calibrated_urdf(res, tmp_path / f"{name}.urdf")
    with pytest.raises(OutputExistsError):
        write_calibrated_urdf(res, out)
    back = SerialManipulator.from_urdf(
        out, locked_joints=robot.locked_joints or None, inertia="warn"
    )
    qt = random_configurations(robot, 20, seed=7)
    if measure == "pose":  # from points alone the tool's orientation is not determined
        np.testing.assert_allclose(back.pose(qt), model.tool_pose(truth, qt), rtol=0, atol=1e-9)
    data = back.model.createData()
    truth_points = model.marker_points(truth, qt)
    for i in range(model.n_markers):
        fid = back.model.getFrameId(f"marker{i + 1}")
        for k in range(len(qt)):
            pin.framesForwardKinematics(back.model, data, qt[k])
            np.testing.assert_allclose(data.oMf[fid].translation, truth_points[k, i], atol=1e-9)


def test_only_the_joint_origins_change(ur10, tmp_path) -> None:  # type: ignore[no-untyped-def]
    model = CalibrationModel(ur10)
    ident = structural(model, ur10, "pose")
    truth = random_errors(model, ident.kept, seed=3)
    res = calibrate(
        ur10, simulate_measurements(model, truth, random_configurations(ur10, 30), "pose")
    )
    out = write_calibrated_urdf(res, tmp_path / "ur10.urdf")
    src, new = ET.parse(ur10.urdf_path).getroot(), ET.parse(out).getroot()
    assert len(src.findall(".//visual")) == len(new.findall(".//visual")) > 0
    old_j = {j.get("name"): j for j in src.findall("joint")}
    new_j = {j.get("name"): j for j in new.findall("joint")}
    assert set(new_j) - set(old_j) == {"measurement_frame_to_world", "tool_joint", "marker1_joint"}
    for name, joint in old_j.items():
        same = ET.tostring(joint.find("origin")) == ET.tostring(new_j[name].find("origin"))
        assert same == (name not in ur10.joint_names), name
    for a, b in zip(src.iter("axis"), new.iter("axis"), strict=True):
        assert a.attrib == b.attrib
