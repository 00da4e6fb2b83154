"""Argument types shared by the subcommands: argparse turns their errors into exit code 2."""

from __future__ import annotations

import argparse
import math

__all__ = ["HelpFormatter", "nonneg_float", "positive_float", "positive_int"]


class HelpFormatter(argparse.HelpFormatter):
    """Shows each option's default after its help, unless the help already states it.

    Like :class:`argparse.ArgumentDefaultsHelpFormatter`, but silent for flags and for
    options without a default (their help says in words what happens when they are left out).
    """

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if (
            "default" in text
            or any(action.default is v for v in (None, False, argparse.SUPPRESS))
            or isinstance(action, (argparse._StoreTrueAction, argparse._StoreFalseAction))
            or not action.option_strings
        ):
            return text
        return text + " (default: %(default)s)"


def nonneg_float(text: str) -> float:
    """A finite number >= 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (value >= 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"expected a finite non-negative number, got {text!r}")
    return value


def positive_float(text: str) -> float:
    """A finite number > 0."""
    value = nonneg_float(text)
    if value == 0:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def positive_int(text: str) -> int:
    """An integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return value


def three_floats(text: str, *, nonneg: bool = False) -> tuple[float, float, float]:
    """Three comma-separated finite numbers, one per joint of the RPP arm (``>= 0`` if asked)."""
    parts = text.split(",")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"expected three numbers J1,J2,J3, got {text!r}")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected three numbers J1,J2,J3, got {text!r}") from None
    if not all(math.isfinite(v) and (v >= 0 or not nonneg) for v in values):
        kind = "finite non-negative" if nonneg else "finite"
        raise argparse.ArgumentTypeError(f"expected three {kind} numbers, got {text!r}")
    return values  # type: ignore[return-value]


def three_nonneg_floats(text: str) -> tuple[float, float, float]:
    """Three comma-separated finite numbers ``>= 0``."""
    return three_floats(text, nonneg=True)
