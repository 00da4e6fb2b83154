"""The paper's exhaustive scalar-P0 search."""

from __future__ import annotations

import numpy as np
import pytest
from filters_data import make_problem

from rplik.exceptions import ParameterError
from rplik.filters import PAPER_P0_GRID, PredictionCost, RecursiveLeastSquares, search_scalar_p0


def test_grid_costs_equal_individual_filters(rng):
    zs, Hs, _ = make_problem(rng, 200, 4, 3, True, noise=0.5)
    res = search_scalar_p0(zs, Hs, [0.05, 0.5, 5.0, 50.0], lam=0.99, shared_regressor=True)
    sst = np.sum((zs - zs.mean(axis=0)) ** 2, axis=0)
    for p, J in zip(res.grid, res.costs, strict=True):
        out = RecursiveLeastSquares(4, 3, lam=0.99, P0=p, shared_regressor=True).batch_filter(
            zs, Hs
        )
        np.testing.assert_allclose(J, np.mean(np.sum(out.y**2, axis=0) / sst), rtol=1e-12)
    assert res.best_p0 == res.grid[np.argmin(res.costs)]


def test_stacked_rows_and_default_grid(rng):
    zs, Hs, _ = make_problem(rng, 100, 3, 2, False)
    res = search_scalar_p0(zs, Hs)
    np.testing.assert_array_equal(res.grid, PAPER_P0_GRID)
    assert res.grid[4] == pytest.approx(4.999) and res.grid[8] == pytest.approx(8.999)
    assert res.r2.shape == (50, 2)


def test_bad_grid(rng):
    zs, Hs, _ = make_problem(rng, 20, 2, 1, False)
    with pytest.raises(ParameterError, match="'grid'"):
        search_scalar_p0(zs, Hs, [1.0, -1.0])
    with pytest.raises(ParameterError, match="'lam'"):
        search_scalar_p0(zs, Hs, lam=0.0)


@pytest.mark.parametrize("shared", [True, False])
def test_threads_give_the_serial_costs_bit_for_bit(rng, shared):
    n, M = 300, 3
    Hs = rng.normal(size=(n, M)) if shared else rng.normal(size=(n, 2, M))
    zs = rng.normal(size=(n, 2))
    P0 = rng.uniform(0.1, 10.0, size=(7, M))
    lam = rng.uniform(0.9, 1.0, size=7)
    serial = PredictionCost(zs, Hs, M, 2, shared, threads=1).sse(P0, lam)
    for threads in (2, 3, 16):
        np.testing.assert_array_equal(
            PredictionCost(zs, Hs, M, 2, shared, threads=threads).sse(P0, lam), serial
        )


@pytest.mark.parametrize("threads", [0, 1.5, True])
def test_bad_threads(rng, threads):
    Hs = rng.normal(size=(20, 2))
    with pytest.raises(ParameterError, match="'threads'"):
        PredictionCost(Hs[:, 0], Hs, 2, 1, False, threads=threads)


def test_repeated_settings_are_run_once_and_score_the_same(rng):
    Hs = rng.normal(size=(200, 3))
    zs = Hs @ np.array([1.0, -1.0, 0.5]) + 0.1 * rng.normal(size=200)
    cost = PredictionCost(zs, Hs, 3, 1, False)
    P0 = rng.uniform(0.1, 10.0, size=(4, 3))
    rows = P0[[0, 1, 0, 2, 3, 3, 1]]
    lam = np.array([1.0, 0.95, 1.0, 1.0, 0.9, 0.9, 0.95])
    repeated = cost.sse(rows, lam)
    alone = np.vstack([cost.sse(rows[i : i + 1], lam[i : i + 1]) for i in range(len(rows))])
    np.testing.assert_array_equal(repeated, alone)
    assert cost.n_evaluations == 2 * len(rows)
