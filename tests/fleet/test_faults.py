"""Fleets that lose nothing (issue 27, item 6): dead workers, a log that kills its worker,
an interrupted run resumed, a memory limit too small for a worker.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pandas as pd
import pytest

distributed = pytest.importorskip("distributed")

from rplik.exceptions import OutputExistsError, ParameterError  # noqa: E402
from rplik.fleet import identify_many, simulate_fleet  # noqa: E402
from rplik.fleet.runner import WORKER_MEMORY_FLOOR, local_cluster  # noqa: E402
from tests.fleet.crashing_model import DEADLY, rows_or_crash, slow_numbers  # noqa: E402

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def logs(tmp_path_factory) -> list[str]:
    folder = tmp_path_factory.mktemp("faults") / "logs"
    simulate_fleet(folder, 24, seed=5, duration=6.0)
    return sorted(str(p) for p in folder.glob("*.csv"))


@pytest.mark.slow
def test_a_log_that_kills_its_worker_is_an_error_row_and_the_others_finish(logs):
    import dask

    # two deaths per KilledWorker (Dask's default runs a task on 4 workers before giving up):
    # the batch, then the log alone three times
    with (
        dask.config.set({"distributed.scheduler.allowed-failures": 1}),
        local_cluster(2) as cluster,
        distributed.Client(cluster) as client,
    ):
        table = identify_many(logs[:6], model=rows_or_crash, client=client, progress=False,
                              batch_size=3)  # fmt: skip
    assert len(table) == 6
    bad = table[table["file"] == DEADLY]
    assert bad["status"].tolist() == ["error"] and bad["error_type"].tolist() == ["KilledWorker"]
    assert "lost its worker" in bad["error"].iloc[0]
    good = table[table["file"] != DEADLY]
    assert (good["status"] == "ok").all() and (good["rows"] > 0).all()


@pytest.mark.slow
def test_a_worker_killed_every_3_s_loses_no_row(logs):
    """Every row present and equal to the serial run's while a worker dies every 3 s.

    Each log takes 0.8 s (tests/fleet/crashing_model.py's slow_numbers reads it and waits), so
    the 16 logs keep two workers busy through several kills (the first after 2 s).
    """
    logs = logs[:16]
    serial = identify_many(logs, model=slow_numbers, progress=False)
    stop = threading.Event()
    kills = []
    with local_cluster(2) as cluster, distributed.Client(cluster) as client:

        def killer() -> None:
            wait = 2.0
            while not stop.wait(wait):
                wait = 3.0
                try:
                    pids = sorted(client.run(os.getpid, nanny=False).values())
                except Exception:  # workers restarting: try at the next tick
                    continue
                if pids:
                    os.kill(pids[len(kills) % len(pids)], signal.SIGKILL)
                    kills.append(time.monotonic())

        thread = threading.Thread(target=killer, daemon=True)
        thread.start()
        try:
            table = identify_many(logs, model=slow_numbers, client=client, progress=False,
                                  batch_size=1)  # fmt: skip
        finally:
            stop.set()
            thread.join()
    assert len(kills) >= 2, f"{len(kills)} kills: the test exercised too little"
    assert table["file"].tolist() == serial["file"].tolist()  # every row present
    ok = table["status"] == "ok"
    lost = table[~ok]
    assert (lost["error_type"] == "KilledWorker").all(), lost[["file", "error"]]
    pd.testing.assert_frame_equal(table[ok], serial[ok], check_exact=True)
    print(f"{len(kills)} kills, {int(ok.sum())} of {len(table)} rows identified")


def test_a_worker_memory_limit_below_the_floor_is_refused_before_any_task(logs):
    with (
        distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                 memory_limit="200MiB", dashboard_address=":0") as cluster,
        distributed.Client(cluster) as client,
    ):  # fmt: skip
        with pytest.raises(ParameterError, match="memory limit of 200 MiB"):
            identify_many(logs[:2], client=client, progress=False)
    assert WORKER_MEMORY_FLOOR > 320 * 2**20


def test_an_existing_checkpoint_is_refused_without_resume_or_force(tmp_path, logs):
    checkpoint = tmp_path / "progress.jsonl"
    identify_many(logs[:2], progress=False, checkpoint=checkpoint)
    assert not checkpoint.exists()  # removed at the end
    checkpoint.write_text("")
    with pytest.raises(OutputExistsError, match="--resume"):
        identify_many(logs[:2], progress=False, checkpoint=checkpoint)
    identify_many(logs[:2], progress=False, checkpoint=checkpoint, overwrite=True)


@pytest.mark.slow
def test_an_interrupted_fleet_command_resumes_to_the_uninterrupted_table(tmp_path, logs):
    """rplik identify 'LOGS' --out OUT killed mid-run, then --resume: the same table."""
    pattern = str(Path(logs[0]).parent / "*.csv")
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")]),
    }
    whole = tmp_path / "whole"
    rls = ["--method", "rls"]
    subprocess.run([sys.executable, "-m", "rplik", "identify", pattern, *rls, "--out", str(whole)],
                   env=env, check=True, capture_output=True)  # fmt: skip
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "rplik", "identify", pattern, *rls, "--out",
                             str(out)], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)  # fmt: skip
    checkpoint = out / ".rplik-fleet-progress.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if checkpoint.exists() and checkpoint.stat().st_size > 0:
            break
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    if not checkpoint.exists():
        pytest.skip("the run finished before it could be interrupted")
    done = len(checkpoint.read_text().splitlines())
    refused = subprocess.run([sys.executable, "-m", "rplik", "identify", pattern, *rls, "--out",
                              str(out)], env=env, capture_output=True, text=True)  # fmt: skip
    assert refused.returncode == 2 and "--resume" in refused.stderr
    resumed = subprocess.run([sys.executable, "-m", "rplik", "identify", pattern, *rls, "--out",
                              str(out), "--resume"], env=env, capture_output=True, text=True)  # fmt: skip
    assert resumed.returncode == 0, resumed.stderr
    assert not checkpoint.exists()
    a = pd.read_parquet(whole / "fleet.parquet")
    b = pd.read_parquet(out / "fleet.parquet")
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    print(f"killed after {done} of {len(logs)} logs; resumed to the same table")
