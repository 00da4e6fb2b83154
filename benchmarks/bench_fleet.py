"""Identify a simulated fleet serially and on a LocalCluster: same table, speed-up, memory.

Usage: ``python benchmarks/bench_fleet.py [--n 200] [--duration 20] [--workers 2]
[--out benchmarks/results/fleet.json]``

Simulates ``--n`` RPP arms (:func:`rplik.fleet.simulate_fleet`, ``duration * 100`` rows each,
one worn axis and one wrong payload), then identifies them with :func:`identify_many` (LS)
serially in this process and on a ``LocalCluster(n_workers=--workers, processes=True,
threads_per_worker=1)`` (:func:`rplik.fleet.local_cluster`; ``--dask-defaults`` for a plain
one), after one warm-up log each (numba's compiled kernels load once per
process). Reports both wall times and their ratio (cluster start-up excluded, and included),
the CPU seconds each side used (the
share of the cores a loaded machine left them explains a ratio far from the worker count),
checks the two tables are identical, that the faulty robots are flagged, and the workers'
peak resident memory after a quarter of the fleet and after all of it (bounded: it does not
grow with the number of logs, since a worker holds one log at a time).

BLAS runs single-threaded in this process as in the Dask workers (``OMP_NUM_THREADS``,
``OPENBLAS_NUM_THREADS``, ``MKL_NUM_THREADS`` = ``RPLIK_BENCH_BLAS_THREADS``, default 1, set
before numpy is imported): Dask's nanny gives its workers one BLAS thread each, and a serial
run with multithreaded BLAS on a loaded machine measured 7x slower per log, which would credit
Dask with a speed-up that is not its own.
The memory check of the issue (1,000 logs of 20,000 rows) is ``--n 1000 --duration 200``.
"""

from __future__ import annotations

import os

os.environ.update(
    dict.fromkeys(
        ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"),
        os.environ.get("RPLIK_BENCH_BLAS_THREADS", "1"),
    )
)

import argparse
import json
import platform
import resource
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from rplik.fleet import fleet_outliers, identify_many, local_cluster, simulate_fleet


def _peak_rss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux: KiB


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=200, help="robots (logs)")
    ap.add_argument("--duration", type=float, default=20.0, help="s per log (100 Hz)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--dask-defaults",
        action="store_true",
        help="a plain LocalCluster instead of rplik.fleet.local_cluster",
    )
    ap.add_argument("--out", type=Path, default=Path("benchmarks/results/fleet.json"))
    args = ap.parse_args()
    import distributed

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "fleet"
        t0 = time.perf_counter()
        manifest = simulate_fleet(folder, args.n, seed=args.seed, duration=args.duration)
        t_sim = time.perf_counter() - t0
        logs = [str(folder / f) for f in manifest["file"]]
        log_mib = sum(os.path.getsize(p) for p in logs) / len(logs) / 2**20

        identify_many(logs[:1], progress=False)  # warm-up
        t0, c0 = time.perf_counter(), time.process_time()
        serial = identify_many(logs, progress=False)
        t_serial, cpu_serial = time.perf_counter() - t0, time.process_time() - c0

        t0 = time.perf_counter()
        cluster = (
            local_cluster(args.workers)
            if not args.dask_defaults
            else distributed.LocalCluster(
                n_workers=args.workers, processes=True, threads_per_worker=1, dashboard_address=":0"
            )
        )
        client = distributed.Client(cluster)
        t_start = time.perf_counter() - t0
        try:
            identify_many(logs[: args.workers], client=client, progress=False)  # warm-up
            quarter = max(1, args.n // 4)
            identify_many(logs[:quarter], client=client, progress=False)
            rss_quarter = client.run(_peak_rss_mib)
            c0 = client.run(time.process_time)
            cl0 = time.process_time()
            t0 = time.perf_counter()
            dist = identify_many(logs, client=client, progress=False)
            t_dist = time.perf_counter() - t0
            cpu_client = time.process_time() - cl0
            c1 = client.run(time.process_time)
            cpu_workers = {k: c1[k] - c0[k] for k in c1}
            rss_all = client.run(_peak_rss_mib)
        finally:
            client.close()
            cluster.close()

    identical = True
    try:
        pd.testing.assert_frame_equal(dist, serial, check_exact=True)
    except AssertionError:
        identical = False
    flagged = fleet_outliers(serial)
    faulty = set(manifest.loc[manifest["fault"] != "", "file"])
    found = faulty & set(flagged["file"])
    result = {
        "machine": f"{platform.node()} {platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} CPUs (state: as found; see the report)",
        "blas_threads": os.environ["OPENBLAS_NUM_THREADS"],
        "n_logs": args.n,
        "rows_per_log": round(args.duration * 100),
        "mean_log_MiB": round(log_mib, 3),
        "workers": args.workers,
        "cluster": "LocalCluster (Dask defaults)" if args.dask_defaults else "local_cluster",
        "simulate_s": round(t_sim, 2),
        "serial_s": round(t_serial, 2),
        "distributed_s": round(t_dist, 2),
        "cluster_start_s": round(t_start, 2),
        "serial_cpu_s": round(cpu_serial, 2),
        "workers_cpu_s": {k: round(v, 2) for k, v in cpu_workers.items()},
        "client_and_scheduler_cpu_s": round(cpu_client, 2),
        "speedup": round(t_serial / t_dist, 3),
        "speedup_with_start": round(t_serial / (t_dist + t_start), 3),
        "identical_tables": identical,
        "failed_logs": int((serial["status"] != "ok").sum()),
        "faulty_robots": sorted(faulty),
        "faulty_flagged": sorted(found),
        "healthy_flagged": sorted(set(flagged["file"]) - faulty),
        "worker_peak_rss_MiB_after_quarter": {k: round(v, 1) for k, v in rss_quarter.items()},
        "worker_peak_rss_MiB_after_all": {k: round(v, 1) for k, v in rss_all.items()},
        "this_process_peak_rss_MiB": round(_peak_rss_mib(), 1),
    }
    print(json.dumps(result, indent=2))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2) + "\n")
    ok = identical and found == faulty
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
