"""The ``rplik`` command line.

Each subcommand lives in its own module of this package with a ``register(subparsers)``
function that adds its parser and sets ``func``; ``func(args)`` returns the exit code.
Subcommand modules import their heavy dependencies inside ``func`` so that
``rplik --help`` stays fast. Nothing else in rplik imports this package.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from rplik import __version__
from rplik.cli._warnings import cli_warnings
from rplik.exceptions import RplikError

__all__ = ["build_parser", "main"]

#: Subcommand modules, in the order ``rplik --help`` lists them.
SUBCOMMANDS: tuple[str, ...] = (
    "reproduce",
    "simulate",
    "identify",
    "calibrate",
    "motor",
    "export-c",
    "datasets",
)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="rplik",
        description="Identification and control of robot manipulators (the RLSPSO paper, done right).",
    )
    parser.add_argument("--version", action="version", version=f"rplik {__version__}")
    parser.add_argument("--debug", action="store_true", help=DEBUG_HELP)
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in SUBCOMMANDS:
        importlib.import_module(f"rplik.cli.{name.replace('-', '_')}").register(subparsers)
    for sub in subparsers.choices.values():  # also accepted after the subcommand
        sub.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help=DEBUG_HELP)
    return parser


DEBUG_HELP = "on an error, show Python's traceback instead of a one-paragraph message"


def _numerical_errors() -> tuple[type[BaseException], ...]:
    errors: list[type[BaseException]] = [FloatingPointError, OverflowError, ZeroDivisionError]
    numpy = sys.modules.get("numpy")
    if numpy is not None:
        errors.append(numpy.linalg.LinAlgError)
    return tuple(errors)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code.

    Exit codes: 0 success; 2 for a mistake in the options or the input (bad option, malformed
    or unreadable log, an output that exists without ``--force``, a missing or full output
    folder, input values that break the numerics), with a one-paragraph message on stderr and
    no traceback; 1 for anything else (a bug in rplik, or a computation that did not
    converge), with one line and a hint to rerun with ``--debug`` for the traceback; 130 on
    Ctrl-C. Every warning is one ``warning: <message>`` line on stderr while the command
    runs (:func:`rplik.cli._warnings.cli_warnings`); Python's format is restored afterwards.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    name = f"rplik {args.command}"
    try:
        with cli_warnings():
            return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print(f"{name}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:
        if getattr(args, "debug", False):
            raise
        return _report(name, exc)


def _report(name: str, exc: Exception) -> int:
    """Print one message for ``exc``; return the exit code."""
    if isinstance(exc, RplikError):
        print(f"{name}: error: {exc}", file=sys.stderr)
        return 2 if isinstance(exc, (ValueError, OSError)) else 1
    if isinstance(exc, OSError):  # a file the user named: missing, unreadable, ...
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"{name}: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2
    if isinstance(exc, _numerical_errors()):
        print(
            f"{name}: error: the computation broke down on this input "
            f"({type(exc).__name__}: {exc}); check the log for huge, tiny or degenerate values",
            file=sys.stderr,
        )
        return 2
    first = str(exc).splitlines()[0] if str(exc) else ""
    print(
        f"{name}: internal error: {type(exc).__name__}: {first} (rerun with --debug for the "
        "traceback, and please report it)",
        file=sys.stderr,
    )
    return 1
