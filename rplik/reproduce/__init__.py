"""The paper's experiment (Section 5): ``rplik reproduce`` and its building blocks."""

from rplik.reproduce.experiment import (
    CaseResult,
    ExperimentConfig,
    ExperimentResult,
    MethodResult,
    run_experiment,
)

__all__ = ["CaseResult", "ExperimentConfig", "ExperimentResult", "MethodResult", "run_experiment"]
