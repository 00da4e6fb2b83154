"""The real UR10 and TIAGo calibration data of the FIGAROH examples (tables with ``-s``)."""

from __future__ import annotations

import numpy as np
import pytest

from rplik.calibration import calibrate
from rplik.calibration.io import load_measurements
from rplik.calibration.maps import TIAGO_MOCAP_FIGAROH, UR10_FIGAROH
from rplik.calibration.validation import cross_validate

pytestmark = [pytest.mark.realdata, pytest.mark.slow]

UR10_FILE = "figaroh_tiago_tx40/ur10_calibration/calibration.csv"
TIAGO_FILE = "figaroh_tiago_tx40/tiago/qualysis_base_hand_calibration.csv"


def _line(label: str, summary: dict, key: str) -> str:
    b, a = summary[key]["before"], summary[key]["after"]
    return (
        f"{label} {key}: before mean {b['mean']:.3f} rms {b['rms']:.3f}; "
        f"after mean {a['mean']:.3f} rms {a['rms']:.3f}"
    )


def test_ur10_reaches_the_noise_floor_held_out(realdata, ur10) -> None:  # type: ignore[no-untyped-def]
    """5-fold cross-validation, fold seeds 0-2: the mean held-out errors are below 4.0 mm and
    0.40 deg (the data's noise floor is near 3.7 mm and 0.38 deg); registration alone of the
    example-robot-data UR10, whose geometry is the CB-series UR10's while the data come from
    a UR10e, leaves 12 mm."""
    meas = load_measurements(realdata / UR10_FILE, ur10, columns=UR10_FIGAROH)
    cv = cross_validate(ur10, meas, folds=5, seeds=(0, 1, 2), unknowns=("joints", "base", "tool"))
    s = cv.summary()
    print("\n" + _line("UR10", s, "position_error_mm"))
    print(_line("UR10", s, "orientation_error_deg"))
    assert [len(p) for p in cv.splits[0]] == [5, 5, 5, 4, 4]
    assert s["position_error_mm"]["after"]["mean"] < 4.0
    assert s["orientation_error_deg"]["after"]["mean"] < 0.40
    assert s["position_error_mm"]["before"]["mean"] > 10.0
    assert len(cv.results[0].identifiability.kept) == 30


def test_the_orientation_columns_are_roll_pitch_yaw(realdata, ur10) -> None:  # type: ignore[no-untyped-def]
    """Read as URDF roll-pitch-yaw (the map's reading), the camera orientations fit the
    registered nominal robot to 0.44 deg; read as rotation vectors, to 56 deg."""
    import pinocchio as pin

    from rplik.calibration import Measurements

    meas = load_measurements(realdata / UR10_FILE, ur10, columns=UR10_FIGAROH)
    rpy = np.array([pin.rpy.matrixToRpy(r) for r in meas.rotations])
    as_vector = np.array([pin.exp3(v) for v in rpy])
    other = Measurements(meas.q, meas.joint_names, positions=meas.positions, rotations=as_vector)
    mean_deg = {}
    for name, data in (("rpy", meas), ("rotation vector", other)):
        res = calibrate(ur10, data, unknowns=("base", "tool"))
        mean_deg[name] = float(np.degrees(np.mean(res.errors()[1])))
    print(f"\nregistration's mean orientation error (deg): {mean_deg}")
    assert mean_deg["rpy"] < 0.5 and mean_deg["rotation vector"] > 10


def test_the_data_are_a_ur10e(realdata, ur10) -> None:  # type: ignore[no-untyped-def]
    """Registration alone (nominal joints, the base and camera frames fitted) of the UR10e's
    DH table leaves 4 mm held out where the CB-series UR10 of example-robot-data leaves 12 mm:
    the data were taken on a UR10e. Calibrating every joint parameter of either model gives
    the same held-out errors (the "origin" convention represents both exactly)."""
    from rplik.robots import SerialManipulator
    from rplik.robots.tables import ur10e_dh

    ur10e = SerialManipulator.from_dh(ur10e_dh())
    meas = load_measurements(realdata / UR10_FILE, ur10e, columns=UR10_FIGAROH)
    words = ("joints", "base", "tool")
    e = cross_validate(ur10e, meas, seeds=(0,), unknowns=words, convention="origin").summary()
    u = cross_validate(ur10, meas, seeds=(0,), unknowns=words).summary()
    print("\n" + _line("UR10e", e, "position_error_mm"))
    print(_line("UR10 ", u, "position_error_mm"))
    assert (
        e["position_error_mm"]["before"]["mean"]
        < 4.5
        < 10
        < u["position_error_mm"]["before"]["mean"]
    )
    assert e["position_error_mm"]["after"]["mean"] == pytest.approx(
        u["position_error_mm"]["after"]["mean"], rel=1e-3
    )


def test_tiago_outlier_is_found_by_the_robust_loss(realdata, tiago) -> None:  # type: ignore[no-untyped-def]
    """The pose of line 13 stands out: held out, one of its points is off by 10 to 14 mm in
    every model (frames only, joint offsets, every joint parameter), among the three worst
    poses of each; the Cauchy loss flags it (and it alone) in the joint-offset calibration of
    all the poses."""
    meas = load_measurements(realdata / TIAGO_FILE, tiago, columns=TIAGO_MOCAP_FIGAROH)
    words = ("offsets", "base", "markers")
    robust = calibrate(tiago, meas, unknowns=words, loss="cauchy")
    assert robust.outliers == (13,)
    k = int(np.flatnonzero(meas.rows == 13)[0])
    worst, rank = {}, {}
    for level in ("offsets", "joints"):
        cv = cross_validate(tiago, meas, folds=5, seeds=(0,), unknowns=(level, "base", "markers"))
        s = cv.summary()
        print("\n" + _line(f"TIAGo {level}", s, "position_error_mm"))
        for name, when in (("frames", "before"), (level, "after")):
            per_pose = 1e3 * np.nanmax(cv.position[when][0], axis=1)  # the worst point
            worst[name] = round(float(per_pose[k]), 2)
            rank[name] = int(np.sum(per_pose > per_pose[k])) + 1
    print(f"line 13, largest held-out point error (mm): {worst}, its rank among poses: {rank}")
    assert all(v > 9.5 for v in worst.values())
    assert all(r <= 3 for r in rank.values())
