"""Output sets (rplik._atomic.sets): all of a command's files or none, one writer, kills (issue 27).

Real processes (fork), real files, real SIGKILLs at seeded random instants.
"""

from __future__ import annotations

import json
import os
import signal
import time
from pathlib import Path

import numpy as np
import pytest

from rplik._atomic import (
    LOCK_NAME,
    atomic_write,
    file_lock_name,
    output_set,
    recover_interrupted,
)
from rplik.exceptions import OutputExistsError

NAMES = ("a.json", "b.csv", "figures/c.bin")
needs_fork = pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")


def _write_set(folder: Path, tag: str, overwrite: bool, size: int = 200_000) -> None:
    """Three files of one run, each naming the run (``tag``), the last one large."""
    with output_set(folder):
        (folder / "figures").mkdir(exist_ok=True)
        atomic_write(folder / "a.json", json.dumps({"run": tag}), overwrite=overwrite)
        atomic_write(folder / "b.csv", f"run\n{tag}\n", overwrite=overwrite)
        atomic_write(folder / "figures/c.bin", tag.encode() * size, overwrite=overwrite)


def _tags(folder: Path) -> set[str]:
    """The runs the files on disk come from (each file complete or the read fails)."""
    a = json.loads((folder / "a.json").read_text())["run"]
    b = (folder / "b.csv").read_text().splitlines()[1]
    data = (folder / "figures/c.bin").read_bytes()
    c = data[: len(data) // 200_000].decode()
    assert data == c.encode() * 200_000, "a partial file"
    return {a, b, c}


def _leftovers(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob(".*") if p.is_file())


def test_nothing_appears_before_the_block_ends_and_nothing_after_an_error(tmp_path):
    with output_set(tmp_path):
        atomic_write(tmp_path / "a.txt", "a")
        assert not (tmp_path / "a.txt").exists()
        assert (tmp_path / LOCK_NAME).exists()
    assert (tmp_path / "a.txt").read_text() == "a" and not (tmp_path / LOCK_NAME).exists()
    with pytest.raises(RuntimeError), output_set(tmp_path):
        atomic_write(tmp_path / "b.txt", "b")
        raise RuntimeError("the command failed")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]


def test_a_set_that_loses_one_name_leaves_nothing(tmp_path):
    (tmp_path / "b.txt").write_text("someone else's")
    with pytest.raises(OutputExistsError), output_set(tmp_path):
        atomic_write(tmp_path / "a.txt", "a")
        atomic_write(tmp_path / "c.txt", "c")
        (tmp_path / "b.txt").unlink()  # free when checked ...
        atomic_write(tmp_path / "b.txt", "mine")
        (tmp_path / "b.txt").write_text("taken again")  # ... taken before the publication
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b.txt"]
    assert (tmp_path / "b.txt").read_text() == "taken again"


def test_a_second_writer_of_the_folder_is_refused_while_the_first_runs(tmp_path):
    import subprocess
    import sys

    second = (
        "import sys; sys.path.insert(0, sys.argv[1]); from rplik._atomic import output_set\n"
        "from rplik.exceptions import OutputExistsError\n"
        "try:\n    with output_set(sys.argv[2]): pass\n"
        "except OutputExistsError as exc: print(exc); sys.exit(3)\n"
    )
    repo = str(Path(__file__).resolve().parents[1])
    with output_set(tmp_path):
        run = subprocess.run([sys.executable, "-c", second, repo, str(tmp_path)],
                             capture_output=True, text=True)  # fmt: skip
    assert run.returncode == 3 and f"another rplik process (pid {os.getpid()})" in run.stdout
    # a file's lock does not block another file of the same folder, nor a subfolder's set
    with output_set(tmp_path, lock_name=file_lock_name(tmp_path / "x.csv")):
        with output_set(tmp_path / "sub"):  # (joins the outer set: one set per context)
            atomic_write(tmp_path / "sub" / "y.txt", "y")
        run = subprocess.run([sys.executable, "-c", second, repo, str(tmp_path)],
                             capture_output=True, text=True)  # fmt: skip
        assert run.returncode == 0, run.stdout
    assert (tmp_path / "sub" / "y.txt").read_text() == "y"


@needs_fork
def test_a_dead_writers_lock_is_taken_over(tmp_path):
    pid = os.fork()
    if pid == 0:
        os._exit(0)
    os.waitpid(pid, 0)
    (tmp_path / LOCK_NAME).write_text(str(pid))
    with output_set(tmp_path):
        atomic_write(tmp_path / "a.txt", "a")
    assert (tmp_path / "a.txt").exists()


@needs_fork
def test_twenty_races_of_two_writers_without_force_have_one_winner(tmp_path):
    """Both start together; exactly one writes its whole set, the other gets a clear error."""
    for race in range(20):
        folder = tmp_path / f"race{race}"
        folder.mkdir()
        read, write = os.pipe()
        children = []
        for tag in ("A", "B"):
            pid = os.fork()
            if pid == 0:
                os.close(write)
                os.read(read, 1)  # the start signal
                try:
                    _write_set(folder, f"{tag}{race}", overwrite=False, size=2_000)
                except OutputExistsError:
                    os._exit(3)
                os._exit(0)
            children.append(pid)
        os.close(read)
        os.write(write, b"go")  # one byte each
        os.close(write)
        codes = sorted(os.waitstatus_to_exitcode(os.waitpid(p, 0)[1]) for p in children)
        assert codes == [0, 3], f"race {race}: exit codes {codes}"
        a = json.loads((folder / "a.json").read_text())["run"]
        assert (folder / "b.csv").read_text() == f"run\n{a}\n"
        assert (folder / "figures/c.bin").read_bytes() == a.encode() * 2_000
        assert _leftovers(folder) == [], f"race {race}"


@pytest.mark.slow
@needs_fork
def test_seeded_kills_during_force_rewrites_leave_one_run_after_the_next_write(tmp_path):
    """20 SIGKILLs at seeded instants of a process rewriting a 3-file set with overwrite.

    Right after the kill every file is complete (old or new); where the kill fell inside a
    publication the journal is there, and the next write into the folder finishes it: then
    all three files are from one run and no temporary file, journal or lock is left.
    """
    folder = tmp_path / "out"
    folder.mkdir()
    _write_set(folder, "r0", overwrite=False)
    rng = np.random.default_rng(27)
    interrupted = 0
    for kill in range(20):
        pid = os.fork()
        if pid == 0:
            try:
                n = 0
                while True:
                    n += 1
                    _write_set(folder, f"k{kill}n{n}", overwrite=True)
            finally:
                os._exit(1)
        time.sleep(float(rng.uniform(0.0, 0.3)))
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        _tags(folder)  # every file complete
        interrupted += any(".rplik-journal." in p for p in _leftovers(folder))
        recover_interrupted(folder)  # what the next write into the folder does first
        assert len(_tags(folder)) == 1, f"kill {kill}: a mixed set {_tags(folder)}"
        _write_set(folder, f"after{kill}", overwrite=True)  # the next run
        assert _tags(folder) == {f"after{kill}"}
        assert _leftovers(folder) == [], f"kill {kill}: left {_leftovers(folder)}"
    print(f"{interrupted} of 20 kills fell inside a publication")
