"""Peak memory and time of BatchLeastSquares and ``rplik identify`` on long logs (issue 14).

Usage::

    python benchmarks/bench_memory.py [--rows 100000 1000000 10000000] [--cap-gb 6]
        [--identify-cap-gb 4] [--skip-identify-above N] [--out benchmarks/results/memory.json]

Each measurement runs in its own subprocess and reports that process's peak resident memory
(``resource.getrusage(RUSAGE_SELF).ru_maxrss``) and its wall time; the baseline of a process that
only imports the same modules and builds the inputs is measured the same way, so "beyond the
inputs" is the difference. Every subprocess runs under ``RLIMIT_AS = --cap-gb`` so that a case
that would need more fails (reported as "over the cap") instead of exhausting a shared machine;
``rplik identify`` runs under ``--identify-cap-gb`` (default 4, the issue's target).

Cases, at each row count ``n`` (``M = 14`` parameters, three effort rows per sample as in the RPP
identification):

* ``inputs`` -- building the regressor ``(n, 3, 14)`` and the efforts only (the baseline);
* ``lstsq`` -- ``numpy.linalg.lstsq`` on the stacked rows (the peer; it copies the matrix);
* ``bls_fit`` -- :meth:`BatchLeastSquares.fit` (chunked QR: ``O(M²)`` beyond the inputs);
* ``bls_batch_filter`` -- :meth:`BatchLeastSquares.batch_filter` (Givens square-root information
  filter; its per-sample results ``x``, ``K``, ``S``, ``y`` are ``O(n M)`` and counted);
* ``identify_cli`` -- ``rplik identify LOG.csv`` (``--model rpp``, LS) on a log written by
  :func:`rplik.datasets.save_encoder_log` (the log's file and its loading are part of it).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHILD = r"""
import resource, sys, time, json
sys.path.insert(0, {root!r})
case, n = {case!r}, {n}
import numpy as np

def inputs(n):
    rng = np.random.default_rng(0)
    H = rng.standard_normal((n, 3, 14))
    z = H @ np.linspace(1.0, 2.0, 14) + 0.01 * rng.standard_normal((n, 3))
    return z, H

from rplik.filters import BatchLeastSquares  # imported by every case, the baseline included
t0 = time.perf_counter()
if case == "identify_cli":
    from rplik.cli import main
    code = main(["identify", {log!r}])
    assert code == 0, code
else:
    z, H = inputs(n)
    t0 = time.perf_counter()
    if case == "lstsq":
        np.linalg.lstsq(H.reshape(-1, 14), z.reshape(-1), rcond=None)
    elif case == "bls_fit":
        BatchLeastSquares(14, 3).fit(z, H)
    elif case == "bls_batch_filter":
        BatchLeastSquares(14, 3).batch_filter(z, H)
wall = time.perf_counter() - t0
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
sys.stderr.write("\nRESULT " + json.dumps({{"wall_s": wall, "peak_mb": peak}}) + "\n")
"""


def run_case(case: str, n: int, cap_gb: float, log: str = "") -> dict:
    code = CHILD.format(root=str(ROOT), case=case, n=n, log=log)
    cap = int(cap_gb * 2**30)

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))

    start = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        preexec_fn=limit,
        env={**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"},
        check=False,
    )
    total = time.perf_counter() - start
    for line in proc.stderr.splitlines():
        if line.startswith("RESULT "):
            return {**json.loads(line[7:]), "process_s": total, "ok": True}
    tail = (proc.stderr or proc.stdout).strip().splitlines()[-1:] or [f"rc {proc.returncode}"]
    return {"ok": False, "why": f"over the {cap_gb:g} GB cap or failed: {tail[0][:200]}"}


def write_log(n: int, folder: Path) -> Path:
    """An RPP log with positions, velocities, accelerations and efforts (14 columns)."""
    import numpy as np
    import pandas as pd

    sys.path.insert(0, str(ROOT))
    from rplik.datasets import save_encoder_log

    rng = np.random.default_rng(0)
    t = np.arange(n) * 1e-3
    w = np.array([1.3, 2.1, 1.7])
    amp = np.array([1.0, 0.05, 0.05])
    off = np.array([0.0, 0.2, 0.3])
    cols = {}
    for j, (unit, kind) in enumerate([("rad", "tau1_Nm"), ("m", "f2_N"), ("m", "f3_N")]):
        cols[f"q{j + 1}_{unit}"] = off[j] + amp[j] * np.sin(w[j] * t)
        cols[f"qd{j + 1}_{unit}_s"] = amp[j] * w[j] * np.cos(w[j] * t)
        cols[f"qdd{j + 1}_{unit}_s2"] = -amp[j] * w[j] ** 2 * np.sin(w[j] * t)
        cols[kind] = rng.standard_normal(n) + 5.0 * cols[f"qdd{j + 1}_{unit}_s2"]
    df = pd.DataFrame(cols, index=pd.Index(t, name="t_s"))
    path = folder / f"log_{n}.csv"
    save_encoder_log(df, path, overwrite=True)
    return path


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, nargs="+", default=[100_000, 1_000_000, 10_000_000])
    parser.add_argument("--cap-gb", type=float, default=6.0)
    parser.add_argument(
        "--identify-cap-gb", type=float, default=4.0, help="the issue's target for identify"
    )
    parser.add_argument("--skip-identify-above", type=int, default=10_000_000)
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks/results/memory.json")
    args = parser.parse_args()
    results = {
        "machine": f"{platform.machine()} {platform.processor()} {os.cpu_count()} cores, "
        f"load {os.getloadavg()[0]:.1f}",
        "command": " ".join(sys.argv),
        "cases": [],
    }
    print(f"{'case':<18} {'rows':>10} {'peak MB':>10} {'beyond inputs MB':>17} {'wall s':>8}")
    with tempfile.TemporaryDirectory() as tmp:
        for n in args.rows:
            base = run_case("inputs", n, args.cap_gb)
            names = ["lstsq", "bls_fit", "bls_batch_filter"]
            if n <= args.skip_identify_above:
                names.append("identify_cli")
            for case in ["inputs", *names]:
                if case == "inputs":
                    r = base
                elif case == "identify_cli":
                    log = write_log(n, Path(tmp))
                    r = run_case(case, n, args.identify_cap_gb, str(log))
                    r["log_mb"] = log.stat().st_size / 2**20
                    log.unlink()
                else:
                    r = run_case(case, n, args.cap_gb)
                r.update(case=case, rows=n)
                results["cases"].append(r)
                if r["ok"]:
                    beyond = (
                        r["peak_mb"] - base["peak_mb"]
                        if base.get("ok") and case != "identify_cli"
                        else float("nan")
                    )
                    print(
                        f"{case:<18} {n:>10} {r['peak_mb']:>10.0f} {beyond:>17.0f} "
                        f"{r['wall_s']:>8.2f}"
                    )
                else:
                    print(f"{case:<18} {n:>10} {r['why']}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    sys.path.insert(0, str(ROOT))
    from rplik._atomic import atomic_write

    atomic_write(args.out, json.dumps(results, indent=1) + "\n", overwrite=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
