"""Time one motor's whole commissioning: its five tests simulated, then identified.

Usage: ``python benchmarks/bench_commissioning.py [--motor Imc112M04 ...] [--repeat 3]``

For each motor: :func:`rplik.commissioning.simulate_tests` (the five tests on the dq model),
``logs(seed)`` (the sensors' noise and quantisation), :func:`rplik.commissioning.identify_motor`
on the logs in memory, and the command-line path, ``rplik motor test`` then
``rplik motor identify`` as two fresh processes (CSV files written, read and checked). Best of
``--repeat`` for the in-memory steps. The issue's target: simulated and identified in under
10 s; there is no peer in Python (MATLAB's Motor Control Blockset runs on hardware), so the
table gives each time's ratio to the target. Prints one JSON line and writes it to
``benchmarks/results/bench_commissioning.json``.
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
sys.path.insert(0, str(ROOT))

from rplik.commissioning import identify_motor, motor_under_test, simulate_tests  # noqa: E402

TARGET_S = 10.0


def best(fn, repeat: int):  # type: ignore[no-untyped-def]
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def cli(*args: str) -> float:
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
    }
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "rplik", *args], check=True, env=env, stdout=subprocess.DEVNULL
    )
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--motor", nargs="+", default=["Imc112M04", "IM_200HP_400V_50Hz"])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    rows = {}
    for name in args.motor:
        params = motor_under_test(name)
        t_sim, sim = best(lambda params=params: simulate_tests(params), args.repeat)
        t_noise, logs = best(lambda sim=sim: sim.logs(seed=0), args.repeat)
        t_id, _ = best(lambda logs=logs: identify_motor(logs), args.repeat)
        with tempfile.TemporaryDirectory() as tmp:
            t_cli_test = cli(
                "motor", "test", "--motor", name, "--out", f"{tmp}/logs", "--seed", "0"
            )
            t_cli_id = cli("motor", "identify", f"{tmp}/logs", "--out", f"{tmp}/id")
        total = t_sim + t_noise + t_id
        rows[name] = {
            "simulate_s": t_sim,
            "sensors_s": t_noise,
            "identify_s": t_id,
            "in_memory_total_s": total,
            "cli_test_s": t_cli_test,
            "cli_identify_s": t_cli_id,
            "cli_total_s": t_cli_test + t_cli_id,
            "ratio_in_memory_to_target": total / TARGET_S,
            "ratio_cli_to_target": (t_cli_test + t_cli_id) / TARGET_S,
        }
        print(
            f"{name:20s} simulate {t_sim:6.2f} s  sensors {t_noise:5.2f} s  identify {t_id:5.2f} s"
            f"  = {total:5.2f} s ({total / TARGET_S:.2f} of the 10 s target);"
            f"  CLI test + identify {t_cli_test:5.2f} + {t_cli_id:5.2f} s"
        )
    out = {
        "bench": "commissioning",
        "target_s": TARGET_S,
        "motors": rows,
        "machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs",
        "load_average": os.getloadavg(),
    }
    line = json.dumps(out)
    print(line)
    results = Path(__file__).resolve().parent / "results"
    results.mkdir(exist_ok=True)
    (results / "bench_commissioning.json").write_text(line + "\n")


if __name__ == "__main__":
    main()
