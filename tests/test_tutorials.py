"""The tutorial notebooks run top to bottom, and they are committed without outputs.

Each notebook is executed with nbclient in a fresh kernel, with ``tutorials/`` as the working
directory and the checkout first on ``PYTHONPATH`` (so the notebooks import this rplik, installed
or not). Notebooks that use real recorded logs get them with ``rplik.datasets.fetch``: here
``RPLIK_DATA_URL`` points at a local HTTP server that serves the shared copy of the logs laid out
as upstream (``tests/dataserver.py``), and ``RPLIK_DATA_DIR`` at an empty cache, so the fetch,
its hash checks and its conversions run as a user's would. Without the shared copy, the URL
points at a closed port: the fetch fails, and the notebooks print a message and go on.

Each notebook that runs and shows a figure is written, with its outputs, to
``docs/_build/executed/`` (git-ignored): the docs build (``docs/conf.py``) renders those copies,
so the site shows the outputs without executing the notebooks a second time.
"""

from __future__ import annotations

import contextlib
import os
import socket
import sys
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

from tests.conftest import REALDATA, REPO_ROOT, SHARED  # noqa: E402
from tests.dataserver import serve_realdata  # noqa: E402

TUTORIALS = REPO_ROOT / "tutorials"
NOTEBOOKS = sorted(TUTORIALS.glob("[0-9][0-9]_*.ipynb"))
#: Where the executed copies go; docs/conf.py reads them from there (EXECUTED_DIR).
EXECUTED = REPO_ROOT / "docs" / "_build" / "executed"

sys.path.insert(0, str(TUTORIALS))
from _strip import has_outputs  # noqa: E402

sys.path.remove(str(TUTORIALS))


def test_the_tutorials_are_there() -> None:
    assert [p.name[:2] for p in NOTEBOOKS] == [
        "01", "02", "03", "04", "05", "06", "07", "08", "09", "10", "11"
    ]  # fmt: skip


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_is_committed_without_outputs(path: Path) -> None:
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    assert not has_outputs(nb), f"{path.name} holds outputs: run `python tutorials/_strip.py`"


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_runs_top_to_bottom(
    path: Path, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    with contextlib.ExitStack() as stack:
        if REALDATA.is_dir():
            url = stack.enter_context(serve_realdata(REALDATA, tmp_path / "server")).url
        else:
            url = f"http://127.0.0.1:{_closed_port()}"
        monkeypatch.setenv("RPLIK_DATA_URL", url)
        monkeypatch.setenv("RPLIK_DATA_DIR", str(tmp_path / "cache"))
        _run(path, monkeypatch)


def _closed_port() -> int:
    """A local port nothing listens on (bound, then released)."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _run(path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    nb = nbformat.read(path, as_version=4)
    pythonpath = os.pathsep.join([str(REPO_ROOT), os.environ.get("PYTHONPATH", "")]).rstrip(
        os.pathsep
    )
    monkeypatch.setenv("PYTHONPATH", pythonpath)
    monkeypatch.setenv("RPLIK_SHARED", str(SHARED))
    monkeypatch.setenv("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    client = nbclient.NotebookClient(
        nb,
        timeout=180,
        kernel_name="python3",
        resources={"metadata": {"path": str(TUTORIALS)}},
    )
    client.execute()  # raises CellExecutionError naming the cell on any failure
    images = [
        out
        for cell in nb.cells
        if cell.cell_type == "code"
        for out in cell.get("outputs", [])
        if "image/png" in out.get("data", {})
    ]
    assert images, f"{path.name} shows no figure"
    # Written to a temporary name and renamed, so a docs build never reads half a notebook.
    EXECUTED.mkdir(parents=True, exist_ok=True)
    partial = EXECUTED / f".{path.name}.{os.getpid()}.partial"
    nbformat.write(nb, partial)
    partial.replace(EXECUTED / path.name)
