"""Exceptions and warnings raised by rplik.

Every error derives from :class:`RplikError` *and* from the built-in exception a
Python user would expect, so ``except ValueError`` keeps working::

    >>> from rplik.exceptions import WorkspaceError
    >>> issubclass(WorkspaceError, ValueError)
    True
"""

from __future__ import annotations

__all__ = [
    "ConvergenceError",
    "DataFormatError",
    "DataFormatWarning",
    "NonFiniteError",
    "NotFittedError",
    "ParameterError",
    "RplikError",
    "RplikWarning",
    "ShapeError",
    "SimulationError",
    "WorkspaceError",
]


class RplikError(Exception):
    """Base class of every error raised by rplik."""


class ParameterError(RplikError, ValueError):
    """A parameter has a wrong value (out of range, negative mass, non-physical inertia, ...)."""


class ShapeError(RplikError, ValueError):
    """An array argument has the wrong shape."""


class NonFiniteError(RplikError, ValueError):
    """An array argument holds NaN or infinity where finite numbers are required."""


class WorkspaceError(RplikError, ValueError):
    """A Cartesian target or joint value lies outside the manipulator's workspace or joint limits."""


class DataFormatError(RplikError, ValueError):
    """A data file (CSV log, sidecar metadata) is malformed.

    Parameters
    ----------
    message : str
        Summary of the failure.
    problems : list of str, optional
        Every problem found, each naming the file, line and column.
    """

    def __init__(self, message: str, problems: list[str] | None = None) -> None:
        self.problems = list(problems or [])
        text = message
        if self.problems:
            text += "\n" + "\n".join(f"  - {p}" for p in self.problems)
        super().__init__(text)


class NotFittedError(RplikError, AttributeError):
    """A result was requested from an estimator before it saw any data."""


class ConvergenceError(RplikError, RuntimeError):
    """An iterative computation did not converge."""


class SimulationError(RplikError, RuntimeError):
    """A numerical simulation failed (solver error, diverging state)."""


class RplikWarning(UserWarning):
    """Base class of every warning issued by rplik."""


class DataFormatWarning(RplikWarning):
    """A data file has a recoverable oddity (irregular sampling, small gaps); the message says what was done."""
