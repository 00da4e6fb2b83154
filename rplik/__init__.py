"""rplik: identification and control of robot manipulators.

The RPP cylindrical manipulator of the RLSPSO paper with a correct dynamic model,
batch and recursive least-squares estimators (with PSO-tuned initial covariance),
induction-motor joint drives, encoder-log datasets and the paper's experiment.
"""

from __future__ import annotations

import time as _time

#: The wall clock (``time.time()``, s) and this process's CPU time (``time.process_time()``, s)
#: when ``import rplik`` began: the earliest instant rplik's own code runs. The command line's
#: start-up is timed from here (:func:`rplik.reproduce.timing.interpreter_start`).
_IMPORT_STARTED = (_time.time(), _time.process_time())

import importlib  # noqa: E402
from typing import TYPE_CHECKING, Any  # noqa: E402

# The one place the version is written: pyproject.toml reads it (dynamic version), CHANGELOG.md
# says what each version added.
__version__ = "0.1.0"

#: Public names and the module each comes from. They are imported on first use (PEP 562), so
#: that ``import rplik`` and ``rplik --help`` do not load numba and the estimators' kernels.
_LAZY = {
    "PSO_PRESETS": "rplik.filters",
    "BatchLeastSquares": "rplik.filters",
    "FilterResult": "rplik.filters",
    "PSOResult": "rplik.filters",
    "PSOSettings": "rplik.filters",
    "PSOTunedRLS": "rplik.filters",
    "RecursiveLeastSquares": "rplik.filters",
    "ScalarP0Search": "rplik.filters",
    "search_scalar_p0": "rplik.filters",
    "CylindricalManipulator": "rplik.manipulator",
    "Link": "rplik.manipulator",
    "default_links": "rplik.manipulator",
    # needs Pinocchio (the 'robots' extra), so it is not in __all__
    "SerialManipulator": "rplik.robots",
}

if TYPE_CHECKING:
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


def __getattr__(name: str) -> Any:
    if name in ("exceptions", "metrics"):
        return importlib.import_module(f"rplik.{name}")
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'rplik' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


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
