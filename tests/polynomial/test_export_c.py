"""``rplik export-c``: the C99 estimator compiled with the system compiler equals the Python one.

The C is built as its header says (``-std=c99 -O2 -ffp-contract=off``, warnings as errors) and
run by its example ``main`` on 10⁵ samples that excite wind-up (half the regressor falls silent
half way, with forgetting and anti-windup on); its predictions and parameters after every
sample are compared with the Python estimator's at 1e-12 of their scale. The C and the Python
perform the same operations in the same order, so in practice they agree bit for bit; 1e-12
leaves room for a compiler that evaluates ``a * b + c`` differently. The tests skip when no C
compiler is installed.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from scipy.signal import lfilter

from rplik.cli import main
from rplik.exceptions import OutputExistsError, ParameterError
from rplik.filters import RecursiveLeastSquares
from rplik.polynomial import RecursiveARX, export_c

COMPILER = shutil.which("cc") or shutil.which("gcc")
needs_cc = pytest.mark.skipif(COMPILER is None, reason="no C compiler (cc or gcc) on PATH")
N = 100_000  # the figure (slow tests); the other orders run on fewer samples
FLAGS = ["-std=c99", "-O2", "-ffp-contract=off", "-Wall", "-Wextra", "-pedantic", "-Werror"]


def _build(folder: Path, source: str) -> Path:
    exe = folder / "example"
    subprocess.run([COMPILER, *FLAGS, "-o", str(exe), "main.c", source], cwd=folder, check=True)
    return exe


def _run(exe: Path, rows: np.ndarray) -> np.ndarray:
    text = "\n".join(" ".join(repr(v) for v in row) for row in rows.tolist()) + "\n"
    out = subprocess.run([str(exe)], input=text, capture_output=True, text=True, check=True)
    return np.array(out.stdout.split(), dtype=float).reshape(rows.shape[0], -1)


def _close(c: np.ndarray, py: np.ndarray) -> None:
    scale = max(1.0, float(np.abs(py).max()))
    assert float(np.abs(c - py).max()) <= 1e-12 * scale


@needs_cc
@pytest.mark.slow
def test_c_rls_equals_python_over_1e5_samples(tmp_path):
    rng = np.random.default_rng(0)
    H = rng.normal(size=(N, 4))
    z = H @ np.array([1.0, 2.0, 3.0, 4.0]) + 0.1 * rng.normal(size=N)
    H[N // 2 :, 2:] = 0.0  # two directions unexcited from here on: wind-up, held by max_trace
    paths = export_c("rls", tmp_path, dim=4, lam=0.99, P0=100.0, max_trace=50.0)
    c = _run(_build(tmp_path, paths[1].name), np.column_stack([z, H]))
    res = RecursiveLeastSquares(4, lam=0.99, P0=100.0, max_trace=50.0).batch_filter(z, H)
    _close(c[:, 1:], res.x)
    _close(c[:, 0], res.z_pred[:, 0])


@needs_cc
@pytest.mark.parametrize(
    ("orders", "n"),
    [pytest.param((2, 2, 1), N, marks=pytest.mark.slow), ((1, 3, 0), 5000), ((0, 2, 2), 5000)],
    ids=["2-2-1", "1-3-0", "FIR"],
)
def test_c_arx_equals_python(tmp_path, orders, n):
    na, nb, nk = orders
    rng = np.random.default_rng(1)
    u = rng.normal(size=n)
    y = lfilter([0.0, 1.0, 0.5], [1.0, -1.5, 0.7], u) + 0.1 * rng.normal(size=n)
    paths = export_c("arx", tmp_path, na=na, nb=nb, nk=nk, lam=0.995, max_trace=1e4)
    c = _run(_build(tmp_path, paths[1].name), np.column_stack([y, u]))
    model = RecursiveARX(na, nb, nk, lam=0.995, max_trace=1e4)
    res = model.batch_filter(y, u)
    _close(c[:, 1:], res.x)
    _close(c[:, 0], res.z_pred[:, 0])


@needs_cc
def test_the_timing_mode_reports_a_cost(tmp_path):
    paths = export_c("arx", tmp_path, na=2, nb=2)
    exe = _build(tmp_path, paths[1].name)
    rows = np.random.default_rng(2).normal(size=(1000, 2))
    text = "\n".join(f"{a!r} {b!r}" for a, b in rows.tolist())
    out = subprocess.run(
        [str(exe), "-t", "3"], input=text, capture_output=True, text=True, check=True
    )
    assert re.match(r"[0-9.e+-]+ ns per update \(1000 samples x 3 passes", out.stdout)


def test_the_estimator_sources_are_dependency_free(tmp_path):
    paths = export_c("arx", tmp_path, na=3, nb=2, nk=1, lam=0.98, P0=50.0, max_trace=100.0)
    header, source = (p.read_text() for p in paths[:2])
    assert re.findall(r"#include\s+(\S+)", header + source) == ['"rplik_arx.h"']
    for word in ("malloc", "free(", "printf", "math.h"):
        assert word not in header + source
    assert "#define RPLIK_ARX_LAM 0.98" in header and "#define RPLIK_ARX_MAX_TRACE 100.0" in header
    assert "#define RPLIK_ARX_P0 50.0" in header and "#define RPLIK_ARX_DIM 5" in header


def test_export_c_refuses_bad_settings_and_existing_files(tmp_path):
    with pytest.raises(ParameterError, match="'lam' parameter of RecursiveLeastSquares"):
        export_c("rls", tmp_path, dim=3, lam=1.5)
    with pytest.raises(ParameterError, match="needs 'dim'"):
        export_c("rls", tmp_path)
    with pytest.raises(
        ParameterError, match="'dim' parameter of export_c must equal na \\+ nb = 4"
    ):
        export_c("arx", tmp_path, na=2, nb=2, dim=3)
    with pytest.raises(ParameterError, match="'prefix' parameter"):
        export_c("rls", tmp_path, dim=2, prefix="9bad")
    assert not any(tmp_path.iterdir())  # nothing written on a refusal
    export_c("rls", tmp_path, dim=2)
    with pytest.raises(OutputExistsError, match=r"would overwrite rplik_rls\.h"):
        export_c("rls", tmp_path, dim=2)
    export_c("rls", tmp_path, dim=2, overwrite=True)


def test_cli_writes_the_files_and_reports_errors(tmp_path, capsys):
    out = tmp_path / "c"
    assert (
        main(["export-c", "--method", "arx", "--dim", "2,2,1", "--lam", "0.99", "--out", str(out)])
        == 0
    )
    printed = capsys.readouterr().out
    assert "rplik_arx.h" in printed and "-ffp-contract=off" in printed
    header = (out / "rplik_arx.h").read_text()
    assert "rplik export-c --method arx --dim 2,2,1 --lam 0.99" in header
    assert main(["export-c", "--method", "arx", "--dim", "2,2", "--out", str(out)]) == 2
    assert "--force" in capsys.readouterr().err
    assert main(["export-c", "--method", "rls", "--dim", "2,2", "--out", str(out)]) == 2
    assert "--dim for --method rls must be one integer M" in capsys.readouterr().err
    assert main(["export-c", "--method", "rls", "--dim", "3", "--out", str(out), "--force"]) == 0
