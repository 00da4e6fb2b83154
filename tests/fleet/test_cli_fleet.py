"""``rplik identify 'logs/*.csv'``: a fleet run from the command line, files written."""

from __future__ import annotations

import subprocess
import sys

import pandas as pd
import pytest

from rplik.cli import main


@pytest.mark.slow
def test_folder_serial_writes_table_summary_outliers_figure(fleet_dir, tmp_path, capsys):
    folder, manifest = fleet_dir
    out = tmp_path / "fleet"
    assert main(["identify", str(folder), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "8 logs: 8 identified, 0 failed" in text
    assert "robot-0002.csv" in text and "robot-0005.csv" in text  # the outliers
    table = pd.read_parquet(out / "fleet.parquet")
    assert table["file"].tolist() == manifest["file"].tolist()
    summary = pd.read_csv(out / "summary.csv", index_col="parameter")
    assert summary.loc["FV1", "n_outliers"] == 1
    outliers = pd.read_csv(out / "outliers.csv")
    assert {"robot-0002.csv", "robot-0005.csv"} <= set(outliers["file"])
    top = outliers.loc[outliers["z"].abs().nlargest(4).index, "file"]
    assert set(top) == {"robot-0002.csv", "robot-0005.csv"}
    png = (out / "parameters.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    # nothing is overwritten
    assert main(["identify", str(folder), "--out", str(out)]) == 2
    assert "Nothing was written" in capsys.readouterr().err
    assert main(["identify", str(folder), "--out", str(out), "--force"]) == 0


def test_glob_with_a_bad_log_reports_it(fleet_dir, tmp_path, capsys):
    folder, _ = fleet_dir
    logs = tmp_path / "logs"
    logs.mkdir()
    for name in ("robot-0000.csv", "robot-0001.csv"):
        (logs / name).write_bytes((folder / name).read_bytes())
    (logs / "robot-0009.csv").write_text("not,a\nlog\n")
    assert main(["identify", str(logs / "*.csv"), "--method", "ls"]) == 0
    text = capsys.readouterr().out
    assert "3 logs: 2 identified, 1 failed" in text
    assert "failed: " in text and "robot-0009.csv" in text


@pytest.mark.slow
def test_workers_give_the_serial_table(fleet_dir, tmp_path):
    folder, _ = fleet_dir
    logs = str(folder / "robot-000[0-3].csv")
    assert main(["identify", logs, "--out", str(tmp_path / "s")]) == 0
    assert main(["identify", logs, "--workers", "2", "--out", str(tmp_path / "d")]) == 0
    pd.testing.assert_frame_equal(
        pd.read_parquet(tmp_path / "d" / "fleet.parquet"),
        pd.read_parquet(tmp_path / "s" / "fleet.parquet"),
        check_exact=True,
    )


def test_rplik_fleet_imports_without_dask_and_names_the_extra(monkeypatch):
    code = (
        "import sys; sys.modules['distributed'] = None; sys.modules['dask'] = None\n"
        "import rplik.fleet, rplik.cli.fleet\n"
        "from rplik.fleet.runner import import_distributed\n"
        "try:\n    import_distributed()\nexcept ImportError as e:\n    print(e)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "rplik[fleet]" in done.stdout
