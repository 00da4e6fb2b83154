"""Encoder-log datasets: the CSV schema, loaders and writers, column maps, shipped logs.

Column names carry their unit (``t_s``, ``q1_rad``, ``q2_m``, ``tau1_Nm``, ``f2_N``,
``enc1_counts``, ...; see :mod:`rplik.datasets.schema`); metadata sits in a ``#`` YAML header
block or a ``<stem>.meta.yaml`` / ``.meta.json`` sidecar (:mod:`rplik.datasets.metadata`).

* :func:`load_encoder_log` / :func:`save_encoder_log` -- exact round trip, every problem of a
  malformed file listed in one :class:`~rplik.exceptions.DataFormatError`; atomic writes that
  never overwrite unless asked; :class:`ReadLimits` caps what the loader accepts;
* :class:`ColumnMap` -- read foreign logs (other names, other units) without editing them;
* :func:`list_datasets` / :func:`load_dataset` -- the logs shipped with rplik, checksum-verified;
* :func:`read_daisy` -- the whitespace tables of the DaISy identification benchmark;
* :func:`fetch` / :func:`list_remote_datasets` -- the public real-robot logs the docs use
  (Panda, KUKA KR300, TIAGo, Staubli TX40, UR10, DaISy), downloaded from the original
  repositories at pinned commits, checked against their SHA-256, cached and converted.
"""

from __future__ import annotations

from rplik.datasets._csvread import ReadLimits
from rplik.datasets.columnmap import ColumnMap
from rplik.datasets.daisy import read_daisy
from rplik.datasets.download import FetchedDataset, fetch, list_remote_datasets
from rplik.datasets.loader import load_encoder_log
from rplik.datasets.registry import dataset_path, list_datasets, load_dataset
from rplik.datasets.schema import TIME_COLUMN, ColumnSpec, column_name, parse_column
from rplik.datasets.units import EncoderResolution
from rplik.datasets.writer import save_encoder_log

__all__ = [
    "TIME_COLUMN",
    "ColumnMap",
    "ColumnSpec",
    "EncoderResolution",
    "FetchedDataset",
    "ReadLimits",
    "column_name",
    "dataset_path",
    "fetch",
    "list_datasets",
    "list_remote_datasets",
    "load_dataset",
    "load_encoder_log",
    "parse_column",
    "read_daisy",
    "save_encoder_log",
]
