"""Argument checking shared by rplik's public functions.

Messages follow one format, naming the argument, the expected value and what was
received: ``"The 'lam' parameter of RecursiveLeastSquares must be a float in (0, 1]. Got 1.2 instead."``
"""

from __future__ import annotations

import operator
from collections.abc import Collection, Sequence
from typing import TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik.exceptions import NonFiniteError, ParameterError, ShapeError

__all__ = [
    "as_finite_array",
    "as_float_array",
    "as_trajectory",
    "check_choice",
    "check_in_interval",
    "check_int",
    "check_positive",
]

_T = TypeVar("_T")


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

    The parameters, the return value and the ``ShapeError`` are those of
    :func:`as_float_array`, which does the conversion and the shape check.

    Raises
    ------
    ShapeError
        If the value is not numeric or its shape differs from ``shape``.
    NonFiniteError
        If the array holds NaN or infinity, naming how many and the index of the first.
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


def check_int(value: object, name: str, owner: str | None = None, minimum: int = 1) -> int:
    """Check that ``value`` is an integer (Python or numpy, not bool) of at least ``minimum``.

    ``operator.index`` decides what an integer is (it refuses floats such as ``3.0``).

    Examples
    --------
    >>> check_int(3, "n_runs", "PSOTunedRLS")
    3
    >>> check_int(0, "n_runs", "PSOTunedRLS")
    Traceback (most recent call last):
    ...
    rplik.exceptions.ParameterError: The 'n_runs' parameter of PSOTunedRLS must be an int >= 1. Got 0 instead.
    """
    where = f" of {owner}" if owner else ""
    text = f"The '{name}' parameter{where} must be an int >= {minimum}. Got {value!r} instead."
    if isinstance(value, (bool, np.bool_)):
        raise ParameterError(text)
    try:
        n = operator.index(value)  # type: ignore[arg-type]
    except TypeError as exc:
        raise ParameterError(text) from exc
    if n < minimum:
        raise ParameterError(text)
    return n


def check_choice(value: _T, name: str, choices: Collection[_T], owner: str | None = None) -> _T:
    """Check that ``value`` is one of ``choices``; the message lists them.

    Examples
    --------
    >>> check_choice("ls", "method", ("ls", "rls"))
    'ls'
    >>> check_choice("qr", "method", ("ls", "rls"), "fit")
    Traceback (most recent call last):
    ...
    rplik.exceptions.ParameterError: The 'method' parameter of fit must be one of ['ls', 'rls']. Got 'qr' instead.
    """
    try:
        ok = value in choices
    except TypeError:  # e.g. an unhashable value tested against a set or dict
        ok = False
    if not ok:
        where = f" of {owner}" if owner else ""
        raise ParameterError(
            f"The '{name}' parameter{where} must be one of {list(choices)}. Got {value!r} instead."
        )
    return value
