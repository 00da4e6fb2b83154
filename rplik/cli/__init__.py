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
from rplik.exceptions import RplikError

__all__ = ["build_parser", "main"]

#: Subcommand modules, in the order ``rplik --help`` lists them.
SUBCOMMANDS: tuple[str, ...] = ("reproduce", "simulate", "identify")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="rplik",
        description="Identification and control of robot manipulators (the RLSPSO paper, done right).",
    )
    parser.add_argument("--version", action="version", version=f"rplik {__version__}")
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in SUBCOMMANDS:
        importlib.import_module(f"rplik.cli.{name}").register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code.

    Bad options and bad input data exit with 2 and a one-paragraph message on
    stderr (no traceback); other rplik errors exit with 1.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except RplikError as exc:
        print(f"rplik {args.command}: error: {exc}", file=sys.stderr)
        return 2 if isinstance(exc, ValueError) else 1
    except KeyboardInterrupt:
        print(f"rplik {args.command}: interrupted", file=sys.stderr)
        return 130
