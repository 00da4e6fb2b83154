"""Shared fixtures: seeded generators and the location of the shared real data."""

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
