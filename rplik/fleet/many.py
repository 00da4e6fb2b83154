"""``identify_many``: one table for a fleet of logs, serially or on Dask."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from rplik._atomic import atomic_write, check_output_file
from rplik.exceptions import ParameterError
from rplik.fleet.checkpoint import Checkpoint
from rplik.fleet.models import parse_model
from rplik.fleet.one import META_COLUMNS, Validate, check_validate, identify_log
from rplik.fleet.runner import LOG_RETRIES, run_tasks

__all__ = ["identify_many", "records_to_frame", "write_table"]


def records_to_frame(records: list[dict[str, Any]]) -> Any:
    """One DataFrame from per-log records: meta columns first, then the rest as first seen."""
    import pandas as pd

    cols = list(META_COLUMNS)
    for rec in records:
        cols.extend(k for k in rec if k not in cols)
    frame = pd.DataFrame.from_records(records, columns=cols)
    return frame.sort_values("index", kind="stable").reset_index(drop=True)


def _check_table_path(path: str | Path, overwrite: bool) -> Path:
    """``path`` as a table file that may be written: a known suffix, no clobber."""
    path = Path(path)
    if path.suffix not in (".parquet", ".csv"):
        raise ParameterError(
            f"The 'out' parameter must end in .parquet or .csv. Got {str(path)!r} instead."
        )
    if path.parent.is_dir():  # a folder still to be created holds nothing to clobber
        check_output_file(path, overwrite=overwrite)
    return path


def write_table(table: Any, path: str | Path, *, overwrite: bool = False) -> Path:
    """Write a fleet table as Parquet (``.parquet``) or CSV (``.csv``).

    Parameters
    ----------
    table : pandas.DataFrame
        From :func:`identify_many` or :func:`rplik.fleet.sweep`.
    path : str or Path
        Destination; the suffix picks the format.
    overwrite : bool, default False
        Replace an existing file (refused otherwise).

    Returns
    -------
    Path

    Examples
    --------
    >>> import tempfile, pathlib, pandas as pd
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "fleet.parquet"
    >>> write_table(pd.DataFrame({"file": ["a.csv"], "M3": [23.5]}), path).name
    'fleet.parquet'
    >>> write_table(pd.DataFrame({"file": ["b.csv"]}), path)
    Traceback (most recent call last):
    ...
    rplik.exceptions.OutputExistsError: ...fleet.parquet: the output file exists; ...
    """
    path = _check_table_path(path, overwrite)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".parquet":
        return atomic_write(path, lambda fh: table.to_parquet(fh, index=False), overwrite=overwrite)
    return atomic_write(path, table.to_csv(index=False), overwrite=overwrite)


def identify_many(
    logs: str | Path | Iterable[str | Path],
    *,
    model: str | Callable[..., Any] = "rpp",
    method: str = "ls",
    client: Any = None,
    validate: Validate = None,
    progress: bool | None = None,
    out: str | Path | None = None,
    overwrite: bool = False,
    column_map: Any = None,
    batch_size: int | None = None,
    checkpoint: str | Path | None = None,
    resume: bool = False,
    **options: Any,
) -> Any:
    """Identify every log of a fleet: one row per log, failures included.

    Parameters
    ----------
    logs : str, Path or iterable
        Log files, glob patterns or folders (see :func:`rplik.fleet.resolve_logs`).
    model : str or callable, default "rpp"
        ``"rpp"``, ``"revolute-axis"``, ``"prismatic-axis"`` or a callable
        (see :func:`rplik.fleet.parse_model`).
    method : {"ls", "rls", "rlspso", "rls-sqrt"}, default "ls"
        Estimator.
    client : distributed.Client, optional
        Run on its Dask workers (each reads and identifies one log at a time: only paths
        travel, so memory stays bounded by the largest log). None: serially, here.
    validate : float, mapping or callable, optional
        Hold-out fraction in (0, 1), or the validation log of each log (see
        :func:`rplik.fleet.identify_log`).
    progress : bool, optional
        Progress bar; None shows it on a terminal only.
    out : str or Path, optional
        Also write the table (``.parquet`` or ``.csv``).
    overwrite : bool, default False
        Replace an existing ``out``.
    column_map : optional
        Passed to :func:`rplik.datasets.load_encoder_log`.
    batch_size : int, optional
        Logs per Dask task, identified one after the other (default: about 8 tasks per worker
        thread, :func:`rplik.fleet.runner.default_batch_size`); the table does not depend on it.
    checkpoint : str or Path, optional
        Keep every finished row in this file while the run goes on
        (:class:`rplik.fleet.checkpoint.Checkpoint`); removed when the run ends. An existing
        one is refused unless ``resume`` (continue it) or ``overwrite`` (start over).
    resume : bool, default False
        Continue the run whose rows ``checkpoint`` holds: only the other logs are identified,
        and the table is the one an uninterrupted run gives.
    **options
        Identification options (see :func:`rplik.fleet.identify_log`).

    Returns
    -------
    pandas.DataFrame
        One row per log in input order: ``index, log, file, status, error_type, error,
        warnings, model, method``, the estimates and their ``_std``, condition numbers,
        ``sigma2``, ``n_rows``, relative effort errors (and validation errors). A log that
        failed has ``status == "error"``, its error and NaN numbers; so has a log whose task
        killed the worker it ran on, after :data:`rplik.fleet.runner.LOG_RETRIES` runs alone
        (``error_type == "KilledWorker"``), while the other logs finish. The same inputs give
        the same table serially and on any number of workers.

    Examples
    --------
    >>> table = identify_many(["missing-1.csv", "missing-2.csv"], progress=False)
    >>> table[["file", "status"]].values.tolist()
    [['missing-1.csv', 'error'], ['missing-2.csv', 'error']]
    """
    from rplik.fleet.inputs import resolve_logs

    spec = parse_model(model)
    spec.check_options(options, "identify_many")
    validate = check_validate(validate, "identify_many")
    if out is not None:  # refused before any work
        _check_table_path(out, overwrite)
    paths = resolve_logs(logs)
    kept = None
    if checkpoint is not None:
        kept = Checkpoint(checkpoint, [str(p) for p in paths], resume=resume, overwrite=overwrite)
    todo = kept.remaining() if kept is not None else list(range(len(paths)))
    name = spec.fit if spec.fit is not None else spec.name

    def lost(path: Any, index: int, exc: BaseException) -> dict[str, Any]:
        return {
            "index": index, "log": str(path), "file": Path(path).name, "status": "error",
            "error_type": type(exc).__name__, "warnings": "", "model": spec.name,
            "method": method,
            "error": f"the task identifying this log lost its worker {LOG_RETRIES + 1} times, "
                     f"the last time alone (a crash in a native library, or the worker's memory "
                     f"limit?): {exc}",
        }  # fmt: skip

    records = run_tasks(
        identify_log,
        [paths[i] for i in todo],
        client=client,
        progress=progress,
        desc="identify",
        batch_size=batch_size,
        indices=todo,
        on_lost=lost,
        on_done=None if kept is None else kept.add,
        model=name,
        method=method,
        validate=validate,
        column_map=column_map,
        **options,
    )
    if kept is not None:
        kept.flush()
        records = kept.records()  # this run's and a resumed run's, in index order
    table = records_to_frame(records)
    if out is not None:
        write_table(table, out, overwrite=overwrite)
    if kept is not None:
        kept.remove()
    return table
