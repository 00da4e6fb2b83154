"""The fleet's distribution of each parameter, and robots that stand out (robust z-scores).

The robust z-score of robot ``i`` for a parameter is Iglewicz and Hoaglin's modified z-score
``z_i = 0.6745 (x_i - median) / MAD`` with ``MAD = median |x - median|`` (0.6745 makes it
the usual z-score for normal data); ``|z| > 3.5`` flags an outlier. Median and MAD ignore up
to half the fleet being faulty, where the mean and standard deviation are dragged by the
faults they should find. A flag also needs the deviation from the median to be significant
against the log's own standard deviation (``|x_i - median| > min_sigma * std_i``, from the
``<name>_std`` column): a parameter the logs barely excite (spread = estimation noise) then
raises no flags. When ``MAD == 0`` (more than half the robots share one value) the
mean absolute deviation times 1.2533 stands in; when that is 0 too, z is 0.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik.exceptions import ParameterError
from rplik.fleet.one import META_COLUMNS

__all__ = ["fleet_outliers", "fleet_summary", "parameter_columns", "robust_z"]

#: Iglewicz and Hoaglin's cut-off on the modified z-score.
DEFAULT_THRESHOLD = 3.5


def robust_z(x: ArrayLike) -> NDArray[np.float64]:
    """Modified z-scores of ``x`` (NaN stays NaN, ignored in the median and MAD).

    Parameters
    ----------
    x : array_like
        Values of one parameter across the fleet (any unit).

    Returns
    -------
    numpy.ndarray
        ``0.6745 (x - median) / MAD`` (dimensionless), same shape as ``x``.

    Examples
    --------
    >>> robust_z([1.0, 1.1, 0.9, 1.0, 5.0]).round(2).tolist()
    [0.0, 0.67, -0.67, 0.0, 26.98]
    """
    x = np.asarray(x, dtype=float)
    ok = np.isfinite(x)
    z = np.full(x.shape, np.nan)
    if not ok.any():
        return z
    med = float(np.median(x[ok]))
    dev = np.abs(x[ok] - med)
    mad = float(np.median(dev))
    if mad > 0:
        z[ok] = 0.6745 * (x[ok] - med) / mad
    else:
        meanad = float(np.mean(dev))
        z[ok] = (x[ok] - med) / (1.2533 * meanad) if meanad > 0 else 0.0
    return z


def parameter_columns(table: Any) -> list[str]:
    """The estimate columns of a fleet table (no ``_std``, statistics or errors)."""
    skip = set(META_COLUMNS) | {"condition_number", "condition_number_scaled", "sigma2", "n_rows"}
    return [
        c
        for c in table.columns
        if c not in skip
        and not c.endswith("_std")
        and not c.startswith(("rel_error_", "val_rel_error_"))
        and np.issubdtype(table[c].dtype, np.number)
    ]


def _ok(table: Any) -> Any:
    return table[table["status"] == "ok"] if "status" in table.columns else table


def fleet_outliers(
    table: Any,
    columns: Sequence[str] | None = None,
    *,
    threshold: float = DEFAULT_THRESHOLD,
    min_sigma: float = 3.0,
) -> Any:
    """Robots whose parameters stand out from the fleet, with their log.

    Parameters
    ----------
    table : pandas.DataFrame
        From :func:`rplik.fleet.identify_many` (rows with ``status == "error"`` are left out).
    columns : sequence of str, optional
        Parameters to check; default all estimates (:func:`parameter_columns`).
    threshold : float, default 3.5
        Flag ``|z| > threshold``.
    min_sigma : float, default 3
        ... and ``|value - median| > min_sigma * std`` where the table has ``<name>_std``
        (0 turns this off).

    Returns
    -------
    pandas.DataFrame
        One row per (log, parameter) flagged: ``index, log, file, parameter, value, median,
        mad, z, sigma`` (``sigma``: the deviation in the log's standard deviations), sorted by
        log then ``|z|`` descending.

    Examples
    --------
    >>> import pandas as pd
    >>> table = pd.DataFrame({"index": range(5), "file": [f"r{i}.csv" for i in range(5)],
    ...                       "status": "ok", "FV1": [1.0, 1.02, 0.98, 1.01, 3.0],
    ...                       "FV1_std": 0.01})
    >>> fleet_outliers(table)[["file", "parameter", "value"]].values.tolist()
    [['r4.csv', 'FV1', 3.0]]
    """
    import pandas as pd

    if not threshold > 0:
        raise ParameterError(
            f"The 'threshold' parameter of fleet_outliers must be > 0. Got {threshold!r}."
        )
    ok = _ok(table)
    cols = parameter_columns(table) if columns is None else list(columns)
    missing = [c for c in cols if c not in table.columns]
    if missing:
        raise ParameterError(f"fleet_outliers: no column(s) {missing} in the table.")
    rows = []
    for c in cols:
        x = ok[c].to_numpy(dtype=float)
        z = robust_z(x)
        med = float(np.nanmedian(x)) if np.isfinite(x).any() else np.nan
        mad = float(np.nanmedian(np.abs(x - med))) if np.isfinite(x).any() else np.nan
        std = ok[f"{c}_std"].to_numpy(dtype=float) if f"{c}_std" in ok else np.full(x.shape, np.nan)
        with np.errstate(divide="ignore", invalid="ignore"):
            sig = np.abs(x - med) / std
        flag = (np.abs(z) > threshold) & ~(sig <= min_sigma)  # NaN std: the z-score decides
        for i in np.flatnonzero(flag):
            r = ok.iloc[int(i)]
            rows.append(
                {
                    "index": int(r.get("index", i)),
                    "log": r.get("log", ""),
                    "file": r.get("file", ""),
                    "parameter": c,
                    "value": float(x[i]),
                    "median": med,
                    "mad": mad,
                    "z": float(z[i]),
                    "sigma": float(sig[i]),
                }
            )
    cols_out = ["index", "log", "file", "parameter", "value", "median", "mad", "z", "sigma"]
    out = pd.DataFrame(rows, columns=cols_out)
    if len(out):
        out = out.assign(_a=-out["z"].abs()).sort_values(["index", "_a"], kind="stable")
        out = out.drop(columns="_a").reset_index(drop=True)
    return out


def fleet_summary(
    table: Any, *, threshold: float = DEFAULT_THRESHOLD, min_sigma: float = 3.0
) -> Any:
    """Distribution of each parameter across the fleet.

    Parameters
    ----------
    table : pandas.DataFrame
        From :func:`rplik.fleet.identify_many` (failed rows are left out).
    threshold, min_sigma : float
        Outlier criteria, as in :func:`fleet_outliers`.

    Returns
    -------
    pandas.DataFrame
        Index ``parameter``; columns ``n, median, mad, mean, std, min, q05, q25, q75, q95,
        max, n_outliers`` (``n``: logs identified; ``n_outliers``: as flagged by
        :func:`fleet_outliers` with the same ``threshold`` and ``min_sigma``).

    Examples
    --------
    >>> import pandas as pd
    >>> table = pd.DataFrame({"index": range(5), "status": "ok",
    ...                       "M3": [23.5, 23.6, 23.4, 23.5, 28.5], "M3_std": 0.03})
    >>> s = fleet_summary(table)
    >>> int(s.loc["M3", "n"]), float(s.loc["M3", "median"]), int(s.loc["M3", "n_outliers"])
    (5, 23.5, 1)
    """
    import pandas as pd

    flagged = fleet_outliers(table, threshold=threshold, min_sigma=min_sigma)
    counts = flagged["parameter"].value_counts()

    ok = _ok(table)
    rows = {}
    for c in parameter_columns(table):
        x = ok[c].to_numpy(dtype=float)
        x = x[np.isfinite(x)]
        if x.size == 0:
            continue
        q = np.quantile(x, [0.05, 0.25, 0.75, 0.95])
        med = float(np.median(x))
        rows[c] = {
            "n": int(x.size),
            "median": med,
            "mad": float(np.median(np.abs(x - med))),
            "mean": float(np.mean(x)),
            "std": float(np.std(x, ddof=1)) if x.size > 1 else np.nan,
            "min": float(x.min()),
            "q05": float(q[0]),
            "q25": float(q[1]),
            "q75": float(q[2]),
            "q95": float(q[3]),
            "max": float(x.max()),
            "n_outliers": int(counts.get(c, 0)),
        }
    out = pd.DataFrame.from_dict(rows, orient="index")
    out.index.name = "parameter"
    return out
