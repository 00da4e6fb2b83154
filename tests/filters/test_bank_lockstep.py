"""The lock-step bank kernel against one filter run alone, bit for bit.

``rls_bank_sse_r1`` runs the filters of a bank side by side with the filter index last (SIMD
over the filters); it is the one place outside ``step.py`` that writes the RLS update, and
these tests are what keeps the two the same: for every filter, its sum of squared a-priori
errors equals, exactly, the sum of the squared innovations that
:class:`~rplik.filters.RecursiveLeastSquares` (``step_r1``) gives for that filter alone.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from rplik.filters import PredictionCost, RecursiveLeastSquares, _kernels


def _alone(zs, Hs, p0, lam, x0, max_trace, k0):
    """Sum over samples >= k0 of the squared innovations of one filter, per output."""
    rls = RecursiveLeastSquares(
        Hs.shape[1], zs.shape[1], lam=lam, P0=np.diag(p0), shared_regressor=True,
        x0=x0[:, 0] if zs.shape[1] == 1 else x0,
        max_trace=max_trace,
    )  # fmt: skip
    y = rls.batch_filter(zs, Hs).y.reshape(len(zs), -1)
    out = np.zeros(zs.shape[1])
    for k in range(k0, len(zs)):  # in sample order, as the kernel adds them
        out += y[k] * y[k]
    return out


@settings(max_examples=40, deadline=None)
@given(
    # each (M, q) is a compilation of its own (sizes fixed at compile time): a few shapes,
    # the paper's (4, 3) among them, keep the test's first run short
    shape=st.sampled_from([(4, 3), (2, 1), (3, 2)]),
    B=st.integers(1, 11),
    n=st.integers(3, 40),
    seed=st.integers(0, 2**32 - 1),
    bounded=st.booleans(),
)
def test_every_filter_of_the_bank_is_the_filter_alone(shape, B, n, seed, bounded):
    M, q = shape
    rng = np.random.default_rng(seed)
    Hs = rng.normal(size=(n, M))
    zs = Hs @ rng.normal(size=(M, q)) + 0.1 * rng.normal(size=(n, q))
    P0 = 10.0 ** rng.uniform(-2, 3, size=(B, M))
    lams = rng.uniform(0.9, 1.0, size=B)
    x0 = rng.normal(size=(M, q))
    max_trace = float(rng.uniform(1, 100)) if bounded else None
    k0 = int(rng.integers(0, n - 2))
    sse = np.empty((B, q))
    _kernels.rls_bank_sse_r1(
        P0, lams, x0, zs, Hs, max_trace or 0.0, k0, 0, B, sse, _kernels.static_dims(M, q)
    )
    for b in range(B):
        np.testing.assert_array_equal(sse[b], _alone(zs, Hs, P0[b], lams[b], x0, max_trace, k0))


def test_slices_and_threads_do_not_change_a_bit():
    rng = np.random.default_rng(3)
    Hs = rng.normal(size=(500, 4))
    zs = Hs @ rng.normal(size=(4, 3))
    P0 = 10.0 ** rng.uniform(-2, 2, size=(23, 4))
    one = PredictionCost(zs, Hs, 4, 3, True, threads=1)
    three = PredictionCost(zs, Hs, 4, 3, True, threads=3)
    np.testing.assert_array_equal(one.sse(P0, 1.0), three.sse(P0, 1.0))
    for b0, b1 in ((0, 1), (5, 13), (22, 23)):
        part = np.empty((23, 3))
        _kernels.rls_bank_sse_r1(
            P0, np.ones(23), np.zeros((4, 3)), zs, Hs, 0.0, 0, b0, b1, part,
            _kernels.static_dims(4, 3),
        )  # fmt: skip
        np.testing.assert_array_equal(part[b0:b1], one.sse(P0, 1.0)[b0:b1])


def test_a_diverging_filter_is_inf_and_leaves_its_neighbours_alone():
    rng = np.random.default_rng(4)
    Hs = rng.normal(size=(200, 2)) * 1e100
    zs = Hs @ np.ones((2, 1))
    P0 = np.array([[1.0, 1.0], [1e300, 1e300], [2.0, 2.0]])
    sse = PredictionCost(zs, Hs, 2, 1, True, threads=1).sse(P0, [1.0, 0.5, 1.0])
    assert np.isinf(sse[1]).all()
    lone = PredictionCost(zs, Hs, 2, 1, True, threads=1).sse(P0[[0, 2]], 1.0)
    np.testing.assert_array_equal(sse[[0, 2]], lone)
