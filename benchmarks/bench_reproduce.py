"""Time ``rplik reproduce`` as a user runs it: the whole command's wall time and its phases.

Run: ``python benchmarks/bench_reproduce.py [--quick-only] [--repeat N] [--baseline PATH]``.
Each run is a fresh ``python -m rplik reproduce`` process (interpreter start-up, imports, numba's cached kernels,
figures and report included), timed from outside; the phases are those the command itself
reports (``timing.json``). Prints a table beside the paper's 252 s (its costs of Tables 3 and
4 added up) and writes JSON to ``benchmarks/results/reproduce.json``. State the machine's
load with the figures: on a loaded machine the wall times mean little. ``--baseline PATH``
runs a second checkout (e.g. the previous release: ``git worktree add /tmp/prev v0.1.0``)
alternately with this one and prints its times beside, as a ratio.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # run from a checkout

from rplik.reproduce.report import PAPER_TOTAL_COST_S  # noqa: E402


def run_once(extra: list[str], repo: Path = ROOT) -> dict:
    """One ``rplik reproduce`` process of ``repo``: outside wall and CPU time, reported phases."""
    with tempfile.TemporaryDirectory(prefix="rplik-bench-") as tmp:
        env = {
            **os.environ,
            "PYTHONPATH": os.pathsep.join([str(repo), os.environ.get("PYTHONPATH", "")]),
        }
        before = os.times()
        start = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, "-m", "rplik", "reproduce", "--out", tmp, *extra],
            env=env,
            cwd=tempfile.gettempdir(),  # not a checkout: PYTHONPATH alone picks the rplik
            capture_output=True,
            text=True,
            check=True,
        )
        wall = time.perf_counter() - start
        after = os.times()
        timing = json.loads((Path(tmp) / "timing.json").read_text())
    cpu = (after.children_user - before.children_user) + (
        after.children_system - before.children_system
    )
    return {"wall_s": wall, "cpu_s": cpu, "reported": timing, "stdout_tail": proc.stdout[-2000:]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick-only", action="store_true", help="time only --quick")
    parser.add_argument("--repeat", type=int, default=1, help="runs per command (best kept)")
    parser.add_argument(
        "--baseline",
        help="a second checkout (e.g. the previous release) run alternately in the same run",
    )
    args = parser.parse_args()
    commands = {"rplik reproduce --quick": ["--quick"]}
    if not args.quick_only:
        commands["rplik reproduce"] = []
    record: dict = {
        "machine": {
            "cpus": os.cpu_count(),
            "python": platform.python_version(),
            "processor": platform.processor() or platform.machine(),
            "load_average_before": os.getloadavg() if hasattr(os, "getloadavg") else None,
        },
        "paper_total_cost_s": PAPER_TOTAL_COST_S,
        "commands": {},
    }
    baseline = Path(args.baseline).resolve() if args.baseline else None
    for name, extra in commands.items():
        runs, base_runs = [], []
        for _ in range(args.repeat):  # alternately, so that both see the same machine
            runs.append(run_once(extra))
            if baseline is not None:
                base_runs.append(run_once(extra, baseline))
        best = min(runs, key=lambda r: r["wall_s"])
        record["commands"][name] = {"runs": [r["wall_s"] for r in runs], **best}
        print(f"\n{name}: {best['wall_s']:.1f} s wall (outside), {best['cpu_s']:.1f} s CPU")
        print(f"  reported by the command: {best['reported']['total_s']:.1f} s")
        base = min(base_runs, key=lambda r: r["wall_s"]) if base_runs else None
        if base is not None:
            record["commands"][name]["baseline"] = {
                "runs": [r["wall_s"] for r in base_runs],
                **base,
            }
            print(
                f"  baseline {baseline}: {base['wall_s']:.1f} s wall, {base['cpu_s']:.1f} s CPU "
                f"(x{base['wall_s'] / best['wall_s']:.2f} this checkout's wall)"
            )
        for phase, seconds in best["reported"]["phases_s"].items():
            was = f"   (baseline {base['reported']['phases_s'].get(phase, float('nan')):6.2f} s)"
            print(f"    {phase:<44} {seconds:6.2f} s{was if base is not None else ''}")
    if "rplik reproduce" in record["commands"]:
        full = record["commands"]["rplik reproduce"]["wall_s"]
        print(
            f"\nThe paper's costs of Tables 3-4: {PAPER_TOTAL_COST_S:.0f} s; the whole default "
            f"command here: {full:.1f} s ({PAPER_TOTAL_COST_S / full:.1f}x less)."
        )
    record["machine"]["load_average_after"] = os.getloadavg() if hasattr(os, "getloadavg") else None
    results = Path(__file__).resolve().parent / "results"
    results.mkdir(exist_ok=True)
    (results / "reproduce.json").write_text(json.dumps(record, indent=2) + "\n")


if __name__ == "__main__":
    main()
