"""PSOTunedRLS scores a revisited swarm position once, with results bit-identical to scoring all."""

from __future__ import annotations

import numpy as np

from rplik.filters import PSOTunedRLS
from rplik.filters.pso import _global_best_pso, _quiet_pyswarms, isolated_global_rng
from rplik.filters.search import PredictionCost


def _data() -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(4)
    t = np.linspace(0.0, 6.0 * np.pi, 600)
    hs = np.column_stack([np.cos(t), np.sin(t), 0.1 * t, np.ones_like(t)])
    zs = hs @ rng.normal(size=(4, 3)) + 0.05 * rng.normal(size=(600, 3))
    return zs, hs


def test_paper_preset_revisits_positions_and_matches_scoring_every_particle() -> None:
    zs, hs = _data()
    est = PSOTunedRLS(4, 3, shared_regressor=True, preset="paper", n_particles=20, seed=3)
    res = est.tune(zs, hs)
    s = res.settings
    # the diverging swarm sits on the bounds: fewer filters than particles x iterations x runs
    assert res.n_evaluations < s.n_particles * s.iters * s.n_runs
    # the same swarms, every particle scored every time (pyswarms driven directly)
    cost = PredictionCost(zs, hs, 4, 3, True)
    GlobalBestPSO = _global_best_pso()
    for i, seed in enumerate(res.run_seeds):
        with isolated_global_rng(int(seed)), _quiet_pyswarms():
            opt = GlobalBestPSO(
                n_particles=s.n_particles,
                dimensions=4,
                options={"c1": s.c1, "c2": s.c2, "w": s.w},
                bounds=(np.full(4, s.bounds[0]), np.full(4, s.bounds[1])),
                bh_strategy=s.bh_strategy,
                velocity_clamp=s.velocity_clamp,
            )
            best, pos = opt.optimize(
                lambda p: cost(p, np.ones(len(p))), iters=s.iters, verbose=False
            )
        assert best == res.run_costs[i]
        assert np.array_equal(pos, res.run_positions[i])
        assert np.array_equal(np.asarray(opt.cost_history), res.run_histories[i])
    assert cost.n_evaluations == s.n_particles * s.iters * s.n_runs
