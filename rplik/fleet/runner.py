"""Run one function over many inputs: serially with a progress bar, or on Dask workers.

The results come back in the order of the inputs whatever order the workers finish in, so a
run is deterministic for any number of workers. Dask is imported only when a client is given.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from rplik.exceptions import ParameterError

__all__ = ["FLEET_EXTRA_HINT", "import_distributed", "run_tasks"]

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


def _indexed(item: Any, index: int, *, _func: Callable[..., Any], **kwargs: Any) -> Any:
    return _func(item, index=index, **kwargs)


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
        futures = client.map(
            _indexed, list(items), list(range(len(items))), pure=False, _func=func, **kwargs
        )
        where = {f.key: i for i, f in enumerate(futures)}
        results: list[Any] = [None] * len(items)
        # with_results: results stream back in the background as tasks finish, not one
        # round trip per .result() call
        for fut, res in distributed.as_completed(futures, with_results=True):
            results[where[fut.key]] = res
            fut.release()  # the worker can drop the result: memory stays bounded
            bar.update(1)
        del futures
        return results
    finally:
        bar.close()
