"""The release a user installs: sdist and wheel as ``python -m build`` makes them.

The build runs on a copy of exactly the files the sdist is made of, so the checkout is left as it
was. The wheel is then installed the way a user installs it -- pip into a fresh virtual environment
without the checkout on its path, the dependencies from the package index (pip's cache makes that
quick after the first time) -- and runs ``rplik reproduce --quick`` from a folder outside the
checkout.
Needs the package index (as ``pip install .`` does), so it is marked slow. The installed-wheel
test checks the release rather than the code being edited, needs the index and costs about a
tenth of the suite's CPU (~200 MB of dependencies installed, a reproduction in the new
environment), so it is marked ``release`` and runs with ``--release``: ``.ci/run`` runs it as a
step of its own; the developer's ``python -m pytest -n 2`` skips it, with that reason.
"""

from __future__ import annotations

import email.parser
import os
import re
import shutil
import subprocess
import sys
import tarfile
import textwrap
import zipfile
from pathlib import Path

import pytest

import rplik
from rplik.datasets import list_datasets

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[1]
# What the sdist is made of (MANIFEST.in and pyproject.toml say what goes in).
SDIST_INPUTS = ("pyproject.toml", "README.md", "LICENSE", "CHANGELOG.md", "MANIFEST.in")
SDIST_FOLDERS = ("rplik", "datasets")
SUPPORTED = ("3.10", "3.11", "3.12", "3.13")
# A warning in a build log: `python -m build` prints setuptools' warnings as "WARNING ...",
# pip as "BuildBackendWarning: ...", distutils as "warning: ...".
WARNING = re.compile(r"\bwarning\b", re.IGNORECASE)


def _run(cmd: list[str], timeout: float = 900, **kwargs) -> subprocess.CompletedProcess[str]:
    """Run ``cmd``; on failure the assertion shows its whole output."""
    proc = subprocess.run(
        cmd, capture_output=True, text=True, timeout=timeout, check=False, **kwargs
    )
    assert proc.returncode == 0, (
        f"{' '.join(map(str, cmd))} exited {proc.returncode}\n{proc.stdout}\n{proc.stderr}"
    )
    return proc


def _user_env(venv: Path) -> dict[str, str]:
    """The environment of a user who activated ``venv``: no checkout on the path."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env["VIRTUAL_ENV"] = str(venv)
    env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    return env


def _package_files() -> dict[str, Path]:
    """Wheel name -> checkout file of every module, shipped dataset, motor data and C template."""
    ignore = ("__pycache__",)
    files = {
        p.relative_to(REPO).as_posix(): p
        for p in (REPO / "rplik").rglob("*")
        if p.is_file() and not set(p.parts) & set(ignore) and p.suffix in (".py", ".json", ".in")
    }
    for name in list_datasets():
        for p in (REPO / "datasets" / name).iterdir():
            files[f"rplik/_shipped/{name}/{p.name}"] = p
    return files


@pytest.fixture(scope="module")
def dist(tmp_path_factory: pytest.TempPathFactory) -> dict[str, object]:
    """Build sdist and wheel from a copy of the sdist's inputs; return the paths and the log."""
    src = tmp_path_factory.mktemp("src")
    for item in SDIST_INPUTS:
        shutil.copy(REPO / item, src / item)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info")
    for folder in SDIST_FOLDERS:
        shutil.copytree(REPO / folder, src / folder, ignore=ignore)
    out = tmp_path_factory.mktemp("dist")
    # PYTHONDONTWRITEBYTECODE makes distutils warn that byte-compiling is disabled: that says
    # nothing about the package, so the build runs as it would on a user's machine.
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    proc = _run([sys.executable, "-m", "build", "--outdir", str(out), str(src)], env=env)
    (sdist,) = out.glob("rplik-*.tar.gz")
    (wheel,) = out.glob("rplik-*.whl")
    return {"sdist": sdist, "wheel": wheel, "log": proc.stdout + proc.stderr}


def test_build_is_quiet(dist):
    """No warning category in the build log (setuptools used to print ~280 lines of them)."""
    warnings = sorted({m.group(0) for m in WARNING.finditer(dist["log"])})
    lines = [line for line in dist["log"].splitlines() if WARNING.search(line)]
    assert not warnings, f"{warnings} in the build log:\n" + "\n".join(lines[:20])


def test_twine_check_passes(dist):
    proc = _run([sys.executable, "-m", "twine", "check", "--strict", str(dist["sdist"])])
    assert "PASSED" in proc.stdout
    proc = _run([sys.executable, "-m", "twine", "check", "--strict", str(dist["wheel"])])
    assert "PASSED" in proc.stdout


def test_wheel_holds_the_package_datasets_and_motor_data(dist):
    names = set(zipfile.ZipFile(dist["wheel"]).namelist())
    expected = _package_files()
    assert "rplik/drives/data/induction_motors.json" in expected
    assert "rplik/_shipped/helix/helix.csv" in expected
    missing = sorted(set(expected) - names)
    assert not missing, f"not in the wheel: {missing}"
    with zipfile.ZipFile(dist["wheel"]) as wheel:
        for name, path in expected.items():
            assert wheel.read(name) == path.read_bytes(), f"{name} differs from the checkout"
    assert not [n for n in names if n.startswith(("tests/", "datasets/", "docs/"))]


def test_sdist_holds_what_the_wheel_is_built_from(dist):
    with tarfile.open(dist["sdist"]) as sdist:
        names = {n.split("/", 1)[1] for n in sdist.getnames() if "/" in n}
    top = f"rplik-{rplik.__version__}"
    assert dist["sdist"].name == f"{top}.tar.gz"
    for item in (*SDIST_INPUTS, "rplik/drives/data/induction_motors.json"):
        assert item in names, f"{item} not in the sdist"
    for name in list_datasets():
        for p in (REPO / "datasets" / name).iterdir():
            assert f"datasets/{name}/{p.name}" in names
    assert not [n for n in names if n.startswith("tests/")], "partial tests in the sdist"


def test_metadata_version_and_classifiers(dist):
    with zipfile.ZipFile(dist["wheel"]) as wheel:
        text = wheel.read(f"rplik-{rplik.__version__}.dist-info/METADATA").decode()
    meta = email.parser.Parser().parsestr(text)
    assert meta["Version"] == rplik.__version__
    assert dist["wheel"].name.startswith(f"rplik-{rplik.__version__}-py3-none-any")
    assert meta["Requires-Python"] == f">={SUPPORTED[0]}"
    classifiers = set(meta.get_all("Classifier"))
    versions = {c.rsplit(" ", 1)[1] for c in classifiers if re.fullmatch(r".* :: 3\.\d+", c)}
    assert versions == set(SUPPORTED)
    assert meta["Keywords"] and meta["License-Expression"] == "BSD-3-Clause"
    changelog = (REPO / "CHANGELOG.md").read_text(encoding="utf-8")
    assert re.search(rf"^## (\[?{re.escape(rplik.__version__)}\]?|Unreleased)", changelog, re.M)


@pytest.mark.release
def test_installed_wheel_reproduces_outside_the_checkout(dist, tmp_path):
    venv = tmp_path / "venv"
    # pip runs from this interpreter into the new environment (``pip --python``, pip >= 22.3):
    # the same resolver and installer, without seeding pip into it; no byte-compiling of the
    # ~200 MB of dependencies (Python compiles what it imports). Together 1/4 of the CPU.
    _run([sys.executable, "-m", "venv", "--without-pip", str(venv)])
    env = _user_env(venv)
    python = str(venv / "bin" / "python")
    pip = [sys.executable, "-m", "pip", "--python", python, "install", "-q", "--no-compile"]
    _run([*pip, str(dist["wheel"])], env=env)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    script = textwrap.dedent(
        """
        import importlib.metadata
        import rplik
        from rplik.datasets import list_datasets, load_dataset
        from rplik.datasets.registry import datasets_root
        from rplik.drives.params import list_motors, load_motor
        print(rplik.__file__)
        print(datasets_root())
        print(importlib.metadata.version("rplik"), rplik.__version__)
        print(" ".join(list_datasets()))
        print(" ".join(f"{name}={len(load_dataset(name))}" for name in list_datasets()))
        print(len([load_motor(name) for name in list_motors()]))
        """
    )
    lines = _run([python, "-c", script], cwd=elsewhere, env=env).stdout.splitlines()
    site = str(venv / "lib")
    assert lines[0].startswith(site), f"rplik imported from {lines[0]}, not from the venv"
    assert f"{site}/" in lines[1] and "_shipped" in lines[1]  # a MultiplexedPath on 3.11
    assert lines[2] == f"{rplik.__version__} {rplik.__version__}"
    assert lines[3].split() == list_datasets()
    assert all(int(n.split("=")[1]) > 0 for n in lines[4].split())
    assert int(lines[5]) >= 1

    out = elsewhere / "results"
    _run(
        [str(venv / "bin" / "rplik"), "reproduce", "--quick", "--out", str(out)],
        cwd=elsewhere,
        env=env,
    )
    for name in ("report.md", "table3.csv", "table4.csv"):
        assert (out / name).stat().st_size > 0, f"rplik reproduce --quick wrote no {name}"
    assert list((out / "figures").glob("*.png")), "rplik reproduce --quick wrote no figure"
