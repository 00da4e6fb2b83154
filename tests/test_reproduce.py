"""``rplik reproduce`` end to end (quick), determinism, and the informed regressor."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from rplik.cli import build_parser, main
from rplik.cli.reproduce import _config as reproduce_config
from rplik.reproduce.experiment import ExperimentConfig, run_experiment
from rplik.reproduce.report import write_tables

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture
def quick_run(reproduce_quick: Path) -> Path:
    return reproduce_quick


def _tables_of(argv: list[str], folder: Path) -> Path:
    """Tables of ``rplik reproduce argv`` computed in-process, without figures or report."""
    args = build_parser().parse_args(argv)
    write_tables(run_experiment(reproduce_config(args)), folder)
    return folder


def _quick(seed: int, folder: Path) -> Path:
    return _tables_of(["reproduce", "--out", "x", "--quick", "--seed", str(seed)], folder)


def _same_tables(a: Path, b: Path) -> bool:
    for name in ("table3.csv", "table4.csv", "table4_outliers.csv", "table4_snr-10db.csv"):
        ta = pd.read_csv(a / name).drop(columns="cost_s")
        tb = pd.read_csv(b / name).drop(columns="cost_s")
        if not ta.equals(tb):
            return False
    return True


@pytest.mark.slow
def test_every_file_exists_and_parses(quick_run: Path, reproduce_seed: int, tmp_path: Path) -> None:
    for name in ("table3.csv", "table4.csv"):
        table = pd.read_csv(quick_run / name)
        assert list(table.columns) == ["method", "r2_joint1", "r2_joint2", "r2_joint3", "cost_s"]
        assert list(table["method"]) == ["LS", "RLS", "RLSPSO"]
        r2 = table[["r2_joint1", "r2_joint2", "r2_joint3"]].to_numpy()
        assert np.all(np.isfinite(r2)) and np.all(r2 <= 1.0)
        assert np.all(table["cost_s"] >= 0)
    table5 = pd.read_csv(quick_run / "table5.csv")
    assert list(table5["method"]) == ["LS", "RLS", "RLSPSO"]
    assert table5.loc[0, "additions_paper"] == 2 * 16 + 2 * 4  # 2M² + 2M at M = 4
    report = (quick_run / "report.md").read_text()
    for fragment in ("Table 3", "Table 4", "paper R² J1", "P0 (paper)", "What differs"):
        assert fragment in report
    figures = sorted((quick_run / "figures").glob("*.png"))
    assert len(figures) >= 1 + 4 * 8
    for path in figures:
        assert path.read_bytes()[:8] == PNG_MAGIC
    # the command's tables are a function of its settings alone: the same run in this process
    assert _same_tables(quick_run, _quick(reproduce_seed, tmp_path))


@pytest.fixture(scope="module")
def seed_7(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The quick tables of seed 7, computed once for the two seed tests (read-only)."""
    return _quick(7, tmp_path_factory.mktemp("seed-7"))


def test_same_seed_gives_identical_tables(seed_7: Path, tmp_path: Path) -> None:
    assert _same_tables(seed_7, _quick(7, tmp_path))


def test_another_seed_changes_the_noisy_table(seed_7: Path, tmp_path: Path) -> None:
    a = pd.read_csv(seed_7 / "table4.csv").drop(columns="cost_s")
    b = pd.read_csv(_quick(8, tmp_path) / "table4.csv").drop(columns="cost_s")
    assert not a.equals(b)


def test_informed_regressor_reaches_r2_one_noise_free() -> None:
    config = ExperimentConfig.quick(cases=ExperimentConfig().cases[:1])
    result = run_experiment(config)
    informed = result.cases["noise-free"].informed
    assert np.all(informed["LS"].r2 > 0.999)
    # RLS scores its one-step-ahead predictions, which start from x0 = 0: the start-up
    # transient alone keeps R² a little below LS's on a short (quick) log.
    assert np.all(informed["RLS"].r2 > 0.99)
    # while the affine regressor stays below it on the nonlinear joints
    assert result.cases["noise-free"].methods["LS"].r2[0] < 0.999


@pytest.mark.parametrize(
    "argv",
    [
        ["reproduce", "--out"],  # --out without its folder
        ["reproduce", "--jobs", "0"],
        ["reproduce", "--out", "x", "--radius", "-1"],
        ["reproduce", "--out", "x", "--geometry", "spherical"],
        ["reproduce", "--out", "x", "--particles", "0"],
    ],
)
def test_bad_options_exit_2(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    assert "error" in capsys.readouterr().err


def test_bad_values_exit_2_with_a_message(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(["reproduce", "--out", str(tmp_path), "--quick", "--radius", "0.9"])
    assert code == 2
    assert "outside the workspace" in capsys.readouterr().err


def test_python_dash_m_works() -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "rplik", "reproduce", "--help"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 0
    assert "--quick" in proc.stdout


def test_the_default_runs_on_the_shipped_helix() -> None:
    config = ExperimentConfig.quick(trajectory="shipped", cases=ExperimentConfig().cases[:2])
    result = run_experiment(config)
    assert len(result.trajectory) == 20_001
    assert np.all(result.cases["noise-free"].informed["LS"].r2 > 0.999999)
    assert set(result.cases) == {"noise-free", "noisy"}


def test_helix_options_need_a_generated_trajectory(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["reproduce", "--out", "x", "--trajectory", "shipped", "--radius", "0.1"])
    assert code == 2
    assert "--trajectory generated" in capsys.readouterr().err


#: The repository's own folders: a report reference that starts with one of them, or names a
#: Markdown page other than the report itself, points into the repository.
REPO = Path(__file__).resolve().parents[1]
REPO_FOLDERS = ("docs/", "rplik/", "tests/", "tutorials/", "datasets/", "benchmarks/", "tools/")


def repository_references(text: str) -> list[str]:
    """The paths of ``text``'s code spans and Markdown links that point into the repository."""
    import re

    targets = re.findall(r"`([^`\s]+)`", text) + re.findall(r"\]\(([^)\s]+)\)", text)
    return [
        t.split("#")[0]
        for t in targets
        if "://" not in t
        and t != "report.md"
        and (t.startswith(REPO_FOLDERS) or t.split("#")[0].endswith(".md"))
    ]


@pytest.mark.slow
def test_every_repository_link_of_the_report_resolves(quick_run: Path) -> None:
    refs = repository_references((quick_run / "report.md").read_text())
    assert "docs/paper-errata.md" in refs  # the deviations cite the errata
    missing = [r for r in refs if not (REPO / r).is_file()]
    assert not missing, f"report.md points at files the repository lacks: {missing}"


def test_the_errata_are_the_reference_document_verbatim() -> None:
    page = (REPO / "docs/paper-errata.md").read_text(encoding="utf-8")
    header, _, body = page.partition("\n")
    assert header.startswith("<!--") and "shared/reference/paper-errata.md" in header
    reference = REPO.parent / "shared/reference/paper-errata.md"
    if not reference.is_file():
        pytest.skip("the project's shared reference folder is not beside this checkout")
    assert body == reference.read_text(encoding="utf-8")
