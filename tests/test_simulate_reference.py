"""Every simulate path reproduces the runs stored before the simulator was split (issue 19).

tests/data/simulate_reference.npz was written by tests/data/make_simulate_reference.py on
rplik at commit 5e6901e, when the reduced-drive path still had its own copy of the plant, the
efficiency law, the PID and the drive lag. On the machine that split the code the outputs are
bit-identical (the logged command of a continuous PID within 8.9e-16 N·m, a different order of
summation); the tolerance here leaves room for another platform's last bits.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).resolve().parent / "data"
sys.path.insert(0, str(DATA))
from make_simulate_reference import CASES, FIELDS, run  # noqa: E402

REFERENCE = np.load(DATA / "simulate_reference.npz")


@pytest.mark.parametrize(
    "name", [pytest.param(n, marks=pytest.mark.slow) if "foc" in n else n for n in CASES]
)
def test_simulate_reproduces_the_stored_run(name: str) -> None:
    res = run(name)
    for field in FIELDS:
        want = REFERENCE[f"{name}/{field}"]
        got = getattr(res, field)
        if field == "counts":
            np.testing.assert_array_equal(got, want, err_msg=f"{name}: {field}")
        else:
            scale = max(float(np.abs(want).max()), 1e-300)
            np.testing.assert_allclose(
                got, want, rtol=1e-9, atol=1e-12 * scale, err_msg=f"{name}: {field}"
            )
