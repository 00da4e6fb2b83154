"""rplik: identification and control of robot manipulators.

The RPP cylindrical manipulator of the RLSPSO paper with a correct dynamic model,
batch and recursive least-squares estimators (with PSO-tuned initial covariance),
induction-motor joint drives, encoder-log datasets and the paper's experiment.
"""

from __future__ import annotations

from rplik import exceptions
from rplik.manipulator import CylindricalManipulator, Link, default_links

__version__ = "0.1.0"

__all__ = [
    "CylindricalManipulator",
    "Link",
    "__version__",
    "default_links",
    "exceptions",
]
