"""identify_many: serial and on a real LocalCluster, failures as rows, determinism, outliers."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from rplik.exceptions import ParameterError
from rplik.fleet import fleet_outliers, fleet_summary, identify_log, identify_many, resolve_logs


def _logs(fleet_dir):
    folder, _ = fleet_dir
    return sorted(str(p) for p in folder.glob("robot-*.csv"))


@pytest.fixture(scope="module")
def serial(fleet_dir):
    return identify_many(_logs(fleet_dir), progress=False, validate=0.25)


def test_serial_recovers_the_true_parameters(fleet_dir, serial):
    _, manifest = fleet_dir
    assert (serial["status"] == "ok").all()
    assert serial["file"].tolist() == manifest["file"].tolist()
    for name in ("ZZR", "M2", "M3", "FV1", "FC1"):
        err = (serial[name] - manifest[name]) / serial[f"{name}_std"]
        assert np.all(np.abs(err) < 5), name  # within 5 standard deviations
    assert (serial["val_rel_error_tau1_Nm"] < 0.05).all()


@pytest.mark.slow
def test_distributed_equals_serial(fleet_dir, serial, client):
    dist = identify_many(_logs(fleet_dir), client=client, progress=False, validate=0.25)
    pd.testing.assert_frame_equal(dist, serial, check_exact=True)


@pytest.mark.slow
def test_same_table_for_any_batch_size(fleet_dir, serial, client):
    for size in (1, 3, 8):
        dist = identify_many(
            _logs(fleet_dir), client=client, progress=False, validate=0.25, batch_size=size
        )
        pd.testing.assert_frame_equal(dist, serial, check_exact=True)


@pytest.mark.slow
def test_same_table_for_one_and_two_workers(fleet_dir, client):
    distributed = pytest.importorskip("distributed")
    logs = _logs(fleet_dir)[:4]
    two = identify_many(logs, client=client, progress=False)
    with (
        distributed.LocalCluster(
            n_workers=1, processes=True, threads_per_worker=1, dashboard_address=":0"
        ) as cluster,
        distributed.Client(cluster) as one_client,
    ):
        one = identify_many(logs, client=one_client, progress=False)
    pd.testing.assert_frame_equal(one, two, check_exact=True)


@pytest.mark.slow
def test_a_corrupted_log_is_a_row_and_the_others_finish(fleet_dir, tmp_path, client):
    bad = tmp_path / "corrupted.csv"
    bad.write_text("t_s,q1_rad,q2_m\n0.0,1.0,oops\n0.01,2.0\n")
    logs = [*_logs(fleet_dir)[:3], str(bad), str(tmp_path / "missing.csv")]
    for c in (None, client):
        table = identify_many(logs, client=c, progress=False)
        assert table["status"].tolist() == ["ok", "ok", "ok", "error", "error"]
        assert table["file"].tolist()[3:] == ["corrupted.csv", "missing.csv"]
        assert "corrupted.csv" in table.loc[3, "error"]
        assert table.loc[3, "error_type"] == "DataFormatError"
        assert np.isnan(table.loc[3, "ZZR"]) and np.isfinite(table.loc[2, "ZZR"])


def test_rank_deficient_log_is_a_row(tmp_path):
    t = np.arange(300) * 0.01
    df = pd.DataFrame(
        {"q1_rad": np.sin(t), "q2_m": 0.3 + 0 * t, "q3_m": 0.2 + 0 * t,
         "tau1_Nm": np.cos(t), "f2_N": 100 + 0 * t, "f3_N": 0 * t},
        index=pd.Index(t, name="t_s"),
    )  # fmt: skip
    from rplik.datasets import save_encoder_log

    path = save_encoder_log(df, tmp_path / "still.csv")
    rec = identify_log(path)
    assert rec["status"] == "error" and rec["file"] == "still.csv"
    assert rec["error_type"] == "IdentifiabilityError"


def test_outliers_flag_the_faulty_robots(serial):
    flagged = fleet_outliers(serial)
    worn = set(flagged.loc[flagged["file"] == "robot-0002.csv", "parameter"])
    payload = set(flagged.loc[flagged["file"] == "robot-0005.csv", "parameter"])
    assert {"FV1", "FC1"} <= worn
    assert "M3" in payload
    strongest = flagged.loc[flagged["z"].abs().nlargest(4).index, "file"]
    assert set(strongest) == {"robot-0002.csv", "robot-0005.csv"}
    # without the significance test a parameter the logs barely excite adds flags
    assert len(fleet_outliers(serial, min_sigma=0)) >= len(flagged)
    summary = fleet_summary(serial)
    assert summary.loc["FC1", "n"] == 8 and summary.loc["FC1", "n_outliers"] == 1
    assert summary.loc["M3", "median"] == pytest.approx(serial["M3"].median())


def test_glob_folder_and_list_give_the_same_logs(fleet_dir):
    folder, _ = fleet_dir
    by_glob = resolve_logs(str(folder / "robot-*.csv"))
    assert by_glob == resolve_logs(folder) == _logs(fleet_dir)
    with pytest.raises(ParameterError, match="matches no file"):
        resolve_logs(str(folder / "nothing-*.csv"))


def test_axis_model_and_written_table(fleet_dir, tmp_path):
    logs = _logs(fleet_dir)[:2]
    out = tmp_path / "t.parquet"
    table = identify_many(
        logs, model="revolute-axis", joint=1, progress=False, out=out, velocity_threshold=0.05
    )
    assert {"M", "FV", "FC", "OFF", "M_std"} <= set(table.columns)
    pd.testing.assert_frame_equal(pd.read_parquet(out), table)
    with pytest.raises(FileExistsError):
        identify_many(logs, model="revolute-axis", progress=False, out=out)
    with pytest.raises(ParameterError, match="takes no option"):
        identify_many(logs, model="rpp", joint=1, progress=False)


def _mass_only(df, *, method):
    """A callable model: the mean force of joint 3 (module level, so workers can import it)."""
    return {"mean_f3": float(df["f3_N"].mean()), "method_seen": method}


@pytest.mark.slow
def test_callable_model(fleet_dir, client):
    logs = _logs(fleet_dir)[:3]
    serial = identify_many(logs, model=_mass_only, progress=False)
    assert serial["model"].unique().tolist() == ["_mass_only"]
    assert (serial["method_seen"] == "ls").all()
    dist = identify_many(logs, model=_mass_only, client=client, progress=False)
    pd.testing.assert_frame_equal(dist, serial)


@pytest.mark.slow
def test_workers_keep_nothing_after_a_run(fleet_dir, client):
    identify_many(_logs(fleet_dir)[:4], client=client, progress=False, batch_size=1)
    # every result was released as it arrived: nothing stays in the cluster's memory
    # (a release reaches the client's event loop asynchronously: allow it a moment)
    import time

    for _ in range(50):
        if not client.futures and all(not k for k in client.has_what().values()):
            break
        time.sleep(0.1)
    assert not client.futures
    assert all(not keys for keys in client.has_what().values())


def _worker_settings():
    import os

    import dask

    return os.environ.get("MALLOC_TRIM_THRESHOLD_"), dask.config.get(
        "distributed.worker.profile.enabled"
    )


@pytest.mark.slow
def test_local_cluster_workers_have_rplik_settings(client):
    # `client` (a plain LocalCluster) has run: Dask's malloc setting is in os.environ now
    distributed = pytest.importorskip("distributed")
    from rplik.fleet import local_cluster

    assert set(client.run(_worker_settings).values()) == {("65536", True)}
    with local_cluster(1) as cluster, distributed.Client(cluster) as c:
        assert set(c.run(_worker_settings).values()) == {(None, False)}
