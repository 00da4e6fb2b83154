"""Whole-robot identification on the real Panda and KUKA KR300 logs (tables with ``-s``)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from rplik.datasets import load_encoder_log
from rplik.datasets.maps import KUKA_KR300_WEIGAND2021, PANDA_GAZ2019
from rplik.exceptions import RplikWarning
from rplik.identification.consistent import check_physical, identify_consistent
from rplik.identification.robot import identify_robot, validate_robot
from rplik.identification.robot_log import log_from_frame
from rplik.identification.robot_report import error_table
from rplik.robots import SerialManipulator
from rplik.robots.tables import KR300_BASE, KR300_GEAR_RATIOS, kr300_dh
from rplik.robots.urdf import write_urdf
from tests.robots.conftest import PANDA_FINGERS

pytestmark = [pytest.mark.realdata, pytest.mark.slow]


def _load(path, column_map):  # type: ignore[no-untyped-def]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # irregular sampling is reported, and handled here
        return load_encoder_log(path, column_map=column_map)


def test_panda_first_half_identifies_second_half(realdata, tmp_path) -> None:  # type: ignore[no-untyped-def]
    df = _load(realdata / "franka_panda_gaz2019" / "panda_exciting_traj1.csv", PANDA_GAZ2019)
    robot = SerialManipulator.from_urdf("panda", locked_joints=PANDA_FINGERS)
    first, second = log_from_frame(df, 7).halves()
    # The baseline recipe: 20 Hz low-pass, no parallel filter, ordinary LS.
    with pytest.warns(RplikWarning, match="Physically impossible estimate: FV6 = -0.048"):
        base = identify_robot(robot, first, cutoff_hz=20.0, decimate=1, weighting="none")
    res = identify_robot(robot, first)  # rplik's default: 10 Hz, parallel filter + /10, WLS
    with pytest.warns(RplikWarning, match="not physical.*ZZ7"):
        cons = identify_consistent(res)
    rows = {
        "20Hz OLS": validate_robot(base, second).rel_error,
        "rplik LS": validate_robot(res, second).rel_error,
        "consistent": validate_robot(res, second, beta=cons.beta).rel_error,
    }
    print()
    print(error_table([f"j{j}" for j in range(1, 8)], rows, "Panda, validation on 2nd half"))
    print(f"consistency: LS cost +{100 * cons.cost_increase:.1f} % on the identification half")
    assert rows["rplik LS"].mean() < 0.16
    assert rows["consistent"].mean() <= 1.10 * rows["rplik LS"].mean()
    assert check_physical(cons.robot, cons.theta) == []
    # The consistent URDF loads back to the same link torques.
    back = SerialManipulator.from_urdf(write_urdf(cons.robot, tmp_path / "panda_consistent.urdf"))
    q, qd = first.q[::500], first.q[::500] * 0.3
    np.testing.assert_allclose(
        back.inverse_dynamics(q, qd, qd),
        cons.robot.inverse_dynamics(q, qd, qd) - cons.robot.friction(qd),
        atol=1e-9,
    )


def test_kr300_identified_on_a_validated_on_b_and_c(realdata) -> None:  # type: ignore[no-untyped-def]
    folder = realdata / "kuka_kr300_weigand2021"
    frames = {k: _load(folder / f"kr300_traj_{k}.csv", KUKA_KR300_WEIGAND2021) for k in "ABC"}
    reduction = np.diag(KR300_GEAR_RATIOS)
    rows_dh, links = kr300_dh()
    robot = SerialManipulator.from_dh(rows_dh, links=links, base=KR300_BASE, reduction=reduction)
    logs = {k: log_from_frame(f, 6, torque="tau_m", reduction=reduction) for k, f in frames.items()}
    res = identify_robot(robot, logs["A"], cutoff_hz=10.0, decimate=2)
    # Ten seconds for 54 base parameters: the physical constraints regularise the fit.
    cons = identify_consistent(res, warn=False)
    assert check_physical(cons.robot, cons.theta) == []
    print()
    for k in "BC":
        tau_m = frames[k][[f"tau_m{j}_Nm" for j in range(1, 7)]].to_numpy()
        ff = frames[k][[f"tau{j}_ff_Nm" for j in range(1, 7)]].to_numpy()
        authors = np.linalg.norm(tau_m - ff, axis=0) / np.linalg.norm(tau_m, axis=0)
        ours = validate_robot(res, logs[k]).rel_error
        consistent = validate_robot(res, logs[k], beta=cons.beta).rel_error
        rows = {"rplik LS": ours, "consistent": consistent, "tau_ff": authors}
        title = f"KR300, identified on A, validated on {k}"
        print(error_table([f"A{j}" for j in range(1, 7)], rows, title))
        assert ours.mean() < authors.mean()
        assert np.all(consistent < authors)
    print(f"consistency: LS cost +{100 * cons.cost_increase:.1f} % on trajectory A")


def test_tx40_motor_side_logs_are_read(realdata) -> None:  # type: ignore[no-untyped-def]
    from rplik.datasets.robot_maps import load_tx40_figaroh

    df = load_tx40_figaroh(realdata / "figaroh_tiago_tx40" / "staubli_tx40")
    assert len(df) == 45000 and df.index[1] == pytest.approx(2e-4)
    # The first sample is the home pose: every joint at zero after R^-1 and the offsets.
    np.testing.assert_allclose(df.iloc[0][[f"q{j}_rad" for j in range(1, 7)]], 0.0, atol=1e-3)
    assert df.attrs["robot_params"]["fv"][0] == 8.05
    red = np.array(df.attrs["reduction"])
    q = df[[f"q{j}_rad" for j in range(1, 7)]].to_numpy()[::5000]
    qm = df[[f"qm{j}_rad" for j in range(1, 7)]].to_numpy()[::5000]
    np.testing.assert_allclose(
        q @ red.T - np.array([0, -np.pi / 2 * 32, np.pi / 2 * 45, 0, 0, 0]), qm, atol=1e-9
    )


def test_tx40_motor_side_coupled_wrist_identification(realdata) -> None:  # type: ignore[no-untyped-def]
    from rplik.datasets.robot_maps import load_tx40_figaroh
    from rplik.identification.robot_log import RobotLog
    from rplik.robots.tables import tx40_mdh

    df = load_tx40_figaroh(realdata / "figaroh_tiago_tx40" / "staubli_tx40")
    red = np.array(df.attrs["reduction"])
    q = df[[f"q{j}_rad" for j in range(1, 7)]].to_numpy()
    motor = df[[f"i{j}_A" for j in range(1, 7)]].to_numpy()
    # Joint-side efforts R^T i (FIGAROH's scaling; the torque constant is not given).
    first, second = RobotLog(df.index.to_numpy(), q, motor @ red, source="tx40").halves()
    robot = SerialManipulator.from_dh(
        tx40_mdh(), "modified", reduction=red, friction="viscous+coulomb+offset+armature"
    )
    res = identify_robot(robot, first, cutoff_hz=20.0, decimate=20)
    val = validate_robot(res, second).rel_error
    print()
    print(error_table([f"j{j}" for j in range(1, 7)], {"rplik LS": val}, "TX40, 2nd half"))
    prior = df.attrs["robot_params"]
    n = np.diag(red)
    ours = {
        "fv": [res.params[f"FV{j}"] * n[j - 1] ** 2 for j in range(1, 7)],
        "fs": [res.params[f"FC{j}"] * abs(n[j - 1]) for j in range(1, 7)],
    }
    print("joint-side friction: rplik (motor-side estimate x N^2 or |N|) beside the YAML prior")
    for key in ("fv", "fs"):
        print(f"{key} rplik " + " ".join(f"{v:7.3f}" for v in ours[key]))
        print(f"{key} prior " + " ".join(f"{v:7.3f}" for v in prior[key]))
    assert val.mean() < 0.4
    np.testing.assert_allclose(ours["fv"], prior["fv"], rtol=0.35)
    np.testing.assert_allclose(ours["fs"][:5], prior["fs"][:5], rtol=0.35)
