"""A local HTTP server laid out as the upstream repositories of :mod:`rplik.datasets.remote`.

:func:`serve_realdata` builds, in a temporary folder, the tree ``{owner}/{repo}/{commit}/{path}``
of every catalogued file as symlinks to the shared development copy (``../shared/realdata``,
never copied into the repository), and serves it with :mod:`http.server` on 127.0.0.1 (a free
port) in a thread. ``RPLIK_DATA_URL`` pointed at it makes :func:`rplik.datasets.fetch` download
through it exactly as it would from GitHub.
"""

from __future__ import annotations

import contextlib
import functools
import http.server
import threading
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from rplik.datasets.remote import REMOTE_DATASETS


@dataclass
class DataServer:
    """A running server: its base URL, its folder, and the paths it was asked for."""

    url: str
    root: Path
    requests: list[str] = field(default_factory=list)


def build_tree(realdata: Path, root: Path) -> Path:
    """Symlink every catalogued file of ``realdata`` to its upstream URL path under ``root``."""
    for ds in REMOTE_DATASETS.values():
        for f in ds.files:
            link = root / f.repository / f.commit / f.path
            link.parent.mkdir(parents=True, exist_ok=True)
            link.symlink_to(realdata / ds.name / f.local)
    return root


@contextlib.contextmanager
def serve_realdata(realdata: Path, root: Path) -> Iterator[DataServer]:
    """Serve ``realdata`` laid out as upstream from ``root`` (built here) until the block ends."""
    build_tree(realdata, root)
    server_state = DataServer(url="", root=root)

    class Handler(http.server.SimpleHTTPRequestHandler):
        def do_GET(self) -> None:
            server_state.requests.append(self.path)
            super().do_GET()

        def log_message(self, format: str, *args: object) -> None:
            pass  # quiet

    handler = functools.partial(Handler, directory=str(root))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    server_state.url = f"http://127.0.0.1:{httpd.server_address[1]}"
    # shutdown() waits for serve_forever's next poll: every 0.5 s by default, which each test
    # that serves the logs paid at its teardown.
    thread = threading.Thread(target=httpd.serve_forever, args=(0.01,), daemon=True)
    thread.start()
    try:
        yield server_state
    finally:
        httpd.shutdown()
        httpd.server_close()
        thread.join()
