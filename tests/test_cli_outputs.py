"""The commands' outputs under attack: planted symlinks, racing writers, kills (issue 27).

Every command (identify, fleet identify, simulate, simulate --adapt, reproduce) writes through
one output set per run (rplik._atomic.output_set): a symlink at an output name is replaced, not
followed; of two writers racing without --force exactly one writes; a run killed during a
--force rewrite leaves complete files, and the next run a complete set and no temporary file.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from rplik.cli import main
from rplik.datasets import dataset_path

REPO = Path(__file__).resolve().parents[1]
LOG = dataset_path("excitation_closed_loop") / "excitation_closed_loop.csv"
ENV = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])}


def _plant(targets: list[Path], tmp_path: Path) -> dict[Path, Path]:
    """A symlink at each target, to a victim file of its own; returns target -> victim."""
    victims = {}
    for i, target in enumerate(targets):
        target.parent.mkdir(parents=True, exist_ok=True)
        victim = tmp_path / f"victim{i}.txt"
        victim.write_text(f"precious {i}")
        target.symlink_to(victim)
        victims[target] = victim
    return victims


def _untouched(victims: dict[Path, Path]) -> None:
    for i, (target, victim) in enumerate(victims.items()):
        assert victim.read_text() == f"precious {i}", f"{target} was followed"
        assert target.is_file() and not target.is_symlink(), f"{target} is still a symlink"


def _hidden(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob(".*"))


@pytest.mark.slow
def test_a_symlink_at_every_output_of_every_command_is_never_followed(tmp_path, capsys):
    from rplik.fleet import simulate_fleet

    cases = []
    out = tmp_path / "identify"
    cases.append(
        (
            ["identify", str(LOG), "--model", "rpp", "--out", str(out), "--force"],
            [out / n for n in ("identification.json", "parameters.csv", "torques.png")],
        )
    )
    run = tmp_path / "sim" / "run.csv"
    cases.append(
        (["simulate", "--duration", "3", "--rate", "200", "--out", str(run), "--force"], [run])
    )
    adapt = tmp_path / "adapt" / "run.csv"
    cases.append(
        (
            [
                "simulate",
                "--adapt",
                "rls",
                "--duration",
                "3",
                "--out",
                str(adapt),
                "--force",
                "--seed",
                "1",
            ],
            [adapt]
            + [
                adapt.with_name(f"run_{k}")
                for k in ("estimates.csv", "tracking.png", "estimates.png")
            ],
        )
    )
    logs = tmp_path / "fleet-logs"
    simulate_fleet(logs, 3, seed=1, duration=4.0)
    fleet = tmp_path / "fleet"
    cases.append(
        (
            ["identify", str(logs / "*.csv"), "--out", str(fleet), "--force"],
            [fleet / n for n in ("fleet.parquet", "summary.csv", "outliers.csv", "parameters.png")],
        )
    )
    rep = tmp_path / "reproduce"
    cases.append((["reproduce", "--quick", "--out", str(rep), "--force"],
                  [rep / n for n in ("report.md", "table3.csv", "table4.csv", "table5.csv",
                                     "timing.json", "figures/helix.png")]))  # fmt: skip
    for k, (argv, targets) in enumerate(cases):
        (tmp_path / f"victims{k}").mkdir()
        victims = _plant(targets, tmp_path / f"victims{k}")
        assert main(argv) == 0, argv
        _untouched(victims)
        folder = targets[0].parent
        assert [h for h in _hidden(folder) if h.endswith(".tmp") or "rplik" in h] == [], argv
    capsys.readouterr()


def _one_run(out: Path) -> None:
    """parameters.csv and identification.json hold the same estimates: one run wrote both."""
    import pandas as pd

    table = pd.read_csv(out / "parameters.csv", index_col="name")["estimate"]
    record = json.loads((out / "identification.json").read_text())["parameters"]
    assert {k: v["estimate"] for k, v in record.items()} == table.to_dict()


def _identify(log: Path, out: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "rplik", "identify", str(log), "--model", "rpp", "--out",
         str(out), *extra],
        env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip


@pytest.fixture(scope="module")
def two_logs(tmp_path_factory) -> tuple[Path, Path]:
    """Two excitation logs that identify to different numbers (A and B)."""
    folder = tmp_path_factory.mktemp("logs")
    a, b = folder / "A.csv", folder / "B.csv"
    for path, seed in ((a, "1"), (b, "2")):
        argv = ["simulate", "--trajectory", "excitation", "--duration", "10", "--rate", "200",
                "--noise-torque", "0.2", "--seed", seed, "--out", str(path)]  # fmt: skip
        assert main(argv) == 0
    return a, b


@pytest.mark.slow
def test_two_identify_runs_racing_into_one_folder_one_wins_whole(tmp_path, two_logs, capsys):
    """Started together without --force: one exits 0 with its three files, the other refuses."""
    capsys.readouterr()
    for race in range(3):
        out = tmp_path / f"same{race}"
        runs = [_identify(log, out) for log in two_logs]
        results = [(p.wait(timeout=120), p.stdout.read(), p.stderr.read()) for p in runs]
        codes = sorted(code for code, _, _ in results)
        assert codes[0] == 0 and codes[1] != 0, results
        loser = next(err for code, _, err in results if code != 0)
        assert "another rplik process" in loser or "exists" in loser, loser
        winner = next(i for i, (code, _, _) in enumerate(results) if code == 0)
        record = json.loads((out / "identification.json").read_text())
        assert record["settings"]["log"] == [str(two_logs[winner])]
        _one_run(out)
        assert _hidden(out) == [], _hidden(out)


@pytest.mark.slow
def test_identify_killed_during_a_force_rewrite_then_run_again(tmp_path, two_logs):
    """Seeded kills of `rplik identify --force` rewriting A's outputs with B's."""
    out = tmp_path / "out"
    a, b = two_logs
    assert _identify(a, out).wait(timeout=120) == 0
    rng = np.random.default_rng(27)
    for kill in range(4):
        proc = _identify(b if kill % 2 == 0 else a, out, "--force")
        time.sleep(float(rng.uniform(1.0, 4.0)))
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        # every file complete: the JSON parses, the PNG ends with its IEND chunk
        json.loads((out / "identification.json").read_text())
        assert (out / "torques.png").read_bytes()[-8:-4] == b"IEND"
        again = _identify(a, out, "--force")
        assert again.wait(timeout=120) == 0, again.stderr.read()
        record = json.loads((out / "identification.json").read_text())
        assert record["settings"]["log"] == [str(a)]
        _one_run(out)
        assert _hidden(out) == [], f"kill {kill}: left {_hidden(out)}"
