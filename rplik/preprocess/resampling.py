"""Resampling of irregularly sampled logs onto a uniform time grid."""

from __future__ import annotations

import logging

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from rplik._validation import check_positive
from rplik.datasets.schema import TIME_COLUMN, SchemaProblem, parse_column
from rplik.exceptions import ParameterError

__all__ = ["resample", "uniform_step"]

logger = logging.getLogger(__name__)

#: Relative spread of the time step, (max - min) / median, still called uniform.
#: Largest relative deviation of one time step from the mean step that still counts as
#: uniform sampling. Recorders that print rounded stamps jitter well below it (the KUKA KR300
#: logs by 6e-4 of their 4 ms step); a filter designed for the mean step then errs by less
#: than 0.1 % in frequency.
UNIFORM_TOLERANCE = 1e-3


def uniform_step(t: NDArray[np.float64], owner: str = "uniform_step") -> float:
    """The sampling interval of a uniformly sampled time vector.

    Parameters
    ----------
    t : numpy.ndarray, shape (n,)
        Strictly increasing time stamps [s], n >= 2.
    owner : str, optional
        Function named in the error message.

    Returns
    -------
    float
        ``(t[-1] - t[0]) / (n - 1)`` [s].

    Raises
    ------
    ParameterError
        If the steps vary by more than :data:`UNIFORM_TOLERANCE` relative (resample first).

    Examples
    --------
    >>> uniform_step(np.array([0.0, 0.5, 1.0]))
    0.5
    """
    t = np.asarray(t, dtype=np.float64)
    if t.size < 2:
        raise ParameterError(f"{owner} needs at least 2 samples, got {t.size}.")
    dt = np.diff(t)
    mean = float((t[-1] - t[0]) / (t.size - 1))
    if not mean > 0 or np.max(np.abs(dt - mean)) > UNIFORM_TOLERANCE * mean:
        raise ParameterError(
            f"{owner} needs uniformly sampled data; the time step varies from {dt.min():.6g} s "
            f"to {dt.max():.6g} s. Resample first with rplik.preprocess.resample."
        )
    return float((t[-1] - t[0]) / (t.size - 1))


def resample(df: pd.DataFrame, dt_s: float | None = None, *, method: str = "cubic") -> pd.DataFrame:
    """Interpolate a log onto the uniform grid ``t0, t0 + dt, ...`` (never past the last sample).

    Parameters
    ----------
    df : pandas.DataFrame
        A log indexed by strictly increasing time ``t_s`` [s] (e.g. from
        :func:`~rplik.datasets.load_encoder_log`).
    dt_s : float, optional
        Grid step [s]; default the median step of ``df``.
    method : {"cubic", "linear"}, optional
        Not-a-knot cubic spline (scipy ``make_interp_spline``, k=3), or linear.

    Returns
    -------
    pandas.DataFrame
        Same columns (float64) on the new grid. Raw ``enc{j}_counts`` columns are not
        interpolated (counts are integers); they are left out, which
        ``attrs["rplik"]["resampled"]`` records together with the grid and the method.

    Raises
    ------
    ParameterError
        If ``df`` has fewer than 2 rows (4 for cubic), a time index that does not increase
        strictly, a bad ``dt_s`` or ``method``.

    Examples
    --------
    >>> t = np.array([0.0, 0.011, 0.019, 0.030, 0.041])
    >>> df = pd.DataFrame({"q1_rad": 2.0 * t}, index=pd.Index(t, name="t_s"))
    >>> out = resample(df, 0.01, method="linear")
    >>> out.index.tolist(), bool(np.allclose(out["q1_rad"], 2.0 * out.index))
    ([0.0, 0.01, 0.02, 0.03, 0.04], True)
    """
    if method not in ("cubic", "linear"):
        raise ParameterError(
            f"The 'method' parameter of resample must be 'cubic' or 'linear'. Got {method!r} instead."
        )
    t = np.asarray(df.index, dtype=np.float64)
    need = 4 if method == "cubic" else 2
    if t.size < need:
        raise ParameterError(f"resample with method={method!r} needs at least {need} rows.")
    if not np.all(np.diff(t) > 0):
        raise ParameterError("resample needs a strictly increasing time index.")
    step = (
        float(np.median(np.diff(t))) if dt_s is None else check_positive(dt_s, "dt_s", "resample")
    )
    n = int(np.floor((t[-1] - t[0]) / step * (1 + 1e-12))) + 1
    grid = t[0] + np.arange(n) * step
    grid[-1] = min(grid[-1], t[-1])
    keep, dropped = [], []
    for c in df.columns:
        try:
            counts = parse_column(str(c)).unit == "counts"
        except SchemaProblem:
            counts = False
        (dropped if counts else keep).append(c)
    values = df[keep].to_numpy(dtype=np.float64)
    if method == "cubic":
        from scipy.interpolate import make_interp_spline  # ~0.3 s to import: only when used

        out = make_interp_spline(t, values, k=3, axis=0)(grid)
    else:
        out = np.column_stack([np.interp(grid, t, values[:, j]) for j in range(values.shape[1])])
    res = pd.DataFrame(
        out.reshape(n, len(keep)), index=pd.Index(grid, name=TIME_COLUMN), columns=keep
    )
    attrs = {k: v for k, v in df.attrs.items()}
    record = dict(attrs.get("rplik") or {})
    record["resampled"] = {"dt_s": step, "method": method, "n_in": int(t.size), "dropped": dropped}
    attrs["rplik"] = record
    res.attrs = attrs
    if dropped:
        logger.info("resample: left out the raw count columns %s", dropped)
    return res
