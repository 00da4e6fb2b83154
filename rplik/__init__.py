"""rplik: identification and control of robot manipulators.

The RPP cylindrical manipulator of the RLSPSO paper with a correct dynamic model,
batch and recursive least-squares estimators (with PSO-tuned initial covariance),
induction-motor joint drives, encoder-log datasets and the paper's experiment.
"""

from __future__ import annotations

from rplik import exceptions, metrics
from rplik.filters import (
    PSO_PRESETS,
    BatchLeastSquares,
    FilterResult,
    PSOResult,
    PSOSettings,
    PSOTunedRLS,
    RecursiveLeastSquares,
    ScalarP0Search,
    search_scalar_p0,
)
from rplik.manipulator import CylindricalManipulator, Link, default_links

# The one place the version is written: pyproject.toml reads it (dynamic version), CHANGELOG.md
# says what each version added.
__version__ = "0.1.0"


def __getattr__(name: str):  # type: ignore[no-untyped-def]
    # SerialManipulator needs Pinocchio (the 'robots' extra): import it only when asked for.
    if name == "SerialManipulator":
        from rplik.robots import SerialManipulator

        return SerialManipulator
    raise AttributeError(f"module 'rplik' has no attribute {name!r}")


__all__ = [
    "PSO_PRESETS",
    "BatchLeastSquares",
    "CylindricalManipulator",
    "FilterResult",
    "Link",
    "PSOResult",
    "PSOSettings",
    "PSOTunedRLS",
    "RecursiveLeastSquares",
    "ScalarP0Search",
    "__version__",
    "default_links",
    "exceptions",
    "metrics",
    "search_scalar_p0",
]
