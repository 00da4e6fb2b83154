"""rplik imports and its non-robot parts work without Pinocchio; robots say which extra."""

from __future__ import annotations

import subprocess
import sys

import pytest

from tests.conftest import REPO_ROOT

SCRIPT = """
import sys
sys.modules["pinocchio"] = None  # importing it now raises ImportError, as if not installed
import rplik, rplik.identification, rplik.robots
from rplik import CylindricalManipulator
CylindricalManipulator().inverse_dynamics([0, 0.2, 0.3], [0, 0, 0], [0, 0, 0])
try:
    rplik.SerialManipulator.from_urdf("panda")
except ImportError as exc:
    print("ImportError:", exc)
"""


@pytest.mark.slow
def test_rplik_without_pinocchio() -> None:
    out = subprocess.run(
        [sys.executable, "-c", SCRIPT],
        capture_output=True,
        text=True,
        cwd=REPO_ROOT,
        env={"PYTHONPATH": str(REPO_ROOT), "PATH": ""},
        check=True,
    )
    assert "ImportError: rplik.robots needs Pinocchio" in out.stdout
    assert "rplik[robots]" in out.stdout
