"""Wall-clock accounting of a reproduction: the whole command and each phase's share."""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Iterator

__all__ = ["Phases", "interpreter_start", "process_start"]


def process_start() -> float | None:
    """When this process started, as a ``time.time()`` value (s), or None where unknown.

    Read from ``/proc`` (Linux: the process's start in clock ticks since boot against the
    uptime, 10 ms resolution), so it includes the interpreter's start-up and every import
    before ``main()`` runs.

    Examples
    --------
    >>> import time
    >>> start = process_start()
    >>> start is None or 0.0 <= time.time() - start < 3600.0
    True
    """
    try:
        with open("/proc/self/stat", encoding="ascii") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
        with open("/proc/uptime", encoding="ascii") as fh:
            uptime = float(fh.read().split()[0])
        ticks = os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError, AttributeError):
        return None
    started_after_boot = int(fields[19]) / ticks  # field 22 of stat; 2 fields precede ")"
    return time.time() - (uptime - started_after_boot)


def interpreter_start() -> tuple[float, str]:
    """When this process's Python interpreter started, as a ``time.time()`` value (s), and how.

    The operating system records when a process was created, not when it last ran ``exec``: a
    shell that runs the last command of ``pip install . && rplik reproduce`` in its own process
    hands its start (before pip) to rplik. So the start-up is timed from the first line of
    ``rplik/__init__.py`` (wall clock), and the interpreter's own boot before it is the smaller
    of the wall time since the process started and the CPU time the process had used by then
    (a shell waiting for pip uses next to none; Python's boot is CPU-bound, tens of ms).

    Returns
    -------
    start : float
        The interpreter's start, s since the epoch.
    source : str
        ``"process start"`` where the process's start was the interpreter's, else
        ``"rplik's import less the process's CPU time"``.

    Examples
    --------
    >>> import time
    >>> start, source = interpreter_start()
    >>> 0.0 <= time.time() - start < 3600.0, source in ("process start",
    ...                                                 "rplik's import less the process's CPU time")
    (True, True)
    """
    import rplik

    imported_wall, imported_cpu = rplik._IMPORT_STARTED
    started = process_start()
    if started is not None and imported_wall - started <= imported_cpu:
        return min(started, imported_wall), "process start"
    return imported_wall - imported_cpu, "rplik's import less the process's CPU time"


class Phases:
    """Named wall-clock durations, summed over repeated entries, in first-entry order.

    Examples
    --------
    >>> phases = Phases()
    >>> with phases("load"):
    ...     pass
    >>> phases.add("load", 0.5)
    >>> list(phases.seconds), phases.seconds["load"] >= 0.5
    (['load'], True)
    """

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}

    def add(self, name: str, seconds: float) -> None:
        """Add ``seconds`` to phase ``name``."""
        self.seconds[name] = self.seconds.get(name, 0.0) + seconds

    @contextlib.contextmanager
    def __call__(self, name: str) -> Iterator[None]:
        """Time the block as (part of) phase ``name``."""
        start = time.perf_counter()
        try:
            yield
        finally:
            self.add(name, time.perf_counter() - start)
