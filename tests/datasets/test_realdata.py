"""The shared real logs load unedited through column maps (skipped when the folder is absent)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from rplik.datasets import load_encoder_log
from rplik.datasets.maps import KUKA_KR300_WEIGAND2021, PANDA_GAZ2019, TIAGO_FIGAROH
from rplik.exceptions import DataFormatWarning

pytestmark = pytest.mark.realdata


def test_panda(realdata):
    path = realdata / "franka_panda_gaz2019" / "panda_exciting_traj1.csv"
    with pytest.warns(DataFormatWarning, match="irregular sampling"):
        df = load_encoder_log(path, column_map=PANDA_GAZ2019)
    assert df.shape == (20544, 21)
    raw = pd.read_csv(path)
    np.testing.assert_array_equal(df.index, raw["t"])
    np.testing.assert_array_equal(df["q7_rad"], raw["q7"])
    np.testing.assert_array_equal(df["tau4_Nm"], raw["tau4"])
    assert df.index[-1] == pytest.approx(20.999, abs=1e-3)  # README: t = 0 ... 20.999 s
    assert df.attrs["robot"] == "Franka Emika Panda"


@pytest.mark.parametrize("traj", ["A", "B", "C"])
def test_kuka_kr300(realdata, traj):
    path = realdata / "kuka_kr300_weigand2021" / f"kr300_traj_{traj}.csv"
    df = load_encoder_log(path, column_map=KUKA_KR300_WEIGAND2021)
    raw = pd.read_csv(path)
    assert len(df) == 2501
    # 55 columns: t, 6 ignored act_torque_rel, 6 ignored empty secondary channels (4-6).
    assert df.shape[1] == 55 - 1 - 6 - 6
    np.testing.assert_allclose(df["q2_rad"], np.deg2rad(raw["act_pos_mot_deg_2"]), rtol=1e-15)
    np.testing.assert_allclose(df["qd1_sec_rad_s"], np.deg2rad(raw["act_vel_se_deg_per_s_1"]))
    np.testing.assert_array_equal(df["tau_m3_Nm"], raw["act_torque_abs_nm_3"])
    assert df.attrs["joints"][1]["gear_ratio"] == 256.857
    dt = np.diff(df.index.to_numpy())
    assert np.allclose(dt, 0.004, atol=1e-6)


def test_tiago_three_files(realdata):
    folder = realdata / "figaroh_tiago_tx40" / "tiago"
    files = [folder / f"tiago_{k}.csv" for k in ("position", "velocity", "effort")]
    with pytest.warns(DataFormatWarning, match="irregular sampling"):
        df = load_encoder_log(files, column_map=TIAGO_FIGAROH)
    assert len(df) == 8022
    assert {"q1_m", "qd1_m_s", "f1_N", "q8_rad", "qd8_rad_s", "tau8_Nm"} <= set(df.columns)
    dt = np.diff(df.index.to_numpy())
    assert 0.0075 < dt.min() and dt.max() < 0.0125  # README: 7.7-12.3 ms
    # Torso is prismatic: 0.014 ... 0.332 m according to the README.
    assert 0.0 < df["q1_m"].min() and df["q1_m"].max() < 0.34
    eff = pd.read_csv(files[2])
    np.testing.assert_allclose(df["tau2_Nm"], 100 * 0.136 * eff["- arm_1_joint_effort"])
    np.testing.assert_allclose(df["tau8_Nm"], 336 * -0.0613 * eff["- arm_7_joint_effort"])
