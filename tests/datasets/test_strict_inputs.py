"""Metadata read strictly and caps that bound memory (issue 27, items 4 and 5).

A key given twice, YAML 1.1-only numbers and booleans, sidecars that are not regular files,
sidecars linked into /proc, non-ASCII digits in the first line, gigabytes after a valid log and
absurd values: each a DataFormatError that names the file and line, never a silent reading.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from rplik.datasets import load_encoder_log, save_encoder_log
from rplik.exceptions import DataFormatError

REPO = Path(__file__).resolve().parents[2]
BODY = "t_s,q1_rad,tau1_Nm\n0.0,0.0,0.5\n0.001,0.001,0.25\n0.002,0.002,0.0\n"


def _log(tmp_path: Path, header: str = "", body: str = BODY, name: str = "log.csv") -> Path:
    path = tmp_path / name
    path.write_text(header + body, encoding="utf-8")
    return path


def _refused(path: Path, *needles: str) -> str:
    with pytest.raises(DataFormatError) as info:
        load_encoder_log(path)
    text = str(info.value)
    for needle in needles:
        assert needle in text, text
    return text


@pytest.mark.parametrize(
    ("header", "needles"),
    [
        ("# joints: {1: {counts_per_rev: 4096}}\n# joints: {1: {counts_per_rev: 8192}}\n",
         ("line 2", "'joints' is given twice")),
        ("# joints:\n#   1: {counts_per_rev: 4096, counts_per_rev: 8192}\n",
         ("line 2", "'counts_per_rev' is given twice")),
        ("# joints:\n#   1: {gear_ratio: 1}\n#   1: {gear_ratio: 2}\n", ("line 3", "given twice")),
        ("# joints: {1: {counts_per_rev: 4096, gear_ratio: 1:30}}\n", ("'1:30'", "base-60")),
        ("# joints: {1: {counts_per_rev: 010, gear_ratio: 1}}\n", ("'010'", "octal")),
        ("# joints: {1: {counts_per_rev: 4_096, gear_ratio: 1}}\n", ("'4_096'", "underscores")),
        ("# calibrated: yes\n", ("'yes'", "boolean")),
    ],
)  # fmt: skip
def test_metadata_that_would_be_read_silently_wrong_is_refused(tmp_path, header, needles):
    _refused(_log(tmp_path, header), str(tmp_path / "log.csv"), *needles)


def test_metadata_as_yaml_1_2_reads_it_is_accepted(tmp_path):
    header = "# joints: {1: {counts_per_rev: 4096, gear_ratio: 1.5e1}}\n# calibrated: true\n"
    df = load_encoder_log(_log(tmp_path, header))
    assert df.attrs["joints"][1]["gear_ratio"] == 15.0 and df.attrs["calibrated"] is True


def test_a_json_sidecar_with_a_duplicate_key_is_refused(tmp_path):
    path = _log(tmp_path)
    (tmp_path / "log.meta.json").write_text('{"operator": "a", "operator": "b"}')
    _refused(path, "log.meta.json", "'operator' is given twice")


@pytest.mark.parametrize("kind", ["fifo", "folder", "dangling", "proc"])
def test_a_sidecar_that_is_not_a_regular_data_file_is_an_error_not_a_skip(tmp_path, kind):
    path = _log(tmp_path)
    sidecar = tmp_path / "log.meta.yaml"
    if kind == "fifo":
        os.mkfifo(sidecar)
        needle = "FIFO"
    elif kind == "folder":
        sidecar.mkdir()
        needle = "folder"
    elif kind == "dangling":
        sidecar.symlink_to(tmp_path / "nowhere.yaml")
        needle = "dangling symlink"
    else:
        sidecar.symlink_to("/proc/self/status")
        needle = "system file"
    _refused(path, "log.meta.yaml", needle)


def test_a_symlinked_regular_sidecar_is_read_like_a_log(tmp_path):
    path = _log(tmp_path)
    real = tmp_path / "elsewhere.yaml"
    real.write_text("operator: somebody\n")
    (tmp_path / "log.meta.yaml").symlink_to(real)
    assert load_encoder_log(path).attrs["operator"] == "somebody"


def test_non_ascii_digits_in_the_first_line_are_refused(tmp_path):
    df = load_encoder_log(_log(tmp_path))
    save_encoder_log(df, tmp_path / "ok.csv")
    text = (tmp_path / "ok.csv").read_text(encoding="utf-8")
    arabic = text.replace("rows=3", "rows=\u0663", 1)  # ARABIC-INDIC DIGIT THREE
    assert arabic != text
    (tmp_path / "bad.csv").write_text(arabic, encoding="utf-8")
    _refused(tmp_path / "bad.csv", "line 1")


def test_an_absurd_value_is_named_by_line_and_column(tmp_path):
    body = BODY.replace("0.001,0.001,0.25", "0.001,0.001,1e99")
    _refused(_log(tmp_path, body=body), "line 3", "column 3 ('tau1_Nm')", "above 1e+15")


def test_a_short_file_without_newline_is_not_called_a_long_line(tmp_path):
    path = tmp_path / "log.csv"
    path.write_bytes(b"t_s,q1_rad")
    text = _refused(path)
    assert "longer than the limit" not in text and "no data rows" in text


@pytest.mark.slow
def test_a_valid_log_followed_by_4_gb_without_newline_is_refused_in_bounded_memory(tmp_path):
    """A sparse 4 GiB tail of NUL bytes: refused, its true length given, peak RSS < 500 MB."""
    if not Path("/proc/self/status").exists():
        pytest.skip("reads the peak RSS from Linux's /proc/self/status")
    path = _log(tmp_path)
    size = path.stat().st_size
    tail = 4 << 30
    with open(path, "r+b") as fh:
        fh.truncate(size + tail)  # sparse: no disk is spent on the NUL bytes
    probe = textwrap.dedent(
        """
        import sys
        sys.path.insert(0, sys.argv[1])
        from rplik.datasets import load_encoder_log
        from rplik.exceptions import DataFormatError
        try:
            load_encoder_log(sys.argv[2])
        except DataFormatError as exc:
            print(exc)
        # VmHWM: this process's own peak (ru_maxrss would keep the forking pytest worker's)
        status = open("/proc/self/status").read()
        print("peak_kB", status.split("VmHWM:")[1].split()[0])
        """
    )
    run = subprocess.run([sys.executable, "-c", probe, str(REPO), str(path)],
                         capture_output=True, text=True, check=True, timeout=300)  # fmt: skip
    assert f"line 5: line of {tail} bytes, longer than the limit" in run.stdout, run.stdout
    peak_mb = int(run.stdout.rsplit("peak_kB", 1)[1]) / 1024
    assert peak_mb < 500, f"peak RSS {peak_mb:.0f} MB"
