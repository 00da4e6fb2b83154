"""Load every corpus file in a forked child under CPU and memory limits; print JSON results.

``python run_limited.py DIR [CPU_S] [MEM_MB]`` writes the corpus into ``DIR``, imports rplik once,
and for each file forks a child that sets ``RLIMIT_CPU`` to ``CPU_S`` seconds (default 2) and
``RLIMIT_AS`` to the parent's address space plus ``MEM_MB`` MB (default 500) before calling
:func:`rplik.datasets.load_encoder_log`. A child that exceeds a limit is killed by the kernel
(SIGXCPU / SIGKILL) or gets a ``MemoryError``; the result records how it ended, its CPU time
and its peak resident memory (``wait4`` rusage). A child still running after 60 s of wall time
(blocked, using no CPU) is killed and reported as hung. Forking after the imports keeps the
cost of importing pandas and pyarrow out of every case.
"""

from __future__ import annotations

import json
import os
import resource
import signal
import sys
import time
import traceback
import warnings
from pathlib import Path

from make_corpus import make_corpus

HANG_S = 60.0


def _vm_bytes() -> int:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
    return 0


def _child(path: str, cpu_s: int, mem_bytes: int, wfd: int) -> None:
    out: dict = {}
    try:
        resource.setrlimit(resource.RLIMIT_CPU, (cpu_s, cpu_s + 1))
        resource.setrlimit(resource.RLIMIT_AS, (mem_bytes, mem_bytes))
        from rplik.datasets import load_encoder_log
        from rplik.exceptions import RplikError

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                load_encoder_log(path)
                out = {"end": "loaded"}
            except Exception as exc:
                out = {
                    "end": "raised",
                    "type": type(exc).__name__,
                    "rplik": isinstance(exc, RplikError),
                    "value_or_os": isinstance(exc, (ValueError, OSError)),
                    "message": str(exc)[:4000],
                    "traceback": "".join(traceback.format_exception(exc))[-2000:],
                }
    except BaseException as exc:
        out = {"end": "crashed", "type": type(exc).__name__, "message": str(exc)[:500]}
    os.write(wfd, json.dumps(out).encode())
    os._exit(0)


def run_one(path: str, cpu_s: int, mem_mb: int) -> dict:
    """Load ``path`` in a forked, limited child; return how it ended."""
    rfd, wfd = os.pipe()
    limit = _vm_bytes() + mem_mb * 1024 * 1024
    pid = os.fork()
    if pid == 0:
        os.close(rfd)
        _child(path, cpu_s, limit, wfd)
    os.close(wfd)
    start = time.monotonic()
    while True:
        done, status, usage = os.wait4(pid, os.WNOHANG)
        if done:
            break
        if time.monotonic() - start > HANG_S:
            os.kill(pid, signal.SIGKILL)
            _, status, usage = os.wait4(pid, 0)
            os.close(rfd)
            return {"end": "hung", "cpu_s": usage.ru_utime + usage.ru_stime}
        time.sleep(0.005)
    chunks = []
    while chunk := os.read(rfd, 1 << 16):
        chunks.append(chunk)
    os.close(rfd)
    result = json.loads(b"".join(chunks) or b'{"end": "killed"}')
    if os.WIFSIGNALED(status):
        result = {"end": "killed", "signal": signal.Signals(os.WTERMSIG(status)).name}
    result["cpu_s"] = usage.ru_utime + usage.ru_stime
    result["maxrss_mb"] = usage.ru_maxrss / 1024
    return result


def main(argv: list[str]) -> int:
    folder = Path(argv[1])
    cpu_s = int(argv[2]) if len(argv) > 2 else 2
    mem_mb = int(argv[3]) if len(argv) > 3 else 500
    manifest = make_corpus(folder)
    import rplik.datasets  # noqa: F401 - imported once, before the forks

    baseline_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    for case in manifest:
        case["result"] = run_one(case["path"], cpu_s, mem_mb)
    json.dump({"baseline_rss_mb": baseline_mb, "cases": manifest}, sys.stdout)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv))
