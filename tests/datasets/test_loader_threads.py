"""Loading a log starts no pyarrow CPU thread pool.

pyarrow's multi-threaded CSV reader leaves a thread pool that can still be alive when the
interpreter exits, and the process then aborts (exit 134, "terminate called without an active
exception"; apache/arrow#34314). Seen here in 1 of 20 to 60 runs of a command that loaded a
log. The loader reads serially, so no such pool exists. This is checked by counting the
process's threads: the abort itself is too rare to test.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(
    not Path("/proc/self/task").is_dir(), reason="counts threads in /proc/self/task (Linux)"
)

SCRIPT = textwrap.dedent(
    """
    import io, os, sys
    import numpy as np
    import pandas as pd
    import pyarrow.csv as pacsv
    from rplik.datasets import load_encoder_log, save_encoder_log

    def threads():
        return len(os.listdir("/proc/self/task"))

    path = save_encoder_log(
        pd.DataFrame(
            {"q1_rad": np.zeros(5000)}, index=pd.Index(np.arange(5000) * 1e-3, name="t_s")
        ),
        sys.argv[1],
    )
    # a serial read first: whatever pool a serial read starts is there before the count
    pacsv.read_csv(io.BytesIO(b"a\\n1\\n"), read_options=pacsv.ReadOptions(use_threads=False))
    before = threads()
    load_encoder_log(path)
    bad = path.with_name("bad.csv")
    bad.write_text("t\\nq1\\n" + "\\n".join(f"{k},{k}" for k in range(2000)))
    try:
        load_encoder_log(bad)
    except Exception:
        pass
    print(before, threads())
    """
)


def test_loading_starts_no_cpu_thread_pool(tmp_path: Path) -> None:
    out = subprocess.run(
        [sys.executable, "-c", SCRIPT, str(tmp_path / "log.csv")],
        capture_output=True,
        text=True,
        check=True,
        env={"OPENBLAS_NUM_THREADS": "1", "PATH": "/usr/bin:/bin", **_python_path()},
    )
    before, after = map(int, out.stdout.split())
    assert after == before, f"{after - before} thread(s) started by load_encoder_log"


def _python_path() -> dict[str, str]:
    """The checkout first on the path, as pytest has it (the subprocess imports this rplik)."""
    return {"PYTHONPATH": str(Path(__file__).resolve().parents[2])}
