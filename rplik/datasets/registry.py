"""The logs shipped with rplik: ``list_datasets()`` and ``load_dataset(name)``.

Shipped logs live in the repository's top-level ``datasets/`` folder, one folder per dataset::

    datasets/<name>/<name>.csv          the log (schema of rplik.datasets.schema)
    datasets/<name>/<name>.meta.yaml    optional sidecar metadata
    datasets/<name>/README.md           how it was made and the command that regenerates it
    datasets/<name>/SHA256SUMS          ``sha256sum`` lines of the CSV and sidecar

In an installed wheel the same folder is the package data of ``rplik._shipped`` (setuptools maps
``datasets/`` there); from a source checkout the loader falls back to ``<checkout>/datasets``.
``load_dataset`` verifies every checksum before reading.

Examples
--------
>>> "sine_sweep_example" in list_datasets()
True
>>> df = load_dataset("sine_sweep_example")
>>> df.index.name
't_s'
"""

from __future__ import annotations

import hashlib
import importlib.resources
import sys
from pathlib import Path

import pandas as pd

from rplik.datasets.loader import load_encoder_log
from rplik.exceptions import DataFormatError, ParameterError

# importlib.resources.abc is new in Python 3.11; 3.10 has the same class in importlib.abc (which
# 3.12 deprecates and 3.14 removes), so each version takes it from where it is not deprecated.
if sys.version_info >= (3, 11):
    from importlib.resources.abc import Traversable
else:  # pragma: no cover - exercised by .ci/run on Python 3.10
    from importlib.abc import Traversable

__all__ = ["CHECKSUM_FILE", "dataset_path", "datasets_root", "list_datasets", "load_dataset"]

CHECKSUM_FILE = "SHA256SUMS"
_CHECKOUT_ROOT = Path(__file__).resolve().parents[2] / "datasets"


def datasets_root() -> Traversable:
    """Folder holding the shipped datasets: the installed package data, else the checkout's."""
    try:
        root = importlib.resources.files("rplik._shipped")
    except ModuleNotFoundError:
        root = None
    if root is not None and root.is_dir():
        return root
    return _CHECKOUT_ROOT


def _is_dataset(folder: Traversable) -> bool:
    return (
        folder.is_dir()
        and folder.joinpath(f"{folder.name}.csv").is_file()
        and folder.joinpath(CHECKSUM_FILE).is_file()
    )


def list_datasets() -> list[str]:
    """Names of the shipped datasets, sorted.

    Returns
    -------
    list of str

    Examples
    --------
    >>> isinstance(list_datasets(), list)
    True
    """
    root = datasets_root()
    if not root.is_dir():
        return []
    return sorted(f.name for f in root.iterdir() if _is_dataset(f))


def _folder(name: str) -> Traversable:
    names = list_datasets()
    if name not in names:
        raise ParameterError(
            f"The 'name' parameter of load_dataset must be one of {names}. Got {name!r} instead."
        )
    return datasets_root().joinpath(name)


def dataset_path(name: str) -> Traversable:
    """Folder of a shipped dataset (a ``Path`` unless rplik is installed zipped).

    Parameters
    ----------
    name : str
        A name from :func:`list_datasets`.

    Returns
    -------
    importlib.resources.abc.Traversable
        The folder holding the dataset's CSV, sidecar, ``README.md`` and ``SHA256SUMS``.

    Examples
    --------
    >>> dataset_path("sine_sweep_example").joinpath("README.md").is_file()
    True
    """
    return _folder(name)


def read_checksums(text: str, where: str) -> dict[str, str]:
    """Parse ``sha256sum`` output: ``<64 hex>  <file name>`` per line."""
    sums: dict[str, str] = {}
    for i, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        parts = line.split(maxsplit=1)
        digest = parts[0].lower()
        if len(parts) != 2 or len(digest) != 64 or any(c not in "0123456789abcdef" for c in digest):
            raise DataFormatError(f"{where}, line {i}: expected '<sha256>  <file>', got {line!r}")
        sums[parts[1].strip().lstrip("*")] = digest
    return sums


def verify_checksums(folder: Traversable) -> None:
    """Check every file listed in ``SHA256SUMS``, and that no data file is unlisted.

    Raises
    ------
    DataFormatError
        Naming each file whose digest differs, is missing, or is not listed.
    """
    where = f"dataset '{folder.name}'"
    sums = read_checksums(folder.joinpath(CHECKSUM_FILE).read_text(encoding="utf-8"), where)
    problems = []
    for fname, expected in sums.items():
        f = folder.joinpath(fname)
        if not f.is_file():
            problems.append(f"{fname}: listed in {CHECKSUM_FILE} but missing")
            continue
        got = hashlib.sha256(f.read_bytes()).hexdigest()
        if got != expected:
            problems.append(f"{fname}: SHA-256 is {got}, {CHECKSUM_FILE} says {expected}")
    for f in folder.iterdir():
        if f.name.endswith((".csv", ".yaml", ".yml", ".json")) and f.name not in sums:
            problems.append(f"{f.name}: data file not listed in {CHECKSUM_FILE}")
    if problems:
        raise DataFormatError(
            f"{where}: checksum verification failed (the files were modified or damaged; "
            "regenerate them with the command in its README.md)",
            problems,
        )


def load_dataset(name: str, *, verify: bool = True) -> pd.DataFrame:
    """Load a shipped dataset after verifying its checksums.

    Parameters
    ----------
    name : str
        One of :func:`list_datasets`.
    verify : bool, optional
        Check the SHA-256 digests first (default). Only skip this to inspect a damaged copy.

    Returns
    -------
    pandas.DataFrame
        As returned by :func:`~rplik.datasets.load_encoder_log`; ``attrs["rplik"]["dataset"]``
        holds the name.

    Raises
    ------
    ParameterError
        If no dataset has that name.
    DataFormatError
        If a checksum does not match (or the file is malformed).

    Examples
    --------
    >>> load_dataset("sine_sweep_example").shape[0] > 0
    True
    """
    folder = _folder(name)
    if verify:
        verify_checksums(folder)
    if not isinstance(folder, Path):  # e.g. rplik imported from a zip file
        raise DataFormatError(
            f"dataset '{name}' is not a folder on disk ({folder!r}); install rplik unpacked "
            "(pip does) to use the shipped datasets"
        )
    df = load_encoder_log(folder / f"{name}.csv")
    df.attrs["rplik"]["dataset"] = name
    return df
