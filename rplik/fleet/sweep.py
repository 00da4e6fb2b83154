"""Seeded parameter studies: method x λ x P0 x PSO bounds x window x seed over logs.

Each grid point is one identification of one log (:func:`rplik.fleet.identify_log`), so the
study runs serially or on Dask workers with the same results (the workers read the log
themselves; only the point's settings travel). PSO bounds apply to ``"rlspso"`` only and
``P0`` to the recursive methods only: the grid does not repeat a batch LS fit for settings
it ignores.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from rplik.exceptions import ParameterError
from rplik.fleet.models import parse_model
from rplik.fleet.one import META_COLUMNS, identify_log
from rplik.fleet.runner import run_tasks

__all__ = ["SWEEP_AXES", "sweep", "sweep_grid"]

#: The settings a sweep varies, in the order of the table's columns.
SWEEP_AXES: tuple[str, ...] = ("method", "lam", "P0", "bounds", "window", "seed")


def _seq(value: Any, name: str) -> list[Any]:
    items = list(value) if isinstance(value, (list, tuple)) else [value]
    if not items:
        raise ParameterError(f"The '{name}' parameter of sweep must not be empty.")
    return items


def sweep_grid(
    methods: Sequence[str],
    lam: Sequence[float],
    P0: Sequence[float],
    bounds: Sequence[tuple[float, float] | None],
    window: Sequence[float | None],
    seed: Sequence[int],
) -> list[dict[str, Any]]:
    """The grid points, without the settings a method ignores repeated.

    Examples
    --------
    >>> pts = sweep_grid(["ls", "rlspso"], [1.0], [1e8], [None, (0.01, 10.0)], [None], [0, 1])
    >>> [(p["method"], p["bounds"], p["seed"]) for p in pts]
    [('ls', None, None), ('rlspso', None, 0), ('rlspso', None, 1), ('rlspso', (0.01, 10.0), 0), ('rlspso', (0.01, 10.0), 1)]
    """
    points: list[dict[str, Any]] = []
    for m in methods:
        rec = m in ("rls", "rlspso", "rls-sqrt")
        axes = (
            lam if rec else [None],
            P0 if m in ("rls", "rls-sqrt") else [None],
            bounds if m == "rlspso" else [None],
            window,
            seed if m == "rlspso" else [None],
        )
        for la, p0, bd, w, sd in itertools.product(*axes):
            pt = {"method": m, "lam": la, "P0": p0, "bounds": bd, "window": w, "seed": sd}
            if pt not in points:
                points.append(pt)
    return points


def _point_task(
    task: tuple[str, dict[str, Any]],
    index: int,
    *,
    model: Any,
    pso: Mapping[str, Any] | None,
    validate: Any,
    options: Mapping[str, Any],
) -> dict[str, Any]:
    path, pt = task
    kw: dict[str, Any] = dict(options)
    for k in ("lam", "P0", "window", "seed"):
        if pt[k] is not None:
            kw[k] = pt[k]
    if pt["method"] == "rlspso":
        kw["pso"] = {**(pso or {}), **({"bounds": tuple(pt["bounds"])} if pt["bounds"] else {})}
    rec = identify_log(path, model=model, method=pt["method"], validate=validate, index=index, **kw)
    bd = pt["bounds"]
    rec.update(
        lam=pt["lam"],
        P0=pt["P0"],
        bounds_low=None if bd is None else float(bd[0]),
        bounds_high=None if bd is None else float(bd[1]),
        window=pt["window"],
        seed=pt["seed"],
    )
    return rec


def sweep(
    logs: str | Path | Iterable[str | Path],
    *,
    methods: str | Sequence[str] = ("ls", "rls", "rlspso"),
    lam: float | Sequence[float] = 1.0,
    P0: float | Sequence[float] = 1e8,
    bounds: tuple[float, float] | Sequence[tuple[float, float]] | None = None,
    window: float | Sequence[float | None] | None = None,
    seed: int | Sequence[int] = 0,
    model: str | Callable[..., Any] = "rpp",
    pso: Mapping[str, Any] | None = None,
    validate: Any = None,
    client: Any = None,
    progress: bool | None = None,
    tidy: bool = True,
    **options: Any,
) -> Any:
    """Run a seeded parameter study over logs, serially or on Dask, with identical results.

    Parameters
    ----------
    logs : str, Path or iterable
        Log files, globs or folders (see :func:`rplik.fleet.resolve_logs`).
    methods : str or sequence, default ("ls", "rls", "rlspso")
        Estimators.
    lam : float or sequence, default 1.0
        Forgetting factors (recursive methods).
    P0 : float or sequence, default 1e8
        Initial covariance ``P0 I`` of RLS.
    bounds : (float, float) or sequence of them, optional
        Search intervals of the swarm for ``diag(P0)`` (``"rlspso"``; None: its default).
    window : float or sequence, optional
        Identify on the first ``window`` seconds of the log (None: all of it).
    seed : int or sequence, default 0
        Seeds of the swarm (``"rlspso"``).
    model : str or callable, default "rpp"
        See :func:`rplik.fleet.parse_model`.
    pso : mapping, optional
        Further :class:`~rplik.filters.PSOTunedRLS` settings (``n_particles``, ``iters``, ...).
    validate : optional
        As in :func:`rplik.fleet.identify_many` (e.g. a hold-out fraction).
    client : distributed.Client, optional
        Run the points on its workers.
    progress : bool, optional
        Progress bar; None shows it on a terminal only.
    tidy : bool, default True
        One row per (point, parameter) with ``parameter, estimate, std``; False: one row per
        point with every parameter as columns.
    **options
        Further identification options (see :func:`rplik.fleet.identify_log`).

    Returns
    -------
    pandas.DataFrame
        ``point, log, file, status, error, method, lam, P0, bounds_low, bounds_high, window,
        seed``, the fit's statistics (condition numbers, relative errors), and the estimates.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from rplik.fleet import simulate_fleet
    >>> folder = pathlib.Path(tempfile.mkdtemp()) / "one"
    >>> _ = simulate_fleet(folder, 1, duration=5.0)
    >>> t = sweep(folder, methods=["ls", "rls"], lam=[1.0, 0.99], window=[None, 3.0],
    ...           progress=False)
    >>> t.drop_duplicates("point")[["method", "lam", "window"]].values.tolist()
    [['ls', nan, nan], ['ls', nan, 3.0], ['rls', 1.0, nan], ['rls', 1.0, 3.0], ['rls', 0.99, nan], ['rls', 0.99, 3.0]]
    """
    import pandas as pd

    from rplik.fleet.inputs import resolve_logs
    from rplik.fleet.many import records_to_frame

    spec = parse_model(model, "sweep")
    spec.check_options({**options, "lam": 1, "seed": 0}, "sweep")
    methods = _seq(methods, "methods")
    bad = [m for m in methods if m not in ("ls", "rls", "rlspso")]
    if bad:
        raise ParameterError(
            f"The 'methods' parameter of sweep must hold 'ls', 'rls' or 'rlspso'. Got {bad}."
        )
    bds = (
        [None]
        if bounds is None
        else (
            [bounds]
            if len(bounds) == 2 and not isinstance(bounds[0], (tuple, list))
            else list(bounds)  # type: ignore[arg-type]
        )
    )
    grid = sweep_grid(
        methods, _seq(lam, "lam"), _seq(P0, "P0"), bds, _seq(window, "window"), _seq(seed, "seed")
    )
    tasks = [(path, pt) for path in resolve_logs(logs) for pt in grid]
    records = run_tasks(
        _point_task,
        tasks,
        client=client,
        progress=progress,
        desc="sweep",
        model=spec.fit if spec.fit is not None else spec.name,
        pso=pso,
        validate=validate,
        options=options,
    )
    wide = records_to_frame(records).rename(columns={"index": "point"})
    axes = ["lam", "P0", "bounds_low", "bounds_high", "window", "seed"]
    head = ["point", "log", "file", "status", "error_type", "error", "model", "method", *axes]
    rest = [c for c in wide.columns if c not in head and c not in META_COLUMNS]
    wide = wide[head + rest]
    if not tidy:
        return wide
    est = [c for c in rest if f"{c}_std" in wide.columns]
    stats = [c for c in rest if c not in est and not c.endswith("_std")]
    rows = []
    for name in est:
        part = wide[head + stats].copy()
        part["parameter"] = name
        part["estimate"] = wide[name]
        part["std"] = wide[f"{name}_std"]
        rows.append(part)
    if not rows:  # every point failed: keep one row per point with its error
        return wide[head + stats]
    out = pd.concat(rows, ignore_index=True)
    return out.sort_values(["point", "parameter"], kind="stable").reset_index(drop=True)
