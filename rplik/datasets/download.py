"""``fetch(name)``: a public real-robot log, downloaded, verified, cached and converted.

The files come from the original public repositories at the commits pinned in
:mod:`rplik.datasets.remote`, each checked against its SHA-256 before it is kept. They are
cached in ``<data_dir>/<name>/``; a second call finds them there and downloads nothing.

* ``data_dir`` -- the ``data_dir`` argument, else ``$RPLIK_DATA_DIR``, else pooch's per-user
  cache folder for rplik (``~/.cache/rplik`` on Linux).
* the server -- the ``base_url`` argument, else ``$RPLIK_DATA_URL``, else GitHub's raw-file
  server; a mirror lays the files out as ``{base}/{owner}/{repo}/{commit}/{path}``.

Nothing is printed: pooch's own "Downloading data from ..." lines are held back, and each
download is logged at INFO on ``rplik.datasets.download``. Pass ``progress`` (a function of the
file's name and URL) to report each download yourself; ``rplik datasets fetch`` prints one line
per file this way.

The cache folder then holds the downloads (under the names of the catalogue), the tables the
column maps read (``panda_exciting_traj1.csv``, ``kr300_traj_A.csv``, ...) and, under
``rplik/``, the same logs in rplik's schema, which ``rplik identify`` reads with no column map.
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import os
import re
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rplik._atomic import atomic_write, output_set
from rplik.datasets.remote import DEFAULT_BASE_URL, REMOTE_DATASETS, RemoteDataset, RemoteFile
from rplik.exceptions import DataFormatError, DownloadError, ParameterError

__all__ = [
    "DATA_DIR_ENV",
    "DATA_URL_ENV",
    "FetchedDataset",
    "cache_dir",
    "fetch",
    "list_remote_datasets",
]

_log = logging.getLogger(__name__)

#: Environment variable naming the cache folder (default: pooch's cache folder for rplik).
DATA_DIR_ENV = "RPLIK_DATA_DIR"
#: Environment variable naming the server or mirror (default: GitHub's raw-file server).
DATA_URL_ENV = "RPLIK_DATA_URL"
#: Where rplik-schema logs go inside a dataset's cache folder.
SCHEMA_FOLDER = "rplik"


@dataclass(frozen=True)
class FetchedDataset:
    """A fetched dataset: where its files are, where they came from, how to cite them.

    Attributes
    ----------
    name : str
        The dataset's name.
    folder : pathlib.Path
        Its cache folder.
    files : dict of str to pathlib.Path
        Each download (its catalogue name, e.g. ``"original/exciting_traj_time.txt"``), as
        downloaded and verified.
    tables : dict of str to pathlib.Path
        The tables the column map :attr:`column_map` reads (``rplik identify --column-map``):
        made from the downloads for the Panda and the KR300, the downloads themselves for the
        TIAGo.
    logs : dict of str to pathlib.Path
        The logs in rplik's schema (``t_s``, ``q1_rad``, ``tau1_Nm``, ...; SI units), which
        :func:`rplik.datasets.load_encoder_log` and ``rplik identify`` read as they are.
    source : RemoteDataset
        The catalogue entry: repository, pinned commit, file paths and hashes.

    Examples
    --------
    >>> ds = FetchedDataset("daisy_robot_arm", Path("/tmp/rplik-data/daisy_robot_arm"))
    >>> ds.licence.split(" (")[0]
    'MIT'
    """

    name: str
    folder: Path
    files: dict[str, Path] = field(default_factory=dict)
    tables: dict[str, Path] = field(default_factory=dict)
    logs: dict[str, Path] = field(default_factory=dict)
    source: RemoteDataset | None = None

    @property
    def licence(self) -> str:
        """The licence, with what the upstream says about it."""
        src = self._src()
        return f"{src.licence} ({src.licence_note})"

    @property
    def citation(self) -> str:
        """The work to cite when using the data."""
        return self._src().citation

    def _src(self) -> RemoteDataset:
        return self.source if self.source is not None else REMOTE_DATASETS[self.name]

    def load(self, log: str | None = None) -> Any:
        """One of :attr:`logs` as a DataFrame (index ``t_s``).

        Parameters
        ----------
        log : str, optional
            A key of :attr:`logs`; may be left out when there is one log only.

        Raises
        ------
        ParameterError
            If ``log`` is not one of :attr:`logs`, or left out when there are several.
        """
        from rplik.datasets.loader import load_encoder_log

        if log is None and len(self.logs) == 1:
            log = next(iter(self.logs))
        if log not in self.logs:
            raise ParameterError(
                f"The 'log' parameter of FetchedDataset.load must be one of "
                f"{sorted(self.logs)} for {self.name}. Got {log!r} instead."
            )
        return load_encoder_log(self.logs[log])


def list_remote_datasets() -> dict[str, RemoteDataset]:
    """The datasets :func:`fetch` knows, by name (a copy of the catalogue).

    Returns
    -------
    dict of str to RemoteDataset
        Name -> repository, pinned commit, licence, citation and files.

    Examples
    --------
    >>> sorted(list_remote_datasets())[:2]
    ['daisy_robot_arm', 'figaroh_tiago_tx40']
    """
    return dict(REMOTE_DATASETS)


def cache_dir(path: str | Path | None = None) -> Path:
    """The cache folder: ``path``, else ``$RPLIK_DATA_DIR``, else pooch's cache folder for rplik.

    Examples
    --------
    >>> cache_dir("/tmp/rplik-data").as_posix()
    '/tmp/rplik-data'
    """
    if path is not None:
        return Path(path)
    env = os.environ.get(DATA_DIR_ENV)
    if env:
        return Path(env)
    import pooch

    return Path(pooch.os_cache("rplik"))


def _base_url(base_url: str | None) -> str:
    return base_url or os.environ.get(DATA_URL_ENV) or DEFAULT_BASE_URL


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


@contextlib.contextmanager
def _pooch_quiet() -> Iterator[None]:
    """Hold back pooch's INFO lines ("Downloading data from ...") for the block, then restore."""
    import pooch

    logger = pooch.get_logger()
    level = logger.level
    logger.setLevel(logging.WARNING)
    try:
        yield
    finally:
        logger.setLevel(level)


def _download(
    f: RemoteFile, folder: Path, base: str, progress: Callable[[str, str], None] | None
) -> Path:
    """``f`` in ``folder``: kept if present with the right hash, else downloaded and verified."""
    import pooch
    import requests

    target = folder / f.local
    if target.is_file() and _sha256(target) == f.sha256:
        return target  # cached: nothing to report, nothing asked of the server
    url = f.url(base)
    _log.info("Downloading %s from %s", f.local, url)
    if progress is not None:
        progress(f.local, url)
    try:
        with _pooch_quiet():
            pooch.retrieve(
                url,
                known_hash=f"sha256:{f.sha256}",
                fname=target.name,
                path=target.parent,
                progressbar=False,
            )
    except ValueError as exc:  # pooch: the hash differs; the download was deleted
        got = re.search(r"but got ([0-9a-fA-F]{64})", str(exc))
        raise DataFormatError(
            f"{url}: the downloaded {f.local} has SHA-256 "
            f"{got.group(1) if got else '(unknown)'}, expected {f.sha256}. The file was not "
            f"kept in the cache ({target.parent}); the server or mirror holds another file."
        ) from exc
    except (requests.RequestException, OSError) as exc:
        raise DownloadError(f"{url}: could not download {f.local} ({exc}).") from exc
    return target


def _tables(ds: RemoteDataset, folder: Path) -> dict[str, Path]:
    """The column-map tables, made (and checked against their known hashes) where missing."""
    from rplik.datasets.convert import AUTHORS_TABLE_SHA256, authors_tables

    want = AUTHORS_TABLE_SHA256.get(ds.name, {})
    paths = {n: folder / n for n in want}
    if not all(p.is_file() and _sha256(p) == want[n] for n, p in paths.items()):
        for fname, text in authors_tables(ds.name, folder).items():
            got = hashlib.sha256(text.encode("ascii")).hexdigest()
            if got != want[fname]:
                raise DataFormatError(
                    f"{fname} made from the downloads of {ds.name} has SHA-256 {got}, expected "
                    f"{want[fname]}: the conversion differs from the one rplik was checked on."
                )
            atomic_write(paths[fname], text, overwrite=True)
    if ds.name == "figaroh_tiago_tx40":
        return {
            n: folder / "tiago" / n
            for n in ("tiago_position.csv", "tiago_velocity.csv", "tiago_effort.csv")
        }
    return paths


def _logs(ds: RemoteDataset, folder: Path) -> dict[str, Path]:
    """The rplik-schema logs, converted where missing (a log is written whole or not at all)."""
    from rplik.datasets.convert import schema_logs
    from rplik.datasets.writer import save_encoder_log

    names = {
        "franka_panda_gaz2019": ["panda_exciting_traj1.csv"],
        "kuka_kr300_weigand2021": [f"kr300_traj_{r}.csv" for r in "ABC"],
        "figaroh_tiago_tx40": ["tiago.csv", "staubli_tx40.csv"],
    }.get(ds.name, [])
    out = folder / SCHEMA_FOLDER
    paths = {n: out / n for n in names}
    if not all(p.is_file() for p in paths.values()):
        frames = schema_logs(ds.name, folder)
        with output_set(out):
            for n, df in frames.items():
                save_encoder_log(df, paths[n], overwrite=True)
    return paths


def fetch(
    name: str,
    *,
    data_dir: str | Path | None = None,
    base_url: str | None = None,
    progress: Callable[[str, str], None] | None = None,
) -> FetchedDataset:
    """Download (once), verify, cache and convert the public real-robot log ``name``.

    Parameters
    ----------
    name : str
        One of :func:`list_remote_datasets` (``"franka_panda_gaz2019"``,
        ``"kuka_kr300_weigand2021"``, ``"figaroh_tiago_tx40"``, ``"daisy_robot_arm"``).
    data_dir : str or pathlib.Path, optional
        Cache folder (default ``$RPLIK_DATA_DIR``, else pooch's cache folder for rplik); the
        dataset goes to ``<data_dir>/<name>/``.
    base_url : str, optional
        Server or mirror (default ``$RPLIK_DATA_URL``, else ``https://raw.githubusercontent.com``);
        files are read from ``{base_url}/{owner}/{repo}/{commit}/{path}``.
    progress : callable, optional
        ``progress(name, url)``, called before each file is downloaded (not for a file already
        in the cache) with its catalogue name and its URL. Default: nothing is printed (pooch's
        own messages are held back; each download is logged at INFO on
        ``rplik.datasets.download``).

    Returns
    -------
    FetchedDataset
        Paths of the downloads, of the column-map tables and of the rplik-schema logs, with
        the licence and the citation.

    Raises
    ------
    ParameterError
        If ``name`` is unknown (the message lists the known names).
    DataFormatError
        If a download's SHA-256 is not the pinned one (the message names the file and both
        hashes; the file is not kept), or a download does not convert.
    DownloadError
        If a file cannot be downloaded (no network, HTTP error).

    Examples
    --------
    >>> ds = fetch("franka_panda_gaz2019")  # doctest: +SKIP
    >>> df = ds.load()  # doctest: +SKIP
    >>> print(ds.citation)  # doctest: +SKIP
    >>> arm = fetch("daisy_robot_arm", progress=lambda name, url: print("get", name))  # doctest: +SKIP
    get robot_arm.dat
    """
    if name not in REMOTE_DATASETS:
        raise ParameterError(
            f"The 'name' parameter of fetch must be one of {sorted(REMOTE_DATASETS)}. "
            f"Got {name!r} instead."
        )
    ds = REMOTE_DATASETS[name]
    folder = cache_dir(data_dir) / name
    base = _base_url(base_url)
    files = {f.local: _download(f, folder, base, progress) for f in ds.files}
    return FetchedDataset(
        name=name,
        folder=folder,
        files=files,
        tables=_tables(ds, folder),
        logs=_logs(ds, folder),
        source=ds,
    )
