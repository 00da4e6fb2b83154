"""Time ``rplik reproduce`` with its default settings (target: under a minute on 2 cores).

Run: ``python benchmarks/bench_reproduce.py [--out DIR]``. Prints the stages' times and
writes them as JSON to ``benchmarks/results/reproduce.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout

from rplik.reproduce.experiment import ExperimentConfig, run_experiment
from rplik.reproduce.figures import write_figures
from rplik.reproduce.report import write_report, write_tables


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix="rplik-bench-"))
    timings: dict[str, float] = {}
    start = time.perf_counter()
    result = run_experiment(ExperimentConfig())
    timings["experiment_s"] = time.perf_counter() - start
    mark = time.perf_counter()
    write_tables(result, out)
    write_report(result, out, "benchmarks/bench_reproduce.py")
    timings["tables_report_s"] = time.perf_counter() - mark
    mark = time.perf_counter()
    write_figures(result, out / "figures")
    timings["figures_s"] = time.perf_counter() - mark
    timings["total_s"] = time.perf_counter() - start
    for label, case in result.cases.items():
        for name, res in case.methods.items():
            timings[f"cost_{label}_{name}_s"] = res.cost_s
    record = {
        "machine": {
            "cpus": os.cpu_count(),
            "python": platform.python_version(),
            "processor": platform.processor() or platform.machine(),
        },
        "samples": len(result.trajectory),
        "timings": timings,
    }
    for key, value in timings.items():
        print(f"{key:40s} {value:8.3f}")
    results = Path(__file__).resolve().parent / "results"
    results.mkdir(exist_ok=True)
    (results / "reproduce.json").write_text(json.dumps(record, indent=2))


if __name__ == "__main__":
    main()
