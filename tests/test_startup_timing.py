"""The start-up rplik reports is its own, whatever ran before it in the process (issue 24).

A shell runs the last command of ``pip install . && rplik reproduce`` in its own process, so the
operating system's start of that process is the shell's, before pip: the report said
"start-up 77.0 s, 68 %". :func:`rplik.reproduce.timing.interpreter_start` times the start-up
from rplik's first import instead, less the CPU time the process had used by then. These tests
put a known delay before Python in the same process and check which side of it each clock
falls; they assert the order of events, not a duration.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PROBE = (
    "import json, sys; sys.path.insert(0, sys.argv[1]); "
    "from rplik.reproduce.timing import interpreter_start, process_start; "
    "start, source = interpreter_start(); "
    "print(json.dumps({'os_start': process_start(), 'start': start, 'source': source, "
    "'pid': __import__('os').getpid()}))"
)


def _chain(tmp_path: Path, delay: str) -> tuple[dict, float, int]:
    """``bash -c 'DELAY && date > marker && python PROBE'``: the probe's answer, the marker."""
    bash = shutil.which("bash")
    if bash is None or not Path("/proc/self/stat").exists():
        pytest.skip("needs bash and Linux's /proc")
    marker = tmp_path / "marker"
    script = (
        f"{delay} && python3 -c 'import time; print(repr(time.time()))' > {marker} && "
        f"echo $$ > {tmp_path / 'shell_pid'} && "
        f'"{sys.executable}" -c "{PROBE}" "{REPO}"'
    )
    run = subprocess.run([bash, "-c", script], capture_output=True, text=True, check=True)
    shell_pid = int((tmp_path / "shell_pid").read_text())
    return json.loads(run.stdout), float(marker.read_text()), shell_pid


def test_a_shell_chain_does_not_charge_what_ran_before_python(tmp_path: Path) -> None:
    # a CPU-busy child (like pip) and an idle wait (like a download), then Python
    got, before_python, shell_pid = _chain(tmp_path, "python3 -c 'sum(range(10**7))' && sleep 1")
    if got["pid"] != shell_pid:
        pytest.skip("this bash did not run the chain's last command in its own process")
    assert got["os_start"] < before_python - 0.5  # the OS's start is the shell's, before the wait
    assert got["start"] >= before_python - 0.05  # rplik's: after it (the shell's own CPU: ms)
    assert got["source"] == "rplik's import less the process's CPU time"


def test_a_direct_start_is_the_process_start() -> None:
    if not Path("/proc/self/stat").exists():
        pytest.skip("needs Linux's /proc")
    run = subprocess.run(
        [sys.executable, "-c", PROBE, str(REPO)],
        capture_output=True, text=True, check=True,
        env={**os.environ, "PYTHONPATH": ""},
    )  # fmt: skip
    got = json.loads(run.stdout)
    assert got["os_start"] - 0.02 <= got["start"]  # never before the process (10 ms ticks)
