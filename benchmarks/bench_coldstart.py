"""Cold start: fresh processes with an empty numba cache, to the first estimator call.

    python benchmarks/bench_coldstart.py [--repo PATH] [--out benchmarks/results/coldstart.json]
                                         [--baseline PATH] [--skip-reproduce]
                                         [--skip-specialisation]

Each row runs in a new interpreter (a subprocess) with ``NUMBA_CACHE_DIR`` pointed at a new
empty directory, so every kernel it calls is compiled; the same snippet is then run again on
that now-filled cache ("warm"). ``import`` is the time of ``import rplik.filters``, ``first
call`` the time of the first call (numba compilation included), ``process`` the wall time of
the whole subprocess (interpreter start-up included); each also as CPU seconds of that process
(``process_time`` inside it, ``getrusage`` of the child for the whole process), which a loaded
machine inflates far less than wall-clock time. The last rows time whole
commands (:data:`COMMANDS`): ``python -m rplik reproduce --quick --out DIR`` and the first
``rplik identify`` of the shipped 20,001-sample closed-loop log. A last table weighs the per-shape
compilation of the batch kernel with several rows per sample: CPU seconds of its first call on
an empty cache against CPU nanoseconds per sample, with sizes fixed at compile time or not.
``--repo`` runs the snippets against another checkout; ``--baseline PATH`` measures a second
checkout (e.g. the previous release, ``git worktree add /tmp/prev v0.1.0``) in the same run and
prints the ratios.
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

_PRELUDE = """
import json, time
t0, c0 = time.perf_counter(), time.process_time()
import numpy as np
from rplik.filters import PredictionCost, RecursiveLeastSquares
t1, c1 = time.perf_counter(), time.process_time()
g = np.random.default_rng(0)
"""

_EPILOGUE = """
t2, c2 = time.perf_counter(), time.process_time()
print(json.dumps({"import_s": t1 - t0, "first_call_s": t2 - t1,
                  "import_cpu_s": c1 - c0, "first_call_cpu_s": c2 - c1}))
"""

#: name -> (what it measures, the first call)
SNIPPETS: dict[str, tuple[str, str]] = {
    "update M=4": (
        "RecursiveLeastSquares(4).update() (one output)",
        "RecursiveLeastSquares(4).update(1.0, g.normal(size=4))",
    ),
    "update M=4, r=3": (
        "update() with 3 regressor rows",
        "RecursiveLeastSquares(4, 3).update(g.normal(size=3), g.normal(size=(3, 4)))",
    ),
    "batch_filter M=4, q=3": (
        "batch_filter, 3 outputs sharing the row (the paper's)",
        "RecursiveLeastSquares(4, 3, shared_regressor=True).batch_filter("
        "g.normal(size=(50, 3)), g.normal(size=(50, 4)))",
    ),
    "batch_filter M=4, r=3": (
        "batch_filter with 3 rows per sample",
        "RecursiveLeastSquares(4, 3).batch_filter(g.normal(size=(50, 3)), "
        "g.normal(size=(50, 3, 4)))",
    ),
    "bank M=4, q=3": (
        "PredictionCost of a swarm of 8 (the PSO's cost)",
        "PredictionCost(g.normal(size=(50, 3)), g.normal(size=(50, 4)), 4, 3, True)("
        "g.uniform(1, 2, size=(8, 4)), 1.0)",
    ),
}


_SPECIALISATION = """
import json, time
import numpy as np
from rplik.filters import _kernels as kk
M, r, n = {M}, {r}, 20000
g = np.random.default_rng(0)
H = g.normal(size=(n, r, M)); Z = (H @ g.normal(size=M))[..., None]
e = np.empty
xs, Ps, Ks, Y, S = e((n, M, 1)), e((0, M, M)), e((n, M, r)), e((n, r, 1)), e((n, r, r))
Pp, last = e((M, M)), e(2)
work = (e((M, 1)), e((M, 1)), e((M, 1)), e((M, M)), e((M, M)), Pp, e((r, r)), e((M, r)), e(r))
dims = {dims}
def run():
    X, P = np.zeros((M, 1)), 1e3 * np.eye(M)
    kk.rls_run_rows(X, P, 1.0, 0.0, Z, H, xs, Ps, Ks, Y, S, Pp, last, work, dims)
c0 = time.process_time(); run(); c1 = time.process_time()
ts = []
for _ in range(7):
    c = time.process_time(); run(); ts.append(time.process_time() - c)
print(json.dumps({{"first_call_cpu_s": c1 - c0, "ns_per_sample": 1e9 * min(ts) / n}}))
"""

#: variant -> the ``dims`` argument of rls_run_rows (which sizes are compile-time constants)
_VARIANTS = {
    "generic": "((), ())",
    "r fixed": "((), kk.static_dim(r))",
    "M and r fixed (rplik)": "kk.static_dims(M, r)",
}


def specialisation(repo: Path) -> dict[str, dict[str, float]]:
    """Compile cost (CPU, empty cache) against per-sample speed of the rows batch kernel."""
    rows = {}
    for M, r in ((4, 3), (14, 3)):
        for name, dims in _VARIANTS.items():
            src = _SPECIALISATION.format(M=M, r=r, dims=dims)
            with tempfile.TemporaryDirectory(prefix="numba-cache-") as cache:
                proc = subprocess.run(
                    [sys.executable, "-c", src],
                    env=_env(repo, cache),
                    cwd=tempfile.gettempdir(),
                    capture_output=True,
                    text=True,
                    check=False,
                )
            if proc.returncode != 0:
                raise RuntimeError(f"specialisation snippet failed:\n{proc.stderr}")
            rows[f"M={M}, r={r}: {name}"] = json.loads(proc.stdout.strip().splitlines()[-1])
    return rows


def _env(repo: Path, cache: str) -> dict[str, str]:
    env = dict(os.environ)
    env["NUMBA_CACHE_DIR"] = cache
    env["PYTHONPATH"] = str(repo)
    env.pop("NUMBA_DISABLE_JIT", None)
    return env


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_snippet(repo: Path, code: str, cache: str) -> dict[str, float]:
    """Run one snippet in a fresh interpreter; its own timings and the process wall time."""
    src = _PRELUDE + code + "\n" + _EPILOGUE
    cpu0 = _children_cpu()
    t0 = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-c", src],
        env=_env(repo, cache),
        cwd=tempfile.gettempdir(),
        capture_output=True,
        text=True,
        check=False,
    )
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"snippet failed:\n{code}\n{proc.stderr}")
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    out["process_s"] = wall
    out["process_cpu_s"] = _children_cpu() - cpu0
    return out


#: Whole commands timed as a user runs them, in a fresh interpreter: name -> (what, argv).
#: ``{repo}`` is the checkout under test (its shipped logs).
COMMANDS: dict[str, tuple[str, list[str]]] = {
    "rplik reproduce --quick": (
        "python -m rplik reproduce --quick --out DIR, whole command",
        ["reproduce", "--quick", "--out", "{out}"],
    ),
    "rplik identify (20k rows)": (
        "python -m rplik identify datasets/excitation_closed_loop/excitation_closed_loop.csv "
        "--model rpp --out DIR (default method, LS), whole command",
        [
            "identify",
            "{repo}/datasets/excitation_closed_loop/excitation_closed_loop.csv",
            "--model",
            "rpp",
            "--out",
            "{out}",
        ],
    ),
}


def run_command(repo: Path, cache: str, argv: list[str]) -> dict[str, float]:
    """Wall and CPU time of ``python -m rplik ARGV`` in a fresh interpreter."""
    cpu0 = _children_cpu()
    with tempfile.TemporaryDirectory() as tmp:
        out = str(Path(tmp) / "out")
        args = [a.format(repo=repo, out=out) for a in argv]
        t0 = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, "-m", "rplik", *args],
            env=_env(repo, cache),
            cwd=tempfile.gettempdir(),
            capture_output=True,
            text=True,
            check=False,
        )
        wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"rplik {' '.join(args)} failed:\n{proc.stderr}")
    return {"process_s": wall, "process_cpu_s": _children_cpu() - cpu0}


def measure(repo: Path, skip_commands: bool) -> dict[str, dict[str, object]]:
    """Every snippet and command of ``repo``, cold (empty numba cache) then warm."""
    rows: dict[str, dict[str, object]] = {}
    for name, (what, code) in SNIPPETS.items():
        with tempfile.TemporaryDirectory(prefix="numba-cache-") as cache:
            cold = run_snippet(repo, code, cache)
            warm = run_snippet(repo, code, cache)
        rows[name] = {"what": what, "cold": cold, "warm": warm}
    if not skip_commands:
        for name, (what, argv) in COMMANDS.items():
            with tempfile.TemporaryDirectory(prefix="numba-cache-") as cache:
                cold = run_command(repo, cache, argv)
                warm = run_command(repo, cache, argv)
            rows[name] = {"what": what, "cold": cold, "warm": warm}
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repo", default=str(ROOT), help="checkout to import rplik from")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "coldstart.json"))
    ap.add_argument(
        "--baseline",
        help="a second checkout (e.g. the previous release) measured in the same run",
    )
    ap.add_argument(
        "--skip-reproduce", action="store_true", help="only the estimator calls, no commands"
    )
    ap.add_argument(
        "--skip-specialisation", action="store_true", help="skip the rows-kernel variants"
    )
    args = ap.parse_args(argv)
    repo = Path(args.repo).resolve()
    baseline = Path(args.baseline).resolve() if args.baseline else None
    rows = measure(repo, args.skip_reproduce)
    base_rows = measure(baseline, args.skip_reproduce) if baseline else {}
    spec = {} if args.skip_specialisation else specialisation(repo)
    result = {
        "specialisation_rows_kernel": spec,
        "machine": {
            "python": platform.python_version(),
            "platform": platform.platform(),
            "cpus": os.cpu_count(),
            "load_average_1min": os.getloadavg()[0] if hasattr(os, "getloadavg") else None,
        },
        "repo": str(repo),
        "rows": rows,
        "baseline": str(baseline) if baseline else None,
        "baseline_rows": base_rows,
    }
    print(f"rplik from {repo}; empty numba cache (cold) and filled (warm), seconds")
    print("wall-clock (CPU of the process in brackets):")
    print(f"  {'':26s} {'import':>13s} {'1st call':>13s} {'process':>13s}   {'process':>13s}")
    print(f"  {'':26s} {'cold':>13s} {'cold':>13s} {'cold':>13s}   {'warm':>13s}")

    def cell(d: dict, key: str) -> str:
        if key + "_s" not in d:
            return f"{'':13s}"
        return f"{d[key + '_s']:6.2f} ({d[key + '_cpu_s']:5.2f})"

    for name, row in rows.items():
        c, w = row["cold"], row["warm"]
        print(
            f"  {name:26s} {cell(c, 'import')} {cell(c, 'first_call')} {cell(c, 'process')}   "
            f"{cell(w, 'process')}"
        )
    if base_rows:
        print(f"\nbaseline {baseline}, same run; ratio = baseline / this checkout (wall)")
        for name, row in base_rows.items():
            c, w = row["cold"], row["warm"]
            ratio = c["process_s"] / rows[name]["cold"]["process_s"]  # type: ignore[index]
            print(
                f"  {name:26s} {cell(c, 'import')} {cell(c, 'first_call')} {cell(c, 'process')}"
                f"   {cell(w, 'process')}   cold x{ratio:.2f}"
            )
    if spec:
        print("\nbatch kernel with r rows per sample: which sizes are compile-time constants")
        print(f"  {'':38s} {'compile, CPU s':>15s} {'ns/sample':>10s}")
        for name, row in spec.items():
            print(f"  {name:38s} {row['first_call_cpu_s']:15.2f} {row['ns_per_sample']:10.1f}")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"\nwritten to {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
