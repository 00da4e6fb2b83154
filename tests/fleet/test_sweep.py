"""sweep: a seeded study over method x λ x P0 x bounds x window x seed, serial = distributed."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from rplik.exceptions import ParameterError
from rplik.fleet import identify_log
from rplik.fleet.sweep import sweep

PSO = {"n_particles": 5, "iters": 2}


@pytest.fixture(scope="module")
def study(fleet_dir):
    folder, _ = fleet_dir
    log = str(folder / "robot-0000.csv")
    kw = dict(
        methods=["ls", "rls", "rlspso"],
        lam=[1.0, 0.999],
        bounds=[(0.01, 100.0), (1.0, 1e4)],
        window=[None, 8.0],
        seed=[0, 1],
        pso=PSO,
        progress=False,
    )
    return log, kw, sweep(log, **kw)


@pytest.mark.slow
def test_grid_and_tidy_shape(study):
    _, _, table = study
    points = table.drop_duplicates("point")
    # ls: 2 windows; rls: 2 λ x 2 windows; rlspso: 2 λ x 2 bounds x 2 windows x 2 seeds
    assert len(points) == 2 + 4 + 16
    assert (points["status"] == "ok").all()
    assert len(table) == len(points) * 14  # 14 parameters of the RPP arm
    assert set(table.columns) >= {"point", "method", "lam", "P0", "bounds_low", "window",
                                  "seed", "parameter", "estimate", "std"}  # fmt: skip
    ls = points[points["method"] == "ls"]
    assert ls["n_rows"].iloc[1] < ls["n_rows"].iloc[0]  # the 8 s window uses fewer rows


@pytest.mark.slow
def test_points_are_the_single_identifications(study):
    log, _, table = study
    row = table[(table["method"] == "rlspso") & (table["seed"] == 1) & (table["lam"] == 0.999)]
    row = row[(row["bounds_low"] == 1.0) & (row["window"] == 8.0)]
    rec = identify_log(
        log, method="rlspso", lam=0.999, seed=1, window=8.0, pso={**PSO, "bounds": (1.0, 1e4)}
    )
    got = row.set_index("parameter")["estimate"]
    assert all(got[k] == rec[k] for k in got.index)


@pytest.mark.slow
def test_distributed_equals_serial(study, client):
    log, kw, table = study
    pd.testing.assert_frame_equal(sweep(log, client=client, **kw), table, check_exact=True)


@pytest.mark.slow
def test_seeds_matter_only_for_the_swarm(study):
    _, _, table = study
    pso = table[(table["method"] == "rlspso") & (table["parameter"] == "ZZR")]
    by_seed = pso.pivot_table(index=["lam", "bounds_low", "window"], columns="seed",
                              values="estimate")  # fmt: skip
    assert not np.allclose(by_seed[0.0], by_seed[1.0], rtol=0, atol=0)


def test_bad_method(fleet_dir):
    folder, _ = fleet_dir
    with pytest.raises(ParameterError, match="'methods'"):
        sweep(str(folder / "robot-0000.csv"), methods=["kalman"], progress=False)
