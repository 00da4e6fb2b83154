"""Generic linear-in-parameters estimators: batch LS, RLS with forgetting, PSO-tuned RLS.

Nothing here knows about robots: any problem ``z_k = H_k x + e_k`` fits. The shapes are listed
in :mod:`rplik.filters.base`.
"""

from __future__ import annotations

from rplik.filters.base import FilterResult
from rplik.filters.batch import BatchLeastSquares
from rplik.filters.pso import PSO_PRESETS, PSOResult, PSOSettings, PSOTunedRLS
from rplik.filters.rls import RecursiveLeastSquares
from rplik.filters.search import PAPER_P0_GRID, PredictionCost, ScalarP0Search, search_scalar_p0

__all__ = [
    "PAPER_P0_GRID",
    "PSO_PRESETS",
    "BatchLeastSquares",
    "FilterResult",
    "PSOResult",
    "PSOSettings",
    "PSOTunedRLS",
    "PredictionCost",
    "RecursiveLeastSquares",
    "ScalarP0Search",
    "search_scalar_p0",
]
