"""Draw figures in worker processes while the experiment goes on.

matplotlib draws in Python under the GIL, so threads would not draw two figures at once;
processes do. Where ``fork`` exists and no estimator kernel has started its threads yet (the command line
makes the writer first), the workers are forked and inherit the imported matplotlib (no import
cost); otherwise they are spawned.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
import time
from collections.abc import Iterable
from pathlib import Path
from types import TracebackType
from typing import Any

from rplik._atomic import atomic_write
from rplik.reproduce.render import FigureSpec, draw

__all__ = ["FigureWriter", "available_cpus"]


def available_cpus() -> int:
    """CPUs this process may run on (its affinity where the OS tells it)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _start_method() -> str:
    """``fork`` while no estimator kernel has started its threads, else ``spawn``.

    Forking a process whose numba thread pool runs is unsafe; the command line makes its
    writer before the first kernel runs, a long-lived caller (a test session) may not.
    """
    if "fork" not in multiprocessing.get_all_start_methods():
        return "spawn"
    parallel = sys.modules.get("numba.np.ufunc.parallel")
    return "spawn" if getattr(parallel, "_is_initialized", False) else "fork"


def _timed_draw(spec: FigureSpec) -> tuple[Path, bytes, float]:
    start = time.perf_counter()
    png = draw(spec)
    return spec.path, png, time.perf_counter() - start


class FigureWriter:
    """Queue figure specs as they become ready; :meth:`close` waits and returns the paths.

    The workers draw; this process writes each PNG (atomically, so inside an
    :func:`rplik._atomic.output_set` the figures belong to the command's set).

    Parameters
    ----------
    workers : int
        Worker processes; 1 draws each figure in this process, in :meth:`submit`.
    overwrite : bool, default True
        Replace existing figure files (the command line checked beforehand that it may).

    Attributes
    ----------
    draw_s : float
        Seconds spent drawing, summed over the workers (known after :meth:`close`).
    inline_s : float
        Wall seconds this process spent in :meth:`submit` (drawing, with one worker).

    Examples
    --------
    >>> writer = FigureWriter(workers=1)
    >>> writer.close()
    []
    """

    def __init__(self, workers: int = 1, *, overwrite: bool = True) -> None:
        self.workers = max(1, int(workers))
        self.overwrite = overwrite
        self.draw_s = 0.0
        self.inline_s = 0.0
        self._done: list[tuple[Path, float]] = []
        self._pending: list[Any] = []
        self._pool: Any = None
        if self.workers > 1:
            # Import what the workers use before they fork (fork: inherited, not re-imported).
            import matplotlib.backends.backend_agg
            import matplotlib.figure  # noqa: F401

            context = multiprocessing.get_context(_start_method())
            self._pool = context.Pool(self.workers)  # every worker starts now

    def submit(self, specs: Iterable[FigureSpec]) -> None:
        """Draw ``specs`` (in the workers, or here with one worker)."""
        start = time.perf_counter()
        specs = list(specs)
        if self._pool is None:
            for spec in specs:
                self._write(*_timed_draw(spec))
        elif specs:
            self._pending.append(self._pool.map_async(_timed_draw, specs, chunksize=1))
        self.inline_s += time.perf_counter() - start

    def close(self) -> list[Path]:
        """Wait for every figure; return their paths in submission order."""
        for job in self._pending:
            for drawn in job.get():
                self._write(*drawn)
        self._pending.clear()
        if self._pool is not None:
            self._pool.close()
            self._pool.join()
            self._pool = None
        self.draw_s = sum(seconds for _, seconds in self._done)
        return [path for path, _ in self._done]

    def _write(self, path: Path, png: bytes, seconds: float) -> None:
        atomic_write(path, png, overwrite=self.overwrite)
        self._done.append((path, seconds))

    def __enter__(self) -> FigureWriter:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if self._pool is not None:  # an error (or close() not called): stop the workers
            self._pool.terminate()
            self._pool.join()
            self._pool = None
