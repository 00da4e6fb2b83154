"""Exceptions and warnings raised by rplik.

Every error derives from :class:`RplikError` *and* from the built-in exception a
Python user would expect, so ``except ValueError`` keeps working::

    >>> from rplik.exceptions import WorkspaceError
    >>> issubclass(WorkspaceError, ValueError)
    True
"""

from __future__ import annotations

__all__ = [
    "CommissioningError",
    "ConvergenceError",
    "DataFormatError",
    "DataFormatWarning",
    "DownloadError",
    "NonFiniteError",
    "OutputError",
    "OutputExistsError",
    "ParameterError",
    "RplikError",
    "RplikWarning",
    "ShapeError",
    "SimulationError",
    "StabilityWarning",
    "WorkspaceError",
]


class RplikError(Exception):
    """Base class of every error raised by rplik.

    Examples
    --------
    >>> from rplik.exceptions import ParameterError
    >>> issubclass(ParameterError, RplikError)  # catch RplikError to catch every rplik error
    True
    """


class ParameterError(RplikError, ValueError):
    """A parameter has a wrong value (out of range, negative mass, non-physical inertia, ...).

    Examples
    --------
    >>> from rplik.filters import RecursiveLeastSquares
    >>> try:
    ...     RecursiveLeastSquares(dim_x=2, lam=1.2)
    ... except ParameterError as exc:
    ...     print(isinstance(exc, ValueError), "'lam'" in str(exc))
    True True
    """


class ShapeError(RplikError, ValueError):
    """An array argument has the wrong shape.

    Examples
    --------
    >>> from rplik.filters import RecursiveLeastSquares
    >>> try:
    ...     RecursiveLeastSquares(dim_x=2).update(1.0, [1.0, 2.0, 3.0])
    ... except ShapeError as exc:
    ...     print(exc)
    The 'H' argument of RecursiveLeastSquares.update must have shape (2,). Got shape (3,) instead.
    """


class NonFiniteError(RplikError, ValueError):
    """An array argument holds NaN or infinity where finite numbers are required.

    Examples
    --------
    >>> from rplik.filters import RecursiveLeastSquares
    >>> try:
    ...     RecursiveLeastSquares(dim_x=2).update(float("nan"), [1.0, 2.0])
    ... except NonFiniteError as exc:
    ...     print(exc)
    The 'z' argument of RecursiveLeastSquares.update must be finite; the state was left unchanged.
    """


class WorkspaceError(RplikError, ValueError):
    """A Cartesian target or joint value lies outside the manipulator's workspace or joint limits.

    Examples
    --------
    >>> from rplik.manipulator import CylindricalManipulator
    >>> try:
    ...     CylindricalManipulator().ikine([0.0, 2.0, 0.5])  # 2 m from the axis, m
    ... except WorkspaceError as exc:
    ...     print(str(exc).split(":")[0])
    Target row 0 (px, py = [0.0, 2.0]) is outside the workspace
    """


class DataFormatError(RplikError, ValueError):
    """A data file (CSV log, sidecar metadata) is malformed.

    Parameters
    ----------
    message : str
        Summary of the failure.
    problems : list of str, optional
        Every problem found, each naming the file, line and column.

    Examples
    --------
    >>> err = DataFormatError("log.csv is malformed", ["log.csv, line 3, column 2: not a number"])
    >>> err.problems
    ['log.csv, line 3, column 2: not a number']
    >>> print(err)
    log.csv is malformed
      - log.csv, line 3, column 2: not a number
    """

    def __init__(self, message: str, problems: list[str] | None = None) -> None:
        self.problems = list(problems or [])
        text = message
        if self.problems:
            text += "\n" + "\n".join(f"  - {p}" for p in self.problems)
        super().__init__(text)


class CommissioningError(DataFormatError):
    """A commissioning test log cannot give what is asked of it.

    A signal is missing, the test is too short to excite a parameter, or a current exceeds the
    motor's rating. The message names the test and the signal; so do the attributes.

    Parameters
    ----------
    message : str
        What is wrong and what to do.
    test : str
        The test (``"dc_injection"``, ``"coast_down"``, ...).
    signal : str
        The log column (``"ia1_A"``, ``"qm1_rad"``, ...).

    Examples
    --------
    >>> err = CommissioningError("too short", test="coast_down", signal="qm1_rad")
    >>> err.test, err.signal, isinstance(err, ValueError)
    ('coast_down', 'qm1_rad', True)
    """

    def __init__(self, message: str, *, test: str, signal: str) -> None:
        self.test = test
        self.signal = signal
        super().__init__(message)


class OutputError(RplikError, OSError):
    """An output file cannot be written (missing or read-only folder, full device, ...).

    The target is left as it was: rplik writes to a temporary file and renames it.

    Examples
    --------
    >>> issubclass(OutputError, OSError)
    True
    """


class DownloadError(RplikError, OSError):
    """A remote file could not be downloaded (no network, an HTTP error, a wrong mirror).

    Nothing is left in the cache: a download is kept only once complete and verified.

    Examples
    --------
    >>> issubclass(DownloadError, OSError)
    True
    """


class OutputExistsError(OutputError, FileExistsError):
    """An output file exists and overwriting was not asked for (``--force``, ``overwrite=True``).

    Examples
    --------
    >>> issubclass(OutputExistsError, FileExistsError)
    True
    """


class ConvergenceError(RplikError, RuntimeError):
    """An iterative computation did not converge.

    Examples
    --------
    Covariance wind-up: ``P`` doubles per step (λ = 0.5) in an unexcited direction and overflows.

    >>> import numpy as np
    >>> from rplik.filters import RecursiveLeastSquares
    >>> rls = RecursiveLeastSquares(dim_x=2, lam=0.5, P0=1e300)
    >>> try:
    ...     rls.batch_filter(np.ones(40), [[1.0, 0.0]] * 40)
    ... except ConvergenceError as exc:
    ...     print(str(exc).split(" (")[0])
    The covariance P of RecursiveLeastSquares overflowed at sample 28
    """


class SimulationError(RplikError, RuntimeError):
    """A numerical simulation failed (solver error, diverging state).

    Examples
    --------
    >>> issubclass(SimulationError, RuntimeError)
    True
    """


class RplikWarning(UserWarning):
    """Base class of every warning issued by rplik.

    Examples
    --------
    >>> import warnings
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("error", RplikWarning)  # turn rplik's warnings into errors
    ...     issubclass(DataFormatWarning, RplikWarning)
    True
    """


class DataFormatWarning(RplikWarning):
    """A data file has a recoverable oddity (irregular sampling, small gaps); the message says what was done.

    Examples
    --------
    >>> import warnings
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     warnings.warn("irregular sampling: rows kept as recorded", DataFormatWarning)
    >>> caught[0].category.__name__
    'DataFormatWarning'
    """


class StabilityWarning(RplikWarning):
    """An estimated denominator is unstable: a simulation diverges, or it was projected back.

    The message names the model's orders, the polynomial and (for a recursive estimator) the
    sample.

    Examples
    --------
    >>> issubclass(StabilityWarning, RplikWarning)
    True
    """
