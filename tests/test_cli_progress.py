"""Progress lines: drawn on a terminal, nothing in a file (tqdm's automatic mode)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CODE = """
import time
from rplik.cli._progress import working
with working("simulating 20 s of motion", 0.1):
    time.sleep(0.5)
print("done")
"""


def _env() -> dict[str, str]:
    return {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
    }


def test_nothing_is_written_to_a_file(tmp_path: Path) -> None:
    log = tmp_path / "log.txt"
    with log.open("w") as fh:
        subprocess.run([sys.executable, "-c", CODE], stdout=fh, stderr=fh, env=_env(), check=True)
    assert log.read_text() == "done\n"


def test_a_terminal_sees_the_step_and_its_elapsed_time() -> None:
    pty = pytest.importorskip("pty")
    import fcntl
    import struct
    import termios

    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    proc = subprocess.Popen(
        [sys.executable, "-c", CODE], stdout=slave, stderr=slave, stdin=slave, env=_env()
    )
    os.close(slave)
    out = b""
    while True:
        try:
            chunk = os.read(master, 1024)
        except OSError:
            break
        if not chunk:
            break
        out += chunk
    assert proc.wait() == 0
    text = out.decode()
    assert "simulating 20 s of motion 00:00" in text
    assert text.rstrip().endswith("done")  # the line is cleared before the output goes on
