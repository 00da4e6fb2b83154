"""Generic linear-in-parameters estimators: batch LS, RLS with forgetting, PSO-tuned RLS.

Nothing here knows about robots: any problem ``z_k = H_k x + e_k`` fits. The shapes are listed
in :mod:`rplik.filters.base`.
"""

from __future__ import annotations

from rplik.filters.base import FilterResult
from rplik.filters.rls import RecursiveLeastSquares

__all__ = ["FilterResult", "RecursiveLeastSquares"]
