"""Every simulate path reproduces the runs stored before the simulator was split (issue 19).

tests/data/simulate_reference.npz was written by tests/data/make_simulate_reference.py from
rplik at commit 5e6901e, when the reduced-drive path still had its own copy of the plant, the
efficiency law, the PID and the drive lag. Each case is compared at the accuracy its producer
guarantees (docs/explanations/tolerances.md): the paths integrated by SciPy's Radau at 100 times
the integrator's rtol (the stored runs and these use rtol 1e-9), the sampled-data paths, rplik's
own fixed-step arithmetic, at 1e-9 of each value (1e-12 of the signal's scale); the encoder
counts exactly.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).resolve().parent / "data"
sys.path.insert(0, str(DATA))
from make_simulate_reference import CASES, FIELDS, run, tolerance  # noqa: E402

REFERENCE = np.load(DATA / "simulate_reference.npz")


@pytest.mark.parametrize(
    "name", [pytest.param(n, marks=pytest.mark.slow) if "foc" in n else n for n in CASES]
)
def test_simulate_reproduces_the_stored_run(name: str) -> None:
    res = run(name)
    rtol, atol = tolerance(name)
    for field in FIELDS:
        want = REFERENCE[f"{name}/{field}"]
        got = getattr(res, field)
        if field == "counts":
            np.testing.assert_array_equal(got, want, err_msg=f"{name}: {field}")
        else:
            scale = max(float(np.abs(want).max()), 1e-300)
            np.testing.assert_allclose(
                got, want, rtol=rtol, atol=atol * scale, err_msg=f"{name}: {field}"
            )
