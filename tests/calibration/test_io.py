"""Measurement files: rplik's layout round trip, the two real layouts, located errors."""

from __future__ import annotations

import numpy as np
import pytest

from rplik.calibration import CalibrationModel, random_configurations, simulate_measurements
from rplik.calibration.io import PoseColumns, load_measurements, save_measurements
from rplik.calibration.maps import TIAGO_MOCAP_FIGAROH, UR10_FIGAROH
from rplik.exceptions import DataFormatError, OutputExistsError

UR10_FILE = "figaroh_tiago_tx40/ur10_calibration/calibration.csv"
TIAGO_FILE = "figaroh_tiago_tx40/tiago/qualysis_base_hand_calibration.csv"


def test_rplik_layout_round_trip(tmp_path, rpp, ur10) -> None:  # type: ignore[no-untyped-def]
    model = CalibrationModel(ur10)
    q = random_configurations(ur10, 7, seed=1)
    meas = simulate_measurements(model, np.zeros(len(model.names)), q, "pose")
    path = save_measurements(meas, tmp_path / "m.csv", ur10)
    back = load_measurements(path, ur10)
    np.testing.assert_array_equal(back.q, meas.q)  # repr() of floats: exact
    np.testing.assert_array_equal(back.positions, meas.positions)
    np.testing.assert_allclose(back.rotations, meas.rotations, rtol=0, atol=1e-15)
    assert back.rows.tolist() == list(range(2, 9))  # file lines (the header is line 1)
    with pytest.raises(OutputExistsError):
        save_measurements(meas, path, ur10)
    rmodel = CalibrationModel(rpp)
    rmeas = simulate_measurements(
        rmodel, np.zeros(len(rmodel.names)), random_configurations(rpp, 3), "position"
    )
    header = save_measurements(rmeas, tmp_path / "r.csv", rpp).read_text().splitlines()[0]
    assert header == "theta1_rad,d2_m,d3_m,p1x_m,p1y_m,p1z_m"


@pytest.mark.realdata
def test_the_real_files_load_through_their_maps(realdata, ur10, tiago) -> None:  # type: ignore[no-untyped-def]
    m = load_measurements(realdata / UR10_FILE, ur10, columns=UR10_FIGAROH)
    assert (m.n_poses, m.kinds, m.n_markers) == (23, ("pose",), 1)
    assert m.q[0, 0] == pytest.approx(1.589200496673584)
    t = load_measurements(realdata / TIAGO_FILE, tiago, columns=TIAGO_MOCAP_FIGAROH)
    assert (t.n_poses, t.kinds, t.n_markers) == (34, ("position",), 3)
    assert t.q[:, 0].min() > 0.0  # the prismatic torso, m
    # the three points are one rigid body: their distances agree to 0.2 micrometre
    d = np.linalg.norm(t.positions[:, 0] - t.positions[:, 1], axis=1)
    assert np.ptp(d) < 2e-7


@pytest.mark.realdata
def test_mismatched_joints_name_the_file_and_the_columns(realdata, ur10, tiago, panda) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(DataFormatError) as err:
        load_measurements(realdata / TIAGO_FILE, ur10, columns=TIAGO_MOCAP_FIGAROH)
    text = str(err.value)
    assert "qualysis_base_hand_calibration.csv: its joint columns do not match" in text
    assert "the file has 8 (torso_lift_joint, arm_1_joint" in text and "the model 6 joints" in text
    with pytest.raises(
        DataFormatError, match=r"the model 7 joints \(q1, .*\); no column for q1, q2"
    ):
        load_measurements(realdata / UR10_FILE, panda, columns=UR10_FIGAROH)


def test_located_value_errors(tmp_path, ur10) -> None:  # type: ignore[no-untyped-def]
    names = ur10.joint_names
    head = ",".join([f"{n}_rad" for n in names] + ["p1x_m", "p1y_m", "p1z_m"])
    good = ",".join(["0.1"] * 9)
    f = tmp_path / "bad.csv"
    f.write_text(f"{head}\n{good}\n0.1,0.2,abc,0.1,0.1,0.1,1,2,3\n{good}\n")
    with pytest.raises(DataFormatError) as err:
        load_measurements(f, ur10)
    assert err.value.problems == [f"{f}, line 3, column 'elbow_joint_rad': 'abc' is not a number"]
    f.write_text(f"{head},tilt_rad\n{good},0\n")
    with pytest.raises(DataFormatError, match=r"unknown column\(s\) tilt_rad: not a joint of the"):
        load_measurements(f, ur10)
    f.write_text(head.replace("wrist_3_joint_rad", "wrist3_rad") + f"\n{good}\n")
    with pytest.raises(
        DataFormatError, match=r"the file has 6 .*wrist3_rad.*no column for wrist_3_joint"
    ):
        load_measurements(f, ur10)
    with pytest.raises(DataFormatError, match="Cannot read the measurement file"):
        load_measurements(tmp_path / "none.csv", ur10)


def test_a_duplicate_column_must_be_a_copy(tmp_path, ur10) -> None:  # type: ignore[no-untyped-def]
    cmap = PoseColumns(markers=[("x1", "y1", "z1")], duplicates={"x2": "x1"}, name="dup")
    names = ",".join(ur10.joint_names)
    f = tmp_path / "d.csv"
    f.write_text(f"{names},x1,y1,z1,x2\n0,0,0,0,0,0,1,2,3,1\n0,0,0,0,0,0,1,2,3,1.5\n")
    with pytest.raises(DataFormatError) as err:
        load_measurements(f, ur10, columns=cmap)
    assert err.value.problems == [
        f"{f}, line 3: column 'x2' (1.5) differs from 'x1' (1.0); the layout 'dup' reads it as a copy"
    ]
