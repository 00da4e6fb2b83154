"""The compiled controllers reproduce the adaptive loop as the numpy controllers ran it (issue 19).

tests/data/adaptive_reference.npz was written by tests/data/make_adaptive_reference.py from rplik
at commit 6297736, before the controllers' per-sample step was compiled (with today's reference
spline, issue 24). numba's ``exp`` and ``tanh`` and the compiled sums differ from numpy's in the
last bits, which the closed loop and the RLS carry on (a parameter that passes through zero is
compared at its column's scale), so the tolerance is that of rplik's own sampled-data arithmetic
in docs/explanations/tolerances.md, 1e-9; the alarm times are exact.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).resolve().parent / "data"
sys.path.insert(0, str(DATA))
from make_adaptive_reference import LAWS, fields, run  # noqa: E402

REFERENCE = np.load(DATA / "adaptive_reference.npz")


@pytest.mark.parametrize("law", LAWS)
def test_adaptive_loop_reproduces_the_numpy_controllers(law: str) -> None:
    got = fields(run(law))
    names = [k.split("/", 1)[1] for k in REFERENCE.files if k.startswith(f"{law}/")]
    assert sorted(got) == sorted(names)
    for name in names:
        want = REFERENCE[f"{law}/{name}"]
        if name == "alarms_t":
            np.testing.assert_array_equal(got[name], want, err_msg=f"{law}: {name}")
            continue
        # each column at its own scale (a parameter that passes through zero is not relative)
        pairs = zip(got[name].reshape(len(want), -1).T, want.reshape(len(want), -1).T, strict=True)
        for j, (g, w) in enumerate(pairs):
            scale = float(np.nanmax(np.abs(w)))
            np.testing.assert_allclose(
                g, w, rtol=1e-9, atol=1e-9 * scale, err_msg=f"{law}: {name}[:, {j}]"
            )
