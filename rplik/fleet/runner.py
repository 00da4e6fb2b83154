"""Run one function over many inputs: serially with a progress bar, or on Dask workers.

The results come back in the order of the inputs whatever order the workers finish in, so a
run is deterministic for any number of workers and any batch size. On Dask the inputs go in
batches (a task identifies several logs one after the other), which shares the per-task cost
of the scheduler among them. Dask is imported only when a client is given.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from typing import Any

from rplik.exceptions import ParameterError

__all__ = [
    "FLEET_EXTRA_HINT",
    "default_batch_size",
    "import_distributed",
    "local_cluster",
    "run_tasks",
]

#: How to get Dask, named in every error that needs it.
FLEET_EXTRA_HINT = "pip install 'rplik[fleet]' (dask[distributed])"


def import_distributed() -> Any:
    """``dask.distributed``, or an ImportError naming the ``fleet`` extra."""
    try:
        import distributed
    except ImportError as exc:
        raise ImportError(
            f"Running on Dask needs dask.distributed, which is not installed: {FLEET_EXTRA_HINT}."
        ) from exc
    return distributed


def local_cluster(n_workers: int, **kwargs: Any) -> Any:
    """A ``LocalCluster`` of ``n_workers`` one-thread worker processes, set up for rplik.

    Two of Dask's defaults cost rplik's identification CPU in every worker, so they are
    changed for the workers started here: ``MALLOC_TRIM_THRESHOLD_`` (Dask sets it to
    return memory to the OS sooner; it also fixes glibc's mmap threshold, so each array of
    a log is mapped and unmapped afresh) is left unset, and the statistical profiler
    (sampling every worker's stack every 10 ms) is off. Measured on 24 logs of 20,000 rows
    on the loaded 2-core machine, the workers' CPU seconds were 1.84x the serial run's with
    Dask's defaults and 1.15x without them (``benchmarks/bench_fleet.py`` reports both
    sides' CPU seconds).

    Parameters
    ----------
    n_workers : int
        Worker processes (>= 1).
    **kwargs
        Passed to :class:`distributed.LocalCluster` (``dashboard_address`` defaults to a
        free port).

    Returns
    -------
    distributed.LocalCluster
        Use it as a context manager, or ``close()`` it.

    Examples
    --------
    >>> import distributed
    >>> with local_cluster(1) as cluster, distributed.Client(cluster) as client:
    ...     env = client.run(lambda: __import__("os").environ.get("MALLOC_TRIM_THRESHOLD_"))
    >>> list(env.values())
    [None]
    """
    import dask

    distributed = import_distributed()
    if isinstance(n_workers, bool) or not isinstance(n_workers, int) or n_workers < 1:
        raise ParameterError(f"The 'n_workers' parameter must be an int >= 1. Got {n_workers!r}.")
    environ = dict(dask.config.get("distributed.nanny.pre-spawn-environ", {}))
    environ["MALLOC_TRIM_THRESHOLD_"] = None
    kwargs.setdefault("dashboard_address", ":0")
    config = {
        "distributed.nanny.pre-spawn-environ": environ,
        "distributed.worker.profile.enabled": False,
    }
    # a plain LocalCluster started earlier in this process leaves Dask's value in os.environ,
    # which the new workers would inherit: hide it while they start
    saved = os.environ.pop("MALLOC_TRIM_THRESHOLD_", None)
    try:
        with dask.config.set(config):
            return distributed.LocalCluster(
                n_workers=n_workers, processes=True, threads_per_worker=1, **kwargs
            )
    finally:
        if saved is not None:
            os.environ["MALLOC_TRIM_THRESHOLD_"] = saved


def _batch(items: list[Any], start: int, *, _func: Callable[..., Any], **kwargs: Any) -> list[Any]:
    """One task: the items of a batch, one after the other (one log in memory at a time)."""
    return [_func(item, index=start + k, **kwargs) for k, item in enumerate(items)]


def default_batch_size(n_items: int, n_threads: int) -> int:
    """Items per task: about 8 tasks per worker thread, so that the per-task cost of Dask
    (a few ms of scheduler and worker time) is shared by several logs while the load stays
    balanced.

    Parameters
    ----------
    n_items : int
        Number of items.
    n_threads : int
        Worker threads of the cluster.

    Returns
    -------
    int
        At least 1.

    Examples
    --------
    >>> default_batch_size(200, 2), default_batch_size(5, 2)
    (13, 1)
    """
    return max(1, -(-n_items // (8 * max(1, n_threads))))


def _bar(total: int, progress: bool | None, desc: str) -> Any:
    from tqdm.auto import tqdm

    # disable=None: a bar on a terminal, silence in files and CI logs
    return tqdm(total=total, desc=desc, disable=None if progress is None else not progress)


def run_tasks(
    func: Callable[..., Any],
    items: Sequence[Any],
    *,
    client: Any = None,
    progress: bool | None = None,
    desc: str = "logs",
    batch_size: int | None = None,
    **kwargs: Any,
) -> list[Any]:
    """``[func(item, index=i, **kwargs) for i, item in enumerate(items)]``, maybe on Dask.

    Parameters
    ----------
    func : callable
        Module-level function (Dask pickles it by reference).
    items : sequence
        One task each (small: paths or parameters, not data).
    client : distributed.Client, optional
        Run the tasks on its workers; None runs them here, one after the other.
    progress : bool, optional
        Show a progress bar; None shows it on a terminal only.
    desc : str
        Label of the progress bar.
    batch_size : int, optional
        Items per Dask task (default :func:`default_batch_size`); the results do not depend on
        it.
    **kwargs
        Passed to every call.

    Returns
    -------
    list
        The results in the order of ``items``.
    """
    bar = _bar(len(items), progress, desc)
    try:
        if client is None:
            out = []
            for i, item in enumerate(items):
                out.append(func(item, index=i, **kwargs))
                bar.update(1)
            return out
        distributed = import_distributed()
        if not isinstance(client, distributed.Client):
            raise ParameterError(
                f"The 'client' parameter must be a distributed.Client or None. Got {client!r}."
            )
        items = list(items)
        if batch_size is None:
            batch_size = default_batch_size(len(items), sum(client.nthreads().values()))
        if isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1:
            raise ParameterError(
                f"The 'batch_size' parameter must be an int >= 1. Got {batch_size!r}."
            )
        starts = list(range(0, len(items), batch_size))
        futures = client.map(
            _batch,
            [items[s : s + batch_size] for s in starts],
            starts,
            pure=False,
            _func=func,
            **kwargs,
        )
        where = {f.key: s for s, f in zip(starts, futures, strict=True)}
        results: list[Any] = [None] * len(items)
        # with_results: results stream back in the background as tasks finish, not one
        # round trip per .result() call
        done = distributed.as_completed(futures, with_results=True)
        del futures  # from here on only `done` holds the futures, and drops each it yields
        for fut, res in done:
            s = where.pop(fut.key)
            results[s : s + len(res)] = res
            fut.release()  # the worker can drop the results: memory stays bounded
            bar.update(len(res))
            del fut
        return results
    finally:
        bar.close()
