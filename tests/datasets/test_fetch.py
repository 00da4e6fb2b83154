"""``rplik.datasets.fetch`` and ``rplik datasets``, through a real local HTTP server.

The server (``tests/dataserver.py``) serves the shared development copy of the logs laid out as
the upstream URL paths, so every download, hash check, cache hit and conversion runs as it
would against GitHub. Skipped when ``../shared/realdata`` is absent.
"""

from __future__ import annotations

import hashlib
import re
import warnings

import numpy as np
import pandas as pd
import pytest

from rplik.cli import main
from rplik.datasets import fetch, load_encoder_log
from rplik.datasets import maps as known
from rplik.datasets.remote import REMOTE_DATASETS
from rplik.exceptions import DataFormatError, ParameterError
from tests.conftest import REPO_ROOT
from tests.dataserver import serve_realdata

pytestmark = pytest.mark.realdata

NAMES = sorted(REMOTE_DATASETS)


@pytest.fixture
def server(realdata, tmp_path):  # type: ignore[no-untyped-def]
    with serve_realdata(realdata, tmp_path / "server") as srv:
        yield srv


def _fetch(name, server, tmp_path):  # type: ignore[no-untyped-def]
    return fetch(name, data_dir=tmp_path / "cache", base_url=server.url)


@pytest.mark.parametrize("name", NAMES)
def test_fetch_gives_the_upstream_bytes_and_logs_rplik_reads(name, server, tmp_path, realdata):  # type: ignore[no-untyped-def]
    ds = _fetch(name, server, tmp_path)
    assert len(server.requests) == len(REMOTE_DATASETS[name].files)
    for local, path in ds.files.items():
        assert path.read_bytes() == (realdata / name / local).read_bytes(), local
    for table, path in ds.tables.items():  # the conversion the docs were written on, to the byte
        shared = realdata / name / table
        if not shared.is_file():
            shared = realdata / name / "tiago" / table
        assert path.read_bytes() == shared.read_bytes(), table
    cmap = getattr(
        known,
        {"panda": "PANDA_GAZ2019", "kuka-kr300": "KUKA_KR300_WEIGAND2021"}.get(
            REMOTE_DATASETS[name].column_map, "TIAGO_FIGAROH"
        ),
    )
    for log, path in ds.logs.items():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            got = load_encoder_log(path)
            if log in ds.tables:
                want = load_encoder_log(ds.tables[log], column_map=cmap)
                pd.testing.assert_frame_equal(got, want, check_exact=True)
        assert got.index.name == "t_s"
    assert ds.licence.startswith(REMOTE_DATASETS[name].licence)
    assert ds.citation == REMOTE_DATASETS[name].citation


def test_the_tiago_and_tx40_logs_are_those_of_the_readers(server, tmp_path, realdata) -> None:  # type: ignore[no-untyped-def]
    from rplik.datasets.robot_maps import load_tx40_figaroh

    ds = _fetch("figaroh_tiago_tx40", server, tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        tiago = load_encoder_log(list(ds.tables.values()), column_map=known.TIAGO_FIGAROH)
        pd.testing.assert_frame_equal(ds.load("tiago.csv"), tiago, check_exact=True)
    tx40 = load_tx40_figaroh(realdata / "figaroh_tiago_tx40" / "staubli_tx40")
    got = ds.load("staubli_tx40.csv")
    np.testing.assert_array_equal(got.to_numpy(), tx40.to_numpy())
    assert list(got.columns) == list(tx40.columns)


def test_a_second_fetch_is_served_by_the_cache(server, tmp_path) -> None:  # type: ignore[no-untyped-def]
    first = _fetch("kuka_kr300_weigand2021", server, tmp_path)
    n = len(server.requests)
    assert n == 3
    again = _fetch("kuka_kr300_weigand2021", server, tmp_path)
    assert len(server.requests) == n  # nothing asked of the server
    assert again.logs == first.logs


def test_the_environment_names_the_server_and_the_cache(server, tmp_path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.setenv("RPLIK_DATA_URL", server.url)
    monkeypatch.setenv("RPLIK_DATA_DIR", str(tmp_path / "env-cache"))
    ds = fetch("daisy_robot_arm")
    assert ds.files["robot_arm.dat"] == tmp_path / "env-cache" / "daisy_robot_arm" / "robot_arm.dat"
    assert server.requests == [
        "/paaraujo/QNN/94429857b0cea4ba62b98049ae3e08bf1b7edd96/data/robot_arm.dat"
    ]


def test_the_library_prints_nothing_unless_given_progress(server, tmp_path, capfd) -> None:  # type: ignore[no-untyped-def]
    seen: list[tuple[str, str]] = []
    fetch("kuka_kr300_weigand2021", data_dir=tmp_path / "quiet", base_url=server.url)
    out, err = capfd.readouterr()
    assert out == "" and err == ""  # pooch's "Downloading data from ..." held back too
    ds = REMOTE_DATASETS["kuka_kr300_weigand2021"]
    fetch(ds.name, data_dir=tmp_path / "told", base_url=server.url,
          progress=lambda name, url: seen.append((name, url)))  # fmt: skip
    assert seen == [(f.local, f.url(server.url)) for f in ds.files]
    seen.clear()
    fetch(ds.name, data_dir=tmp_path / "told", base_url=server.url,
          progress=lambda name, url: seen.append((name, url)))  # fmt: skip
    assert seen == []  # all cached: nothing downloaded, nothing reported
    assert capfd.readouterr() == ("", "")


def test_the_cli_prints_one_line_per_download_in_its_own_format(server, tmp_path, capfd) -> None:  # type: ignore[no-untyped-def]
    args = ["datasets", "fetch", "figaroh_tiago_tx40", "--data-dir", str(tmp_path), "--url",
            server.url]  # fmt: skip
    assert main(args) == 0
    err = capfd.readouterr().err.splitlines()
    files = REMOTE_DATASETS["figaroh_tiago_tx40"].files
    assert err == [f"downloading {f.local} from {f.url(server.url)}" for f in files]
    assert main(args) == 0
    assert capfd.readouterr().err == ""  # the second run downloads nothing


def test_a_corrupted_download_is_refused_and_not_kept(server, tmp_path) -> None:  # type: ignore[no-untyped-def]
    f = REMOTE_DATASETS["daisy_robot_arm"].files[0]
    served = server.root / f.repository / f.commit / f.path
    good = served.read_bytes()
    served.unlink()
    served.write_bytes(good.replace(b"1", b"2", 1))  # one digit changed
    bad_hash = hashlib.sha256(served.read_bytes()).hexdigest()
    with pytest.raises(DataFormatError) as err:
        _fetch("daisy_robot_arm", server, tmp_path)
    msg = str(err.value)
    assert "robot_arm.dat" in msg and f.sha256 in msg and bad_hash in msg
    folder = tmp_path / "cache" / "daisy_robot_arm"
    assert not (folder / "robot_arm.dat").exists()
    assert not folder.is_dir() or not any(folder.iterdir())  # no partial download either


def test_an_unknown_name_is_refused_with_the_known_ones(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ParameterError, match=r"must be one of .*'daisy_robot_arm'.*'franka_panda"):
        fetch("panda", data_dir=tmp_path)
    assert main(["datasets", "fetch", "panda", "--data-dir", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert all(n in err for n in NAMES)


def test_the_cli_lists_names_with_licences(capsys) -> None:  # type: ignore[no-untyped-def]
    assert main(["datasets", "list"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in out] == NAMES
    for line, name in zip(out, NAMES, strict=True):
        assert REMOTE_DATASETS[name].licence in line


def test_the_cli_fetch_prints_licence_and_citation_and_copies_logs(
    server, tmp_path, capsys
) -> None:  # type: ignore[no-untyped-def]
    args = ["datasets", "fetch", "kuka_kr300_weigand2021", "--data-dir", str(tmp_path / "c"),
            "--url", server.url, "--out", str(tmp_path / "out")]  # fmt: skip
    assert main(args) == 0
    out = capsys.readouterr().out
    ds = REMOTE_DATASETS["kuka_kr300_weigand2021"]
    assert f"licence:  {ds.licence}" in out and ds.citation in out and ds.commit in out
    assert sorted(p.name for p in (tmp_path / "out").glob("*.csv")) == [
        "kr300_traj_A.csv", "kr300_traj_B.csv", "kr300_traj_C.csv"
    ]  # fmt: skip
    assert main(args) == 2  # the copies exist: refused without --force
    assert "--force" in capsys.readouterr().err
    assert main([*args, "--force"]) == 0


def _documented_row(label: str) -> np.ndarray:
    """The Panda row ``label`` of the real-robot table in docs/robots.md."""
    text = (REPO_ROOT / "docs" / "robots.md").read_text(encoding="utf-8")
    line = next(ln for ln in text.splitlines() if ln.startswith(f"| {label} |"))
    return np.array([float(c) for c in line.strip("|").split("|")[1:8]])


def test_from_an_empty_cache_to_the_documented_panda_table(server, tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    """Fetch, split in halves as the docs do, run the documented command, get the table."""
    from rplik.datasets import save_encoder_log

    cache = tmp_path / "empty-cache"
    assert not cache.exists()
    ds = fetch("franka_panda_gaz2019", data_dir=cache, base_url=server.url)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # irregular sampling, resampled by the recipe
        df = ds.load()
    t = df.index.to_numpy()
    mid = 0.5 * (t[0] + t[-1])  # RobotLog.halves: [t0, mid) and [mid, end]
    first = save_encoder_log(df[t < mid], tmp_path / "first.csv")
    second = save_encoder_log(df[t >= mid], tmp_path / "second.csv")
    capsys.readouterr()
    code = main(["identify", str(first), "--model",
                 "urdf:panda?lock=panda_finger_joint1,panda_finger_joint2",
                 "--velocity-threshold", "0", "--validate", str(second)])  # fmt: skip
    out = capsys.readouterr().out
    assert code == 0, out
    line = next(ln for ln in out.splitlines() if ln.startswith("validation"))
    got = np.array([float(v) for v in line.split()[1:]])
    # The docs print 3 decimals of the same computation: equal within the rounding (5e-4),
    # plus 1e-6 for the CLI's own 4-decimal print.
    want = _documented_row("rplik default (10 Hz, parallel filter /10, WLS)")
    np.testing.assert_allclose(got, want, rtol=0, atol=5e-4 + 1e-4)
    assert re.search(r"model urdf:panda\?lock=.*: 7 joints", out)
