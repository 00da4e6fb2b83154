"""docs/scripts/guide_figures.py draws every figure the topic guides show, from their commands.

The fast tests read the guides: every ``{figure}`` path of ``docs/*.md`` is a file the script
writes, and the commands and code the script runs are the ones its page shows. The slow test
runs the script into ``tmp_path`` (the calibration data fetched from the shared development
copy through a local server, as in tests/test_tutorials.py) and checks that each figure is a
PNG that is not blank.
"""

from __future__ import annotations

import contextlib
import importlib.util
import os
import re
import shlex
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import REALDATA, REPO_ROOT
from tests.dataserver import serve_realdata

SCRIPT = REPO_ROOT / "docs" / "scripts" / "guide_figures.py"
GUIDES = sorted((REPO_ROOT / "docs").glob("*.md"))
FIGURE = re.compile(r"^```\{figure\}\s+(\S+)", re.MULTILINE)


def _script():  # type: ignore[no-untyped-def]
    spec = importlib.util.spec_from_file_location("guide_figures", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclass looks its module up there
    spec.loader.exec_module(module)
    return module


figures = _script()


def _figure_paths() -> list[tuple[str, str]]:
    return [(g.name, p) for g in GUIDES for p in FIGURE.findall(g.read_text(encoding="utf-8"))]


def test_every_figure_of_the_guides_is_one_the_script_writes() -> None:
    paths = _figure_paths()
    assert paths, "no {figure} directive in docs/*.md"
    for guide, path in paths:
        assert path.startswith("_generated/"), f"{guide}: {path} is not in docs/_generated/"
        assert path.removeprefix("_generated/") in figures.FIGURES, f"{guide}: {path}"


def test_every_figure_the_script_writes_is_shown_on_its_page() -> None:
    for job in figures.JOBS.values():
        text = (REPO_ROOT / job.page).read_text(encoding="utf-8")
        for name in job.figures:
            assert f"_generated/{name}" in text, f"{job.page} does not show {name}"


def _commands(page: str) -> list[list[str]]:
    """The ``rplik`` commands of a page's code blocks, continuation lines joined, as tokens."""
    text = (REPO_ROOT / page).read_text(encoding="utf-8").replace("\\\n", " ")
    blocks = re.findall(r"^```[^\n]*\n(.*?)^```$", text, re.DOTALL | re.MULTILINE)
    lines = [line.split("#")[0] for block in blocks for line in block.splitlines()]
    return [shlex.split(line)[1:] for line in lines if line.startswith("rplik ")]


@pytest.mark.parametrize(
    ("page", "command"),
    [
        ("docs/adaptive.md", figures.ADAPTIVE),
        ("docs/identification.md", figures.EXCITATION),
        ("docs/identification.md", figures.IDENTIFY),
        ("docs/fleet.md", figures.FLEET),
    ],
)
def test_the_script_runs_the_command_its_page_shows(page: str, command: str) -> None:
    assert shlex.split(command) in _commands(page)


def test_the_calibration_is_the_command_of_its_page() -> None:
    csv = "data/figaroh_tiago_tx40/ur10_calibration/calibration.csv"  # the page's --data-dir data
    assert shlex.split(figures.CALIBRATE.format(csv=csv)) in _commands("docs/calibration.md")


def test_the_cusum_figure_is_the_code_its_page_shows() -> None:
    assert figures.CUSUM_CODE in (REPO_ROOT / "docs" / "estimators.md").read_text(encoding="utf-8")


def test_the_figures_are_stale_when_missing(tmp_path: Path) -> None:
    assert figures.stale(tmp_path) == list(figures.FIGURES)


@pytest.mark.slow
def test_the_script_writes_every_figure(tmp_path: Path) -> None:
    image = pytest.importorskip("matplotlib.image")
    if not REALDATA.is_dir():
        pytest.skip("../shared/realdata is absent (the calibration figure needs it)")
    out = tmp_path / "out"
    with contextlib.ExitStack() as stack:
        url = stack.enter_context(serve_realdata(REALDATA, tmp_path / "server")).url
        env = dict(os.environ, RPLIK_DATA_URL=url, RPLIK_DATA_DIR=str(tmp_path / "cache"))
        env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO_ROOT), env.get("PYTHONPATH")) if p)
        done = subprocess.run(
            [sys.executable, str(SCRIPT), "--out", str(out)],
            env=env,
            capture_output=True,
            text=True,
            timeout=600,
        )
    assert done.returncode == 0, done.stdout + done.stderr
    listed = figures.UNAVAILABLE_LIST
    assert sorted(p.name for p in out.iterdir()) == sorted([*figures.FIGURES, listed])
    assert (out / listed).read_text() == "", "every figure's data was served"
    for name in figures.FIGURES:
        png = out / name
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
        assert image.imread(png).std() > 0, f"{name} is blank"
    assert figures.stale(out) == []


@pytest.mark.slow
def test_without_the_data_the_calibration_figure_is_listed_unavailable(tmp_path: Path) -> None:
    """Offline (a closed port, an empty cache) the script still exits 0: the calibration figure
    is listed in unavailable.txt, which docs/conf.py reads to leave its block out."""
    out = tmp_path / "out"
    with socket.socket() as sock:  # a port nothing listens on
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    env = dict(
        os.environ, RPLIK_DATA_URL=f"http://127.0.0.1:{port}", RPLIK_DATA_DIR=str(tmp_path / "c")
    )
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO_ROOT), env.get("PYTHONPATH")) if p)
    done = subprocess.run(
        [sys.executable, str(SCRIPT), "--out", str(out)],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    calibration = set(figures.JOBS["calibration"].figures)
    assert set((out / figures.UNAVAILABLE_LIST).read_text().split()) == calibration
    drawn = {p.name for p in out.glob("*.png")}
    assert drawn == set(figures.FIGURES) - calibration
    assert "calibration: not drawn" in done.stdout
