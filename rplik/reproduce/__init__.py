"""The paper's experiment (Section 5): ``rplik reproduce`` and its building blocks.

The names below are imported on first use, so that a worker process drawing figures
(:mod:`rplik.reproduce.figures`) does not load the estimators.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from rplik.reproduce.experiment import (
        CaseResult,
        ExperimentConfig,
        ExperimentResult,
        MethodResult,
        run_experiment,
    )

__all__ = ["CaseResult", "ExperimentConfig", "ExperimentResult", "MethodResult", "run_experiment"]


def __getattr__(name: str) -> Any:
    if name in __all__:
        return getattr(importlib.import_module("rplik.reproduce.experiment"), name)
    raise AttributeError(f"module 'rplik.reproduce' has no attribute {name!r}")
