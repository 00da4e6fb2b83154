"""Argument checking shared by rplik's public functions.

Messages follow one format, naming the argument, the expected value and what was
received: ``"The 'lam' parameter of RecursiveLeastSquares must be a float in (0, 1]. Got 1.2 instead."``
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik.exceptions import NonFiniteError, ParameterError, ShapeError

__all__ = [
    "as_finite_array",
    "as_float_array",
    "as_trajectory",
    "check_choice",
    "check_in_interval",
    "check_integer",
    "check_positive",
]


def as_float_array(
    value: ArrayLike,
    name: str,
    shape: Sequence[int | None] | None = None,
    owner: str | None = None,
) -> NDArray[np.float64]:
    """Convert ``value`` to a float array and check its shape (not its values).

    For callers that detect non-finite values themselves, e.g. inside a compiled loop that
    would propagate them anyway; everyone else uses :func:`as_finite_array`.

    Parameters
    ----------
    value : array_like
        The user's argument.
    name : str
        The argument's name, used in error messages.
    shape : sequence of int or None, optional
        Expected shape; ``None`` entries match any length.
    owner : str, optional
        Function or class the argument belongs to, used in error messages.

    Returns
    -------
    numpy.ndarray
        A float64 array (a copy when conversion was needed).

    Raises
    ------
    ShapeError
        If the value is not numeric or its shape differs from ``shape``.
    """
    where = f" of {owner}" if owner else ""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:  # non-numeric or ragged
        raise ShapeError(
            f"The '{name}' argument{where} must be an array of numbers. Got {value!r} instead."
        ) from exc
    if shape is not None:
        ok = arr.ndim == len(shape) and all(
            s is None or s == n for s, n in zip(shape, arr.shape, strict=False)
        )
        if not ok:
            expected = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ")"
            if len(shape) == 1:
                expected = expected[:-1] + ",)"
            raise ShapeError(
                f"The '{name}' argument{where} must have shape {expected}. "
                f"Got shape {arr.shape} instead."
            )
    return arr


def as_finite_array(
    value: ArrayLike,
    name: str,
    shape: Sequence[int | None] | None = None,
    owner: str | None = None,
) -> NDArray[np.float64]:
    """Convert ``value`` to a float array, checking its shape and that it is finite.

    Parameters
    ----------
    value : array_like
        The user's argument.
    name : str
        The argument's name, used in error messages.
    shape : sequence of int or None, optional
        Expected shape; ``None`` entries match any length.
    owner : str, optional
        Function or class the argument belongs to, used in error messages.

    Returns
    -------
    numpy.ndarray
        A float64 array (a copy when conversion was needed).

    Raises
    ------
    ShapeError
        If the shape differs from ``shape``.
    NonFiniteError
        If the array holds NaN or infinity.
    """
    arr = as_float_array(value, name, shape, owner)
    where = f" of {owner}" if owner else ""
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))
        first = tuple(int(i) for i in bad[0]) if arr.ndim else ()
        raise NonFiniteError(
            f"The '{name}' argument{where} must be finite. "
            f"Got {bad.shape[0]} NaN or infinite value(s), the first at index {first}."
        )
    return arr


def as_trajectory(
    value: ArrayLike, name: str, width: int = 3, owner: str | None = None
) -> tuple[NDArray[np.float64], bool]:
    """Accept one sample ``(width,)`` or a trajectory ``(n, width)``.

    Returns
    -------
    arr : numpy.ndarray
        Always 2-D, shape ``(n, width)``.
    single : bool
        True when the input was one sample, so results can be squeezed back.
    """
    try:
        ndim = np.ndim(value)
    except ValueError:  # ragged nested sequences
        ndim = -1
    if ndim == 1:
        out = as_finite_array(value, name, (width,), owner)
        return out[None, :], True
    out = as_finite_array(value, name, (None, width), owner)
    return out, False


def check_positive(value: float, name: str, owner: str | None = None, strict: bool = True) -> float:
    """Check that a scalar is a finite real number greater than (or equal to) zero."""
    where = f" of {owner}" if owner else ""
    kind = "a positive" if strict else "a non-negative"
    try:
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise ParameterError(
            f"The '{name}' parameter{where} must be {kind} float. Got {value!r} instead."
        ) from exc
    if not np.isfinite(x) or (x <= 0 if strict else x < 0):
        raise ParameterError(
            f"The '{name}' parameter{where} must be {kind} float. Got {value!r} instead."
        )
    return x


def check_in_interval(
    value: float,
    name: str,
    low: float,
    high: float,
    owner: str | None = None,
    closed: str = "both",
) -> float:
    """Check that a scalar lies in an interval.

    ``closed`` is one of ``"both"``, ``"left"``, ``"right"``, ``"neither"``.
    """
    where = f" of {owner}" if owner else ""
    left = "[" if closed in ("both", "left") else "("
    right = "]" if closed in ("both", "right") else ")"
    text = f"The '{name}' parameter{where} must be a float in {left}{low:g}, {high:g}{right}."
    try:
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{text} Got {value!r} instead.") from exc
    lo_ok = x >= low if left == "[" else x > low
    hi_ok = x <= high if right == "]" else x < high
    if not (np.isfinite(x) and lo_ok and hi_ok):
        raise ParameterError(f"{text} Got {value!r} instead.")
    return x


def check_integer(
    value: object, name: str, owner: str | None = None, minimum: int | None = None
) -> int:
    """Check that ``value`` is an integer (not a bool or a float), at least ``minimum``."""
    where = f" of {owner}" if owner else ""
    bound = "" if minimum is None else f" >= {minimum}"
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ParameterError(
            f"The '{name}' parameter{where} must be an int{bound}. Got {value!r} instead."
        )
    if minimum is not None and value < minimum:
        raise ParameterError(
            f"The '{name}' parameter{where} must be an int{bound}. Got {value!r} instead."
        )
    return int(value)


def check_choice(value: object, name: str, choices: Sequence[object], owner: str | None = None):  # type: ignore[no-untyped-def]
    """Check that ``value`` is one of ``choices``; returns it."""
    where = f" of {owner}" if owner else ""
    if not any(value == c and type(value) is type(c) for c in choices):
        raise ParameterError(
            f"The '{name}' parameter{where} must be one of {list(choices)}. Got {value!r} instead."
        )
    return value
