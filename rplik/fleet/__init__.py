"""Fleets: identify many logs, sweep settings, run large swarms -- serially or on Dask.

* :func:`local_cluster` -- a ``LocalCluster`` of one-thread worker processes set up for rplik.
* :func:`identify_many` -- one table for a list, glob or folder of logs (one row per log,
  failures as rows with their error), serially with a progress bar or on a
  ``dask.distributed.Client``; :func:`identify_log` is its unit of work.
* :func:`fleet_summary`, :func:`fleet_outliers` -- the fleet's distribution of each parameter
  and the robots that stand out (median/MAD robust z-scores).
* :func:`simulate_fleet` -- N simulated robots with seeded spreads and faults, as logs.
* :func:`sweep` -- seeded parameter studies (method x λ x P0 bounds x window x seed).
* :func:`tune_pso_dask` -- PSO-tuned RLS with the swarm's cost evaluations on Dask workers.

Dask is optional (``pip install 'rplik[fleet]'``): it is imported only when a client is used.
"""

from __future__ import annotations

from rplik.fleet.generate import FAULTS, simulate_fleet
from rplik.fleet.inputs import resolve_logs
from rplik.fleet.many import identify_many, write_table
from rplik.fleet.models import MODELS, ModelSpec, parse_model
from rplik.fleet.one import identify_log
from rplik.fleet.outliers import fleet_outliers, fleet_summary, robust_z
from rplik.fleet.runner import local_cluster
from rplik.fleet.swarm import tune_pso_dask
from rplik.fleet.sweep import sweep

__all__ = [
    "FAULTS",
    "MODELS",
    "ModelSpec",
    "fleet_outliers",
    "fleet_summary",
    "identify_log",
    "identify_many",
    "local_cluster",
    "parse_model",
    "resolve_logs",
    "robust_z",
    "simulate_fleet",
    "sweep",
    "tune_pso_dask",
    "write_table",
]
