"""The DaISy flexible robot arm: the reader, and the study of docs/scripts/daisy_arm.py."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from rplik.datasets import read_daisy
from rplik.exceptions import DataFormatError
from tests.conftest import REPO_ROOT

ARM = Path("daisy_robot_arm") / "robot_arm.dat"


def _study_module():
    spec = importlib.util.spec_from_file_location(
        "daisy_arm", REPO_ROOT / "docs" / "scripts" / "daisy_arm.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_reader_names_the_line_and_column_of_a_bad_value(tmp_path):
    path = tmp_path / "bad.dat"
    path.write_text("1.0 2.0\n3.0 x\n4.0\n\n5.0 nan\n")
    with pytest.raises(DataFormatError) as info:
        read_daisy(path)
    problems = info.value.problems
    assert problems == [
        f"{path}, line 2, column 2 (y): 'x' is not a finite number",
        f"{path}, line 3: 1 values, expected 2 (u, y)",
        f"{path}, line 5, column 2 (y): 'nan' is not a finite number",
    ]
    (tmp_path / "empty.dat").write_text("\n")
    with pytest.raises(DataFormatError, match="holds no sample"):
        read_daisy(tmp_path / "empty.dat")


@pytest.mark.realdata
def test_the_robot_arm_record(realdata):
    rec = read_daisy(realdata / ARM)
    assert rec["u"].shape == rec["y"].shape == (1024,)
    assert abs(rec["u"].mean()) < 1e-8 and abs(rec["y"].mean()) < 1e-8  # DaISy: zero-mean


@pytest.mark.realdata
@pytest.mark.slow
def test_daisy_study_fit_table(realdata, record_property):
    """The study without SARIMAX (statsmodels' exact likelihood of the chosen ARMAX(8, 8, 2)
    takes 7-13 s alone; ``python docs/scripts/daisy_arm.py`` prints that row, and
    tests/polynomial/test_pem.py compares rplik's ARMAX with SARIMAX on a simulated system)."""
    result = _study_module().study(realdata / ARM, with_sarimax=False)
    rows = {(r["family"], r["method"]): r for r in result["rows"]}
    record_property("daisy_rows", result["rows"])
    assert len(result["rows"]) == 12 and set(result["orders"]) == {"arx", "armax", "oe", "bj"}
    # the batch models simulate the unseen tail well, and the one-step predictions nearly exactly
    for family in ("ARX", "ARMAX", "OE", "BJ"):
        batch = next(r for (f, m), r in rows.items() if f == family and "recursive" not in m)
        assert batch["stable"] and batch["fit_simulation"] > 85.0, batch
    assert rows[("ARX", "least squares")]["fit_prediction"] > 99.0
    # warm-started recursive ARX and ARMAX track the batch fits
    for family, batch in (("ARX", "least squares"), ("ARMAX", "prediction error")):
        warm = rows[(family, "recursive, warm start")]
        assert abs(warm["fit_simulation"] - rows[(family, batch)]["fit_simulation"]) < 2.0
    assert np.isfinite(result["armax_batch"]["std"]).all()
