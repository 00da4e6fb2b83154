"""Progress of long steps on a terminal; nothing when the output goes to a file or a pipe."""

from __future__ import annotations

import contextlib
import sys
import threading
from collections.abc import Iterator

__all__ = ["working"]


@contextlib.contextmanager
def working(description: str, interval_s: float = 0.5) -> Iterator[None]:
    """Show ``description`` and the seconds elapsed on stderr while the block runs.

    For steps that cannot say how far they are (one ODE solve): a tqdm counter of elapsed
    time with tqdm's automatic mode (``disable=None``), so it is drawn only on a terminal and
    removed when the block ends.
    """
    from tqdm import tqdm

    bar = tqdm(
        desc=description, file=sys.stderr, leave=False, disable=None, bar_format="{desc} {elapsed}"
    )
    stop = threading.Event()

    def tick() -> None:
        while not stop.wait(interval_s):
            bar.refresh()

    thread = threading.Thread(target=tick, daemon=True)
    if not bar.disable:
        thread.start()
    try:
        yield
    finally:
        stop.set()
        if thread.is_alive():
            thread.join()
        bar.close()
