"""Shipped datasets: listing, loading, checksum verification, regeneration.

Loading them from an installed wheel, outside the checkout, is tests/test_release.py's job
(every dataset, from the wheel a user installs).
"""

from __future__ import annotations

import hashlib
import re
import shutil
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

if sys.version_info >= (3, 11):
    import tomllib
else:  # tomllib is new in 3.11; tomli is the same parser (in the test extra for 3.10)
    import tomli as tomllib

from rplik.datasets import dataset_path, list_datasets, load_dataset, registry
from rplik.datasets.registry import CHECKSUM_FILE as CHECKSUM
from rplik.exceptions import DataFormatError, ParameterError

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tools"))
from build_datasets import BUILDERS, build  # noqa: E402  (tools/ is not part of the package)


@pytest.mark.parametrize("name", list_datasets())
def test_every_shipped_dataset_loads(name):
    df = load_dataset(name)
    assert len(df) > 0 and df.index.name == "t_s"
    folder = dataset_path(name)
    readme = folder.joinpath("README.md").read_text()
    assert "python tools/build_datasets.py" in readme or "python -m rplik" in readme
    sums = registry.read_checksums(folder.joinpath("SHA256SUMS").read_text(), name)
    assert f"{name}.csv" in sums
    for fname, digest in sums.items():
        assert digest in readme, f"README of {name} does not state the checksum of {fname}"


def test_every_dataset_folder_is_complete():
    root = REPO / "datasets"
    folders = [p for p in root.iterdir() if p.is_dir() and not p.name.startswith((".", "_"))]
    assert sorted(p.name for p in folders) == list_datasets()


def test_sine_sweep_matches_its_formulas():
    df = load_dataset("sine_sweep_example")
    t = df.index.to_numpy()
    q1 = 0.8 * np.sin(np.pi * t) + 0.3 * np.sin(3 * np.pi * t)
    # q1 comes from encoder counts: within half a count of the formula.
    half_count = 0.5 * 2 * np.pi / (4096 * 50)
    assert np.max(np.abs(df["q1_rad"] - q1)) <= half_count * (1 + 1e-9)
    np.testing.assert_allclose(df["q3_m"], 0.2 + 0.05 * np.cos(2.5 * np.pi * t), atol=1e-12)
    np.testing.assert_allclose(
        df["qdd2_m_s2"], -0.1 * (1.5 * np.pi) ** 2 * np.sin(1.5 * np.pi * t), atol=1e-11
    )


# Every log is compared with its regeneration by value, at the accuracy its producer guarantees
# (docs/explanations/tolerances.md); the files around it (the sidecar, the README and the
# checksums) must come back byte for byte, the digests apart.
# * The writer rounds to 12 significant digits, so a value computed one ulp apart on another
#   numpy (its SIMD sin and cos) may round to the neighbouring 12th digit: 1e-11 of the value.
# * The closed-loop logs come out of SciPy's Radau at simulate's rtol 1e-6: a rounding-level
#   change anywhere changes its steps and moves the states by up to the integrator's global
#   error (1e-6 of a column's scale measured after issue 24's reference spline), so they are
#   compared at 100 times the rtol, and an encoder count may move by one where a position
#   sits at a count's edge.
# * The reference of excitation_closed_loop comes out of design_excitation's optimiser
#   (scipy.optimize), whose optimum moves in the fifth digit between SciPy releases (1.17 ->
#   1.18: 1e-4 of each column's largest value, found by .ci/run on a fresh install), and the
#   closed-loop log follows it: 10x wider than that.
#: name -> (relative tolerance, of each value or of its column's scale)
REGENERATION_TOLERANCE: dict[str, tuple[float, str]] = {
    "excitation_closed_loop": (1e-3, "column"),
    "helix_closed_loop": (1e-4, "column"),
}
WRITER_DIGITS_TOLERANCE = (1e-11, "value")
SHA256 = re.compile(r"\b[0-9a-f]{64}\b")


def _same_values(name: str, made: Path, shipped: Path, tolerance: tuple[float, str]) -> None:
    rtol, of = tolerance
    a = pd.read_csv(made / f"{name}.csv", comment="#")
    b = pd.read_csv(shipped / f"{name}.csv", comment="#")
    assert list(a.columns) == list(b.columns) and len(a) == len(b), f"{name}: shape differs"
    for c in b.columns:
        x, y = a[c].to_numpy(dtype=float), b[c].to_numpy(dtype=float)
        if of == "value":
            tol = rtol * np.abs(y)
        else:
            tol = np.full_like(y, rtol * max(np.abs(y).max(), 1.0 if c.startswith("enc") else 0.0))
        worst = int(np.argmax(np.abs(x - y) - tol))
        assert np.all(np.abs(x - y) <= tol), (
            f"{name}/{c} row {worst}: {x[worst]!r} against the shipped {y[worst]!r} "
            f"(tolerance {rtol:g} of the {of})"
        )
    for fname in ("README.md", CHECKSUM):
        made_text = SHA256.sub("<sha256>", (made / fname).read_text(encoding="utf-8"))
        shipped_text = SHA256.sub("<sha256>", (shipped / fname).read_text(encoding="utf-8"))
        assert made_text == shipped_text, f"{name}/{fname} differs beyond its checksums"


@pytest.mark.slow
def test_regenerating_gives_the_shipped_logs(tmp_path):
    for name in BUILDERS:
        folder = build(name, tmp_path)
        shipped = REPO / "datasets" / name
        assert sorted(f.name for f in folder.iterdir()) == sorted(f.name for f in shipped.iterdir())
        if all(f.read_bytes() == (shipped / f.name).read_bytes() for f in folder.iterdir()):
            continue
        for f in folder.iterdir():
            if f.name not in (f"{name}.csv", "README.md", CHECKSUM):
                assert f.read_bytes() == (shipped / f.name).read_bytes(), f"{name}/{f.name} differs"
        _same_values(
            name, folder, shipped, REGENERATION_TOLERANCE.get(name, WRITER_DIGITS_TOLERANCE)
        )


def _copy_dataset(tmp_path, monkeypatch, name="sine_sweep_example"):
    root = tmp_path / "datasets"
    shutil.copytree(REPO / "datasets" / name, root / name)
    monkeypatch.setattr(registry, "datasets_root", lambda: root)
    return root / name


def test_checksum_mismatch_is_a_clear_error(tmp_path, monkeypatch):
    folder = _copy_dataset(tmp_path, monkeypatch)
    csv = folder / "sine_sweep_example.csv"
    data = bytearray(csv.read_bytes())
    data[-3] = ord("9") if data[-3] != ord("9") else ord("8")
    csv.write_bytes(bytes(data))
    digest = hashlib.sha256(bytes(data)).hexdigest()
    with pytest.raises(DataFormatError, match="checksum verification failed") as info:
        load_dataset("sine_sweep_example")
    assert any("sine_sweep_example.csv: SHA-256 is " + digest in p for p in info.value.problems)
    load_dataset("sine_sweep_example", verify=False)  # explicit opt-out still reads it


def test_unlisted_or_missing_files_fail(tmp_path, monkeypatch):
    folder = _copy_dataset(tmp_path, monkeypatch)
    (folder / "extra.json").write_text("{}")
    (folder / "sine_sweep_example.meta.yaml").unlink()
    with pytest.raises(DataFormatError) as info:
        load_dataset("sine_sweep_example")
    text = str(info.value)
    assert "extra.json: data file not listed" in text
    assert "sine_sweep_example.meta.yaml: listed in SHA256SUMS but missing" in text


def test_unknown_dataset_name():
    with pytest.raises(ParameterError, match="'name' parameter of load_dataset must be one of"):
        load_dataset("no_such_log")


def test_pyproject_ships_every_package():
    """The wheel needs an explicit package list (to map datasets/ to rplik._shipped)."""
    config = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(config["packages"])
    found = {  # every folder under rplik/ holding Python modules is a package
        ".".join(p.parent.relative_to(REPO).parts)
        for p in (REPO / "rplik").rglob("*.py")
        if "__pycache__" not in p.parts
    }
    assert found <= listed, f"add to [tool.setuptools] packages: {sorted(found - listed)}"
    assert config["package-dir"]["rplik._shipped"] == "datasets"
