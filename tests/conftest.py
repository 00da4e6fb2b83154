"""Shared fixtures: seeded generators, the shared real data, one ``rplik reproduce --quick`` run."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]
# ../shared beside the checkout; RPLIK_SHARED points elsewhere (e.g. from a git worktree).
SHARED = Path(os.environ.get("RPLIK_SHARED", REPO_ROOT.parent / "shared"))
REALDATA = SHARED / "realdata"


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


@pytest.fixture(scope="session")
def reproduce_seed() -> int:
    """The ``--seed`` of :func:`reproduce_quick`."""
    return 7


@pytest.fixture(scope="session")
def reproduce_quick(tmp_path_factory: pytest.TempPathFactory, reproduce_seed: int) -> Path:
    """The output folder of one ``rplik reproduce --quick --seed 7`` run, shared by the session.

    The command (tables, 33 figures, report) is the slowest thing the tests run; every test that
    reads its output shares this one run (read-only: copy before changing anything).
    """
    from rplik.cli import main

    out = tmp_path_factory.mktemp("reproduce")
    assert main(["reproduce", "--out", str(out), "--quick", "--seed", str(reproduce_seed)]) == 0
    return out
