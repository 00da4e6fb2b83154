"""A fleet model (``model=`` callable) whose worker process dies on one log: a native crash.

Module level so that Dask's worker processes can import it (tests/fleet/test_faults.py).
"""

from __future__ import annotations

import os
from typing import Any

#: The log that kills the process identifying it.
DEADLY = "robot-0003.csv"


def rows_or_crash(df: Any, *, method: str, **options: Any) -> dict[str, float]:
    """The number of rows of the log; the process exits at once on :data:`DEADLY`."""
    source = str(df.attrs.get("rplik", {}).get("source", ""))
    if source.endswith(DEADLY):
        os._exit(3)  # what a segfault in a native library looks like to Dask
    return {"rows": float(len(df))}


def slow_numbers(df: Any, *, method: str, **options: Any) -> dict[str, float]:
    """Numbers read from the log, after 0.8 s of waiting: a heavy log, for the kill tests."""
    import time

    time.sleep(0.8)
    return {"rows": float(len(df)), "tau1_sum": float(df["tau1_Nm"].sum())}
