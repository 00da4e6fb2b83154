"""Warnings on the command line: one ``warning: <message>`` line each, on stderr.

Python's own format (``path/to/module.py:168: RplikWarning: ...`` and the source line under
it) speaks to a programmer; a command line user needs the message alone. :func:`cli_warnings`
installs that format for the duration of one CLI run and restores Python's afterwards, so
that rplik used as a library shows warnings exactly as Python does.
"""

from __future__ import annotations

import sys
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any, TextIO

__all__ = ["cli_warnings", "show_warning"]


def show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: TextIO | None = None,
    line: str | None = None,
) -> None:
    """Print ``warning: <message>`` on one line to ``file`` (default stderr).

    The signature is that of :func:`warnings.showwarning`; the category, file name, line
    number and source line are left out. A message of several lines is joined into one.
    """
    text = " ".join(str(message).split())
    stream: Any = sys.stderr if file is None else file
    try:
        stream.write(f"warning: {text}\n")
    except OSError:  # stderr closed or full: a warning is not worth a crash
        pass


@contextmanager
def cli_warnings() -> Iterator[None]:
    """Show every warning raised inside the block as :func:`show_warning` prints it.

    The warning filters and :func:`warnings.showwarning` are restored on exit.
    """
    with warnings.catch_warnings():
        warnings.showwarning = show_warning
        yield
