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
# The compiled regressor reads only Chain arrays: an R-P arm built by hand.
import numpy as np
from rplik.robots.regressor import Chain, rigid_regressor
from rplik.robots.regressor_kernel import regressor_into
chain = Chain((-1, 0), np.array([np.eye(3), [[1, 0, 0], [0, 0, -1], [0, 1, 0]]]),
              np.array([[0, 0, 0.4], [0.2, 0, 0]]), np.array([[0, 0, 1.0], [0, 0, 1.0]]),
              np.array([True, False]), np.array([0, 0, -9.81]))
q, qd, qdd = (np.random.default_rng(s).uniform(-1, 1, size=(5, 2)) for s in range(3))
y = regressor_into(chain, q, qd, qdd, np.zeros((5, 0, 2)), np.eye(2), np.empty((5, 2, 20)))
print("kernel error", float(np.abs(y - rigid_regressor(chain, q, qd, qdd)).max()))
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
    error = float(out.stdout.split("kernel error ")[1].split()[0])
    assert error < 1e-12
