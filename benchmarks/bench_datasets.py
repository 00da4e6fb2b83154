"""Time loading (and saving) a generated 10^6-row encoder log.

Usage: ``python benchmarks/bench_datasets.py [--rows N] [--out benchmarks/results/datasets.json]``

Writes a log with the time, three joint positions (one as encoder counts), three velocities and
three efforts, then times ``save_encoder_log`` and ``load_encoder_log`` (best of ``--repeat``),
and for comparison ``pandas.read_csv`` with its C and pyarrow engines on the same file.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from rplik.datasets import load_encoder_log, save_encoder_log


def make_log(n: int, seed: int = 0) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 1e-3
    q1 = 0.8 * np.sin(np.pi * t)
    df = pd.DataFrame(
        {
            "enc1_counts": np.round(q1 * 4096 * 50 / (2 * np.pi)).astype(np.int64),
            "q2_m": 0.25 + 0.1 * np.sin(1.5 * np.pi * t) + 1e-6 * rng.standard_normal(n),
            "q3_m": 0.2 + 0.05 * np.cos(2.5 * np.pi * t) + 1e-6 * rng.standard_normal(n),
            "qd1_rad_s": 0.8 * np.pi * np.cos(np.pi * t),
            "qd2_m_s": 0.15 * np.pi * np.cos(1.5 * np.pi * t),
            "qd3_m_s": -0.125 * np.pi * np.sin(2.5 * np.pi * t),
            "tau1_Nm": rng.standard_normal(n),
            "f2_N": 300 + rng.standard_normal(n),
            "f3_N": rng.standard_normal(n),
        },
        index=pd.Index(t, name="t_s"),
    )
    df.attrs = {"joints": {1: {"counts_per_rev": 4096, "gear_ratio": 50}}, "seed": seed}
    return df


def best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rows", type=int, default=10**6)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results/datasets.json"))
    args = parser.parse_args()
    df = make_log(args.rows)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "log.csv"
        t_save = best(lambda: save_encoder_log(df, path, overwrite=True), args.repeat)
        size = path.stat().st_size
        t_load = best(lambda: load_encoder_log(path), args.repeat)
        t_c = best(lambda: pd.read_csv(path, comment="#"), args.repeat)
        with path.open() as fh:
            n_header = sum(1 for line in fh if line.startswith("#"))
        t_pa = best(lambda: pd.read_csv(path, skiprows=n_header, engine="pyarrow"), args.repeat)
        back = load_encoder_log(path)
        assert back[df.columns].equals(df), "round trip not exact"
    result = {
        "rows": args.rows,
        "columns": 1 + df.shape[1],
        "file_MB": round(size / 1e6, 2),
        "save_encoder_log_s": round(t_save, 3),
        "load_encoder_log_s": round(t_load, 3),
        "pandas_read_csv_c_engine_s": round(t_c, 3),
        "pandas_read_csv_pyarrow_engine_s": round(t_pa, 3),
        "repeat": args.repeat,
        "python": platform.python_version(),
        "machine": platform.machine(),
        "processor": platform.processor(),
    }
    text = json.dumps(result, indent=2)
    print(text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
