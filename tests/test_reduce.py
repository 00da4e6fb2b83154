"""Sums over the samples that the BLAS thread count cannot move (rplik._reduce, issue 24).

docs/explanations/tolerances.md says why: OpenBLAS splits long dot products and long inner
dimensions across its threads, so ``r @ r`` differs in its last bits between a Dask worker (one
BLAS thread) and the caller. The laws: ``exact_sum`` is the correctly rounded sum (checked
against exact rational arithmetic) and so independent of the order of the terms; the
identification's variances and standard deviations come out bit for bit the same under one and
two BLAS threads.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from rplik._reduce import exact_sum, sum_of_squares, weighted_gram, weighted_sum
from rplik.exceptions import ShapeError

REPO = Path(__file__).resolve().parents[1]
FINITE = st.floats(min_value=-1e150, max_value=1e150, allow_nan=False, allow_infinity=False)


@given(st.lists(FINITE, max_size=60), st.randoms(use_true_random=False))
@settings(max_examples=200, deadline=None)
def test_exact_sum_is_the_rounded_exact_sum_in_any_order(values, rnd):
    exact = float(sum((Fraction(v) for v in values), Fraction(0)))
    assert exact_sum(values) == exact
    shuffled = list(values)
    rnd.shuffle(shuffled)
    assert exact_sum(shuffled) == exact


@given(arrays(np.float64, st.integers(0, 50), elements=st.floats(-1e100, 1e100)))
@settings(max_examples=100, deadline=None)
def test_sum_of_squares_is_the_exact_sum_of_the_rounded_squares(v):
    assert sum_of_squares(v) == float(sum((Fraction(x * x) for x in v.tolist()), Fraction(0)))


def test_weighted_gram_is_h_transpose_w_h_and_symmetric():
    rng = np.random.default_rng(0)
    H, w = rng.standard_normal((500, 7)), rng.random(500)
    G = weighted_gram(H, w)
    np.testing.assert_allclose(G, (H * w[:, None]).T @ H, rtol=1e-13, atol=1e-13 * np.abs(G).max())
    np.testing.assert_array_equal(G, G.T)
    assert weighted_sum(w, H[:, 0]) == exact_sum(w * H[:, 0])


def test_shapes_are_checked():
    with pytest.raises(ShapeError, match="'weights'"):
        weighted_sum([1.0, 2.0], [1.0])
    with pytest.raises(ShapeError, match="'H' and 'weights'"):
        weighted_gram(np.ones((3, 2)), np.ones(2))


_SCRIPT = textwrap.dedent(
    """
    import json, sys
    import numpy as np
    sys.path.insert(0, sys.argv[1])
    from rplik.filters.forgetting_cov import forgetting_uncertainty

    rng = np.random.default_rng(7)
    n, M = 60_000, 12
    H = rng.standard_normal((n, M))
    z = H @ rng.standard_normal(M) + 0.1 * rng.standard_normal(n)
    x = rng.standard_normal(M)  # inputs made without long BLAS reductions
    B = rng.standard_normal((M, M))
    P = (B @ B.T + M * np.eye(M)) / n
    unc = forgetting_uncertainty(H, z, x, P, 0.9999)
    r = z - H @ x
    print(json.dumps({
        "sigma2": unc.sigma2.hex(),
        "cov": [v.hex() for v in unc.covariance.ravel()],
        "blas": [float(r @ r).hex()] + [v.hex() for v in ((H * 0.5).T @ H).ravel()],
    }))
    """
)


@pytest.mark.slow
def test_variances_do_not_depend_on_the_blas_thread_count():
    """The forgetting sandwich (sigma² and P A P over 60,000 rows) under 1 and 2 BLAS threads."""
    if (os.cpu_count() or 1) < 2:
        pytest.skip("one CPU: BLAS runs one thread whatever it is told")
    out = {}
    for threads in ("1", "2"):
        env = {**os.environ, "OPENBLAS_NUM_THREADS": threads, "OMP_NUM_THREADS": threads}
        run = subprocess.run(
            [sys.executable, "-c", _SCRIPT, str(REPO)],
            capture_output=True, text=True, env=env, check=True,
        )  # fmt: skip
        out[threads] = json.loads(run.stdout)
    assert out["1"]["sigma2"] == out["2"]["sigma2"]
    assert out["1"]["cov"] == out["2"]["cov"]
    # On this BLAS the plain products do move with the thread count (where they do not, the
    # test still checks the bits above; it cannot tell the two implementations apart there).
    print(
        "BLAS r @ r and (H/2)' H the same on 1 and 2 threads:", out["1"]["blas"] == out["2"]["blas"]
    )
