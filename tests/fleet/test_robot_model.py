"""A whole-robot model (``dh:`` spec, rplik.identification.identify_robot) over a fleet."""

from __future__ import annotations

import pandas as pd
import pytest
import yaml

pytest.importorskip("pinocchio")

from rplik.fleet import fleet_outliers, identify_many


@pytest.fixture(scope="module")
def rpp_yaml(tmp_path_factory):
    """The RPP arm as a standard-DH table (rplik.robots.tables.rpp_dh)."""
    from rplik.manipulator import CylindricalManipulator
    from rplik.robots.tables import rpp_dh

    rows, _ = rpp_dh(CylindricalManipulator())
    rows = [{k: v if k in ("type", "name", "qlim") else float(v) for k, v in r.items()}
            for r in rows]  # fmt: skip
    path = tmp_path_factory.mktemp("dh") / "rpp.yaml"
    spec = {"convention": "standard", "joints": rows, "friction": "viscous+coulomb"}
    path.write_text(yaml.safe_dump(spec))
    return path


@pytest.mark.slow
def test_dh_model_fleet_serial_equals_distributed_and_finds_the_faults(fleet_dir, rpp_yaml, client):
    folder, manifest = fleet_dir
    kw = dict(model=f"dh:{rpp_yaml}", decimate=2, validate=0.25, progress=False)
    serial = identify_many(folder, **kw)
    assert (serial["status"] == "ok").all(), serial["error"].tolist()
    assert (serial["val_rel_error_theta1"] < 0.05).all()
    # the same masses as the RPP model's identification (the link masses are identifiable)
    assert (abs(serial["M3"] - manifest["M3"]) / serial["M3_std"] < 5).all()
    pd.testing.assert_frame_equal(identify_many(folder, client=client, **kw), serial)
    flagged = fleet_outliers(serial)
    strongest = flagged.loc[flagged["z"].abs().nlargest(4).index, "file"]
    assert set(strongest) == {"robot-0002.csv", "robot-0005.csv"}
    assert {"FV1", "FC1"} <= set(flagged.loc[flagged["file"] == "robot-0002.csv", "parameter"])


@pytest.mark.slow
def test_cli_dh_model_on_a_glob(fleet_dir, rpp_yaml, tmp_path, capsys):
    from rplik.cli import main

    folder, _ = fleet_dir
    logs = str(folder / "robot-000[0-2].csv")
    out = tmp_path / "out"
    assert main(["identify", logs, "--model", f"dh:{rpp_yaml}", "--decimate", "2",
                 "--out", str(out)]) == 0  # fmt: skip
    assert "3 logs: 3 identified, 0 failed" in capsys.readouterr().out
    table = pd.read_parquet(out / "fleet.parquet")
    assert {"ZZ1R", "FV1", "rel_error_theta1"} <= set(table.columns)


def test_robot_model_refuses_rpp_only_options(fleet_dir, rpp_yaml):
    from rplik.exceptions import ParameterError

    folder, _ = fleet_dir
    with pytest.raises(ParameterError, match="takes no option"):
        identify_many(folder, model=f"dh:{rpp_yaml}", offsets=False, progress=False)
