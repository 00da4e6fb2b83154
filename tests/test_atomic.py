"""Atomic, no-clobber writes (rplik._atomic) and the kill test of the log writer (issue 14)."""

from __future__ import annotations

import os
import signal
import time

import numpy as np
import pandas as pd
import pytest

from rplik import _atomic
from rplik._atomic import atomic_open, atomic_write, check_output_dir, check_output_file
from rplik.datasets import load_encoder_log, save_encoder_log
from rplik.exceptions import DataFormatError, OutputError, OutputExistsError


def test_existing_target_is_refused_and_kept(tmp_path):
    target = tmp_path / "a.txt"
    target.write_text("old")
    with pytest.raises(OutputExistsError, match="overwrite=True"):
        atomic_write(target, "new")
    assert target.read_text() == "old"
    assert atomic_write(target, "new", overwrite=True).read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]  # no temp file left


def test_a_symlink_at_the_target_is_replaced_not_followed(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    link = tmp_path / "out.txt"
    link.symlink_to(victim)
    with pytest.raises(OutputExistsError, match="symlink exists"):
        atomic_write(link, "x")
    atomic_write(link, "x", overwrite=True)
    assert victim.read_text() == "precious"
    assert not link.is_symlink() and link.read_text() == "x"
    dangling = tmp_path / "dangling.txt"
    dangling.symlink_to(tmp_path / "nowhere.txt")
    with pytest.raises(OutputExistsError):
        atomic_write(dangling, "x")
    assert not (tmp_path / "nowhere.txt").exists()


def test_missing_folder_and_folder_targets_are_refused(tmp_path):
    with pytest.raises(OutputError, match="does not exist"):
        atomic_write(tmp_path / "missing" / "a.txt", "x")
    with pytest.raises(OutputExistsError, match="is a folder"):
        check_output_file(tmp_path)
    (tmp_path / "f").write_text("")
    with pytest.raises(OutputExistsError, match="not a folder"):
        check_output_dir(tmp_path / "f")
    assert check_output_dir(tmp_path / "new" / "deeper") == tmp_path / "new" / "deeper"
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / "report.md").write_text("")
    with pytest.raises(OutputExistsError, match=r"would overwrite report\.md"):
        check_output_dir(tmp_path / "d", ("report.md", "x.csv"), flag="--force")
    check_output_dir(tmp_path / "d", ("report.md",), overwrite=True)


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write into read-only folders")
def test_read_only_folder_is_refused(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        with pytest.raises(OutputError, match="not writable"):
            atomic_write(ro / "a.txt", "x")
    finally:
        ro.chmod(0o700)


def full_device(monkeypatch):
    """Make every atomic write go to /dev/full (ENOSPC on flush), as on a full disk."""
    opened = []

    def to_dev_full(handle, path):
        fh = open("/dev/full", "wb", buffering=0)  # closed by the test
        opened.append(fh)
        return fh

    monkeypatch.setattr(_atomic.files, "_opened", to_dev_full)
    return opened


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full (Linux)")
def test_a_full_device_leaves_the_target_untouched(tmp_path, monkeypatch):
    target = tmp_path / "log.csv"
    target.write_text("old")
    opened = full_device(monkeypatch)
    with pytest.raises(OutputError, match="the device is full"):
        atomic_write(target, b"x" * 100_000, overwrite=True)
    for fh in opened:
        fh.close()
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["log.csv"]


def test_an_error_inside_the_block_publishes_nothing(tmp_path):
    with pytest.raises(RuntimeError), atomic_open(tmp_path / "a.txt", "w") as fh:
        fh.write("partial")
        raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []


def test_save_encoder_log_never_deletes_or_misapplies_a_sidecar(tmp_path):
    df = pd.DataFrame({"q1_rad": [0.0, 0.1]}, index=pd.Index([0.0, 0.01], name="t_s"))
    df.attrs = {"robot": "A"}
    p = save_encoder_log(df, tmp_path / "log.csv", metadata="yaml")
    df.attrs = {"robot": "B"}
    with pytest.raises(OutputExistsError):
        save_encoder_log(df, p, metadata="header")
    save_encoder_log(df, p, metadata="header", overwrite=True)
    assert (tmp_path / "log.meta.yaml").read_text() == "robot: A\n"  # kept, not deleted
    with pytest.warns(UserWarning, match="ignored the sidecar log.meta.yaml"):
        back = load_encoder_log(p)
    assert back.attrs["robot"] == "B"  # not the stale sidecar's A
    # A sidecar replaced behind the log's back is refused, not merged.
    save_encoder_log(df, p, metadata="yaml", overwrite=True)
    (tmp_path / "log.meta.yaml").write_text("robot: A\n")
    with pytest.raises(DataFormatError, match="stale or edited sidecar"):
        load_encoder_log(p)


def test_a_truncated_log_is_refused(tmp_path):
    df = pd.DataFrame({"q1_rad": np.arange(100.0)}, index=pd.Index(np.arange(100.0), name="t_s"))
    p = save_encoder_log(df, tmp_path / "log.csv")
    lines = p.read_text().splitlines(keepends=True)
    p.write_text("".join(lines[:50]))  # cut at a line end: it would parse
    with pytest.raises(DataFormatError, match="records 100 data rows but the file holds 48"):
        load_encoder_log(p)


def _frame(version: int, n: int = 20_000) -> pd.DataFrame:
    t = np.arange(n) * 1e-3
    df = pd.DataFrame(
        {f"q{j}_rad": np.sin(t * (j + version)) + version for j in (1, 2, 3)},
        index=pd.Index(t, name="t_s"),
    )
    df.attrs = {"version": version}
    return df


@pytest.mark.slow
@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")
def test_a_writer_killed_at_random_points_leaves_the_old_or_the_new_log(tmp_path):
    """20 seeded kills of a process rewriting the log: never a partial file that loads."""
    target = tmp_path / "log.csv"
    save_encoder_log(_frame(0), target)
    rng = np.random.default_rng(14)
    seen: list[int] = []
    mid_write = 0
    for kill in range(20):
        pid = os.fork()
        if pid == 0:  # the writer: rewrite the log with ever newer versions until killed
            try:
                v = 1 + 1000 * (kill + 1)
                while True:
                    save_encoder_log(_frame(v), target, overwrite=True)
                    v += 1
            finally:
                os._exit(1)
        time.sleep(float(rng.uniform(0.0, 0.4)))
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        back = load_encoder_log(target)  # must load: a complete file
        version = back.attrs["version"]
        expected = _frame(version)
        pd.testing.assert_frame_equal(back, expected, check_exact=True, check_flags=False)
        seen.append(version)
        leftovers = list(tmp_path.glob(".*.tmp"))  # a write killed midway leaves one
        mid_write += bool(leftovers)
        save_encoder_log(_frame(version), target, overwrite=True)  # the next run cleans them
        assert not list(tmp_path.glob(".*.tmp")), "the next write left the killed one's temp"
    assert len(seen) == 20
    assert mid_write >= 1, "no kill landed inside a write: the test exercised nothing"


def test_only_the_temps_of_dead_writers_are_cleaned(tmp_path):
    """A killed writer's temp file goes at the next write; a live writer's stays (issue 27)."""
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True)  # fmt: skip
    dead = int(done.stdout)
    live = os.getppid()
    target = tmp_path / "table.csv"
    stale = tmp_path / f".table.csv.{dead}.abc123.tmp"
    busy = tmp_path / f".table.csv.{live}.def456.tmp"
    other = tmp_path / f".other.csv.{dead}.ghi789.tmp"
    legacy = tmp_path / ".table.csv.jkl012.tmp"  # no pid: cannot be shown dead, kept
    for p in (stale, busy, other, legacy):
        p.write_bytes(b"partial")
    atomic_write(target, "a,b\n")
    assert not stale.exists()
    assert busy.exists() and other.exists() and legacy.exists()
    assert _atomic.clean_stale_temps(tmp_path / "other.csv") == [other]


@pytest.mark.slow
@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")
def test_loads_racing_a_rewrite_of_log_and_sidecar_get_one_version(tmp_path):
    """250 loads while another process rewrites the log and its YAML sidecar (issue 27).

    Each version's data and metadata carry the version number: a load must return one version
    of both, never the data of one and the metadata of another, and nearly every load must
    succeed (the pair is replaced back to back and the loader retries a pair caught between).
    """
    target = tmp_path / "log.csv"
    save_encoder_log(_frame(0, 2_000), target, metadata="yaml")
    pid = os.fork()
    if pid == 0:  # the writer
        try:
            v = 1
            while True:
                save_encoder_log(_frame(v, 2_000), target, metadata="yaml", overwrite=True)
                v += 1
        finally:
            os._exit(1)
    ok = failed = 0
    versions = set()
    try:
        for _ in range(250):
            try:
                back = load_encoder_log(target)
            except DataFormatError:
                failed += 1
                continue
            version = back.attrs["version"]
            pd.testing.assert_frame_equal(
                back, _frame(version, 2_000), check_exact=True, check_flags=False
            )
            versions.add(version)
            ok += 1
    finally:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
    assert ok >= 0.99 * 250, f"{failed} of 250 loads failed"
    assert len(versions) > 10, "the loads did not race the writer"
