"""Shared fixtures: seeded generators, the shared real data, ``rplik`` runs shared by the session."""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import subprocess
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

# One BLAS thread per test process, set before numpy loads OpenBLAS here, and inherited by the
# pytest-xdist workers and by every subprocess a test starts (``rplik`` runs, notebook kernels).
# `-n 2` on two cores already runs two processes; each one's OpenBLAS adding a second thread that
# spins while it waits made the small SVDs and solves of the tests up to 15x slower in CPU time
# (a 210 x 77 SVD: 4 ms on one thread, 67 ms on two, the 2-core machine loaded) and starved the
# other worker. An explicit setting in the environment wins (tests/test_reduce.py sets its own).
for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

REPO_ROOT = Path(__file__).resolve().parents[1]
# ../shared beside the checkout; RPLIK_SHARED points elsewhere (e.g. from a git worktree).
SHARED = Path(os.environ.get("RPLIK_SHARED", REPO_ROOT.parent / "shared"))
REALDATA = SHARED / "realdata"


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption(
        "--release",
        action="store_true",
        help="also run the release tests (the installed-wheel test of tests/test_release.py: "
        "install from the package index, run outside the checkout); .ci/run runs them",
    )


@pytest.hookimpl(optionalhook=True)  # an xdist hook: pytest -p no:xdist has no such hook
def pytest_xdist_make_scheduler(config: pytest.Config, log: Any) -> Any:
    """``-n N`` schedules by work stealing unless ``--dist`` says otherwise.

    xdist's default ``load`` scheduler sends each worker its share of the tests ahead of time
    and never takes it back, so one worker can finish a long test alone while the other is
    idle; with ``--dist worksteal`` an idle worker takes half of the other's remaining queue
    instead (the commit that made it the default gives the figures).
    """
    asked = any(a == "--dist" or a.startswith("--dist=") for a in config.invocation_params.args)
    if asked or config.getoption("dist") != "load":
        return None
    from xdist.scheduler import WorkStealingScheduling

    return WorkStealingScheduling(config, log)


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Skip the ``release`` tests unless ``--release`` is given (the reason says how).

    Under pytest-xdist, the ``slow`` tests go first (in their own order): the scheduler deals
    the first quarter of the tests out one by one, so the long ones are spread over the
    workers and the run ends on short tests, instead of one worker finishing a long
    simulation while the other waits.
    """
    if hasattr(config, "workerinput"):  # an xdist worker: every worker sorts alike
        items.sort(key=lambda item: item.get_closest_marker("slow") is None)
    if config.getoption("--release"):
        return
    skip = pytest.mark.skip(reason="a release test: run with --release (.ci/run does)")
    for item in items:
        if item.get_closest_marker("release") is not None:
            item.add_marker(skip)


@pytest.fixture
def rng() -> np.random.Generator:
    """A generator with a fixed seed, so every test draws the same numbers."""
    return np.random.default_rng(20261213)


@pytest.fixture
def realdata() -> Path:
    """Path to ``../shared/realdata``; skips the test when the folder is absent."""
    if not REALDATA.is_dir():
        pytest.skip("../shared/realdata is absent")
    return REALDATA


@dataclass(frozen=True)
class SharedRun:
    """One ``rplik`` command run once per test session: its folder, output and exit status."""

    folder: Path
    output: Path
    returncode: int
    stdout: str
    stderr: str


@contextlib.contextmanager
def _session_lock(path: Path) -> Iterator[None]:
    """An exclusive lock shared by the session's pytest-xdist workers (none without fcntl)."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - Windows: each worker runs its own copy
        yield
        return
    with open(path, "w") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def _session_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The folder every xdist worker of this session sees (the parent of the workers' ones)."""
    base = tmp_path_factory.getbasetemp()
    root = base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base
    folder = root / "shared-runs"
    folder.mkdir(exist_ok=True)
    return folder


def run_once(
    tmp_path_factory: pytest.TempPathFactory, words: list[str], out_suffix: str = ""
) -> SharedRun:
    """Run ``python -m rplik WORDS --out out<suffix>`` once per session, in a folder of its own.

    For commands whose output is a function of their words alone (``reproduce``, ``simulate``):
    every test, in any xdist worker, that runs the same words gets the one run's folder
    (read-only: copy before changing anything). The command runs in a subprocess from a fresh
    folder, as a user types it; a failed run is not kept, so the next caller runs it again.
    """
    key = hashlib.sha256(json.dumps([words, out_suffix]).encode()).hexdigest()[:16]
    root = _session_root(tmp_path_factory)
    folder, done = root / key, root / f"{key}.json"
    with _session_lock(root / f"{key}.lock"):
        if done.is_file():
            record = json.loads(done.read_text(encoding="utf-8"))
            return SharedRun(folder, folder / f"out{out_suffix}", 0, record["stdout"], "")
        shutil.rmtree(folder, ignore_errors=True)
        folder.mkdir()
        env = {
            **os.environ,
            "PYTHONPATH": os.pathsep.join([str(REPO_ROOT), os.environ.get("PYTHONPATH", "")]),
        }
        proc = subprocess.run(
            [sys.executable, "-m", "rplik", *words, "--out", f"out{out_suffix}"],
            cwd=folder,
            env=env,
            capture_output=True,
            text=True,
            check=False,
        )
        if proc.returncode == 0:
            done.write_text(json.dumps({"words": words, "stdout": proc.stdout}), encoding="utf-8")
        return SharedRun(
            folder, folder / f"out{out_suffix}", proc.returncode, proc.stdout, proc.stderr
        )


#: The documented smoke run (README, getting started, the how-to guides) the session shares.
REPRODUCE_QUICK = ["reproduce", "--quick"]


@pytest.fixture(scope="session")
def reproduce_seed() -> int:
    """The ``--seed`` of :func:`reproduce_quick`: ``rplik reproduce``'s default."""
    return 0


@pytest.fixture(scope="session")
def reproduce_quick(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The output folder of the documented ``rplik reproduce --quick``, run once per session.

    The command (tables, 33 figures, report) is the slowest thing the tests run; every test that
    reads its output, and every document that shows the command
    (``tests/test_readme_commands.py``), shares this one run, across xdist workers too
    (read-only: copy before changing anything).
    """
    run = run_once(tmp_path_factory, REPRODUCE_QUICK)
    assert run.returncode == 0, f"rplik reproduce --quick failed\n{run.stdout}\n{run.stderr}"
    return run.output
