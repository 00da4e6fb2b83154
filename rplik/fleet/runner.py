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
    "LOG_RETRIES",
    "WORKER_MEMORY_FLOOR",
    "check_worker_memory",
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


#: How often one log whose task lost its worker is run again, alone, before it becomes a row
#: of its own that says so (a log that crashes the worker it runs on, every time).
LOG_RETRIES = 2

#: The memory a worker needs, bytes: the imports of an identification (numpy, scipy, pandas,
#: numba, pyarrow, rplik) take about 320 MiB before any log is read.
WORKER_MEMORY_FLOOR = 512 * 2**20


def check_worker_memory(client: Any) -> None:
    """Refuse a cluster whose workers' memory limit is below :data:`WORKER_MEMORY_FLOOR`.

    Such workers are killed by their nanny while they import, over and over, and a run on
    them ends with no table; the error says so before any task is sent.

    Raises
    ------
    ParameterError
        Naming the worker and its limit.
    """
    workers = client.scheduler_info().get("workers", {})
    for address, info in workers.items():
        limit = int(info.get("memory_limit") or 0)
        if 0 < limit < WORKER_MEMORY_FLOOR:
            raise ParameterError(
                f"The Dask worker {address} has a memory limit of {limit / 2**20:.0f} MiB; an "
                f"rplik worker needs at least {WORKER_MEMORY_FLOOR / 2**20:.0f} MiB (its imports "
                "alone take about 320 MiB), so it would be killed before it identifies a log. "
                "Give the workers more memory (memory_limit=...)."
            )


def _lost_worker(exc: BaseException, distributed: Any) -> bool:
    """Whether ``exc`` says a task's worker died, not that the task itself raised."""
    lost = [distributed.KilledWorker]
    comm = getattr(distributed, "comm", None)
    if comm is not None and hasattr(comm, "CommClosedError"):
        lost.append(comm.CommClosedError)
    return isinstance(exc, tuple(lost))


def run_tasks(
    func: Callable[..., Any],
    items: Sequence[Any],
    *,
    client: Any = None,
    progress: bool | None = None,
    desc: str = "logs",
    batch_size: int | None = None,
    indices: Sequence[int] | None = None,
    on_lost: Callable[[Any, int, BaseException], Any] | None = None,
    on_done: Callable[[list[tuple[int, Any]]], None] | None = None,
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
    indices : sequence of int, optional
        The ``index`` each item gets (default ``0, 1, ...``): a resumed run keeps the
        positions of its logs in the whole fleet.
    on_lost : callable, optional
        ``on_lost(item, index, exc)``: the result of an item whose task lost its worker
        (:data:`LOG_RETRIES` + 1 times, run alone after its batch failed). None: the error is
        raised.
    on_done : callable, optional
        Called with ``[(index, result), ...]`` as each task finishes (to keep finished results
        on disk while the rest runs).
    **kwargs
        Passed to every call.

    Returns
    -------
    list
        The results in the order of ``items``.
    """
    idx = list(range(len(items))) if indices is None else [int(i) for i in indices]
    bar = _bar(len(items), progress, desc)
    try:
        if client is None:
            out = []
            for i, item in zip(idx, items, strict=True):
                out.append(func(item, index=i, **kwargs))
                bar.update(1)
                if on_done is not None:
                    on_done([(i, out[-1])])
            return out
        distributed = import_distributed()
        if not isinstance(client, distributed.Client):
            raise ParameterError(
                f"The 'client' parameter must be a distributed.Client or None. Got {client!r}."
            )
        check_worker_memory(client)
        items = list(items)
        if batch_size is None:
            batch_size = default_batch_size(len(items), sum(client.nthreads().values()))
        if isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1:
            raise ParameterError(
                f"The 'batch_size' parameter must be an int >= 1. Got {batch_size!r}."
            )
        starts = list(range(0, len(items), batch_size))
        batches = {s: list(range(s, min(s + batch_size, len(items)))) for s in starts}

        def submit(positions: list[int]) -> Any:
            return client.submit(
                _batch_at, [items[p] for p in positions], [idx[p] for p in positions],
                pure=False, _func=func, **kwargs,
            )  # fmt: skip

        where: dict[str, list[int]] = {}
        futures = []
        for s in starts:
            fut = submit(batches[s])
            where[fut.key] = batches[s]
            futures.append(fut)
        results: list[Any] = [None] * len(items)
        attempts: dict[int, int] = {}
        # with_results: results stream back in the background as tasks finish, not one
        # round trip per .result() call; raise_errors=False: a lost worker is handled here
        done = distributed.as_completed(futures, with_results=True, raise_errors=False)
        del futures  # from here on only `done` holds the futures, and drops each it yields
        for fut, res in done:
            positions = where.pop(fut.key)
            if fut.status == "error":  # raise_errors=False hands the error's parts over
                res = fut.exception()
            fut.release()  # the worker can drop the results: memory stays bounded
            if isinstance(res, BaseException):
                if not _lost_worker(res, distributed) or on_lost is None:
                    raise res
                for p in positions:  # again, each alone: find the log that kills its worker
                    attempts[p] = attempts.get(p, 0) + (1 if len(positions) == 1 else 0)
                    if attempts[p] > LOG_RETRIES:
                        results[p] = on_lost(items[p], idx[p], res)
                        bar.update(1)
                        if on_done is not None:
                            on_done([(idx[p], results[p])])
                        continue
                    retry = submit([p])
                    where[retry.key] = [p]
                    done.add(retry)
                del fut
                continue
            for p, r in zip(positions, res, strict=True):
                results[p] = r
            bar.update(len(res))
            if on_done is not None:
                on_done([(idx[p], results[p]) for p in positions])
            del fut
        return results
    finally:
        bar.close()


def _batch_at(
    items: list[Any], indices: list[int], *, _func: Callable[..., Any], **kwargs: Any
) -> list[Any]:
    """One task: ``_func`` on each item of a batch with its own index, one after the other."""
    return [_func(item, index=i, **kwargs) for item, i in zip(items, indices, strict=True)]
