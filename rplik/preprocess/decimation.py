"""Parallel decimation: the same zero-phase anti-alias filter on every column, then down-sampling.

In IDIM-LS the torques and the columns of the regressor are filtered by the same low-pass and
kept every ``factor``-th sample, so that ``tau = Y pi`` still holds row by row after filtering
(the filter is linear). :func:`decimate_array` wraps ``scipy.signal.decimate`` with
``zero_phase=True``; sample ``i`` of the result is at time ``t[i * factor]``.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array
from rplik.datasets.schema import TIME_COLUMN
from rplik.exceptions import ParameterError

__all__ = ["decimate", "decimate_array"]


def _check_factor(factor: int, owner: str) -> int:
    if isinstance(factor, bool) or int(factor) != factor or factor < 1:
        raise ParameterError(
            f"The 'factor' parameter of {owner} must be a positive integer. Got {factor!r} instead."
        )
    return int(factor)


def decimate_array(x: ArrayLike, factor: int, ftype: str = "iir") -> NDArray[np.float64]:
    """Zero-phase low-pass and keep every ``factor``-th sample along axis 0.

    Parameters
    ----------
    x : array_like, shape (n, ...)
        Uniformly sampled data, time first.
    factor : int
        Down-sampling factor (1 returns a copy).
    ftype : {"iir", "fir"}, optional
        scipy's order-8 Chebyshev I IIR filter (default) or a 30-tap FIR (Hamming) filter,
        cut-off at 0.8 of the new Nyquist frequency.

    Returns
    -------
    numpy.ndarray, shape (ceil(n / factor), ...)

    Examples
    --------
    >>> decimate_array(np.ones((100, 2)), 4).shape
    (25, 2)
    """
    factor = _check_factor(factor, "decimate_array")
    arr = as_finite_array(x, "x", owner="decimate_array")
    if ftype not in ("iir", "fir"):
        raise ParameterError("The 'ftype' parameter of decimate_array must be 'iir' or 'fir'.")
    if factor == 1:
        return arr.copy()
    minimum = 27 if ftype == "iir" else 3 * 31
    if arr.shape[0] <= minimum:
        raise ParameterError(
            f"decimate_array needs more than {minimum} samples, got {arr.shape[0]}."
        )
    from scipy import signal  # here, not at import: scipy.signal costs ~0.5 s to import

    return signal.decimate(arr, factor, ftype=ftype, axis=0, zero_phase=True)


def decimate(df: pd.DataFrame, factor: int, ftype: str = "iir") -> pd.DataFrame:
    """Decimate every column of a uniformly sampled log in parallel.

    Parameters
    ----------
    df : pandas.DataFrame
        Indexed by ``t_s`` [s], numeric columns.
    factor : int
        Down-sampling factor.
    ftype : {"iir", "fir"}, optional
        See :func:`decimate_array`.

    Returns
    -------
    pandas.DataFrame
        Every column filtered and down-sampled (float64), index ``t[::factor]``;
        ``attrs["rplik"]["decimated"]`` records the factor and filter.

    Examples
    --------
    >>> t = np.arange(1000) * 1e-3
    >>> df = pd.DataFrame({"tau1_Nm": np.sin(t)}, index=pd.Index(t, name="t_s"))
    >>> out = decimate(df, 10)
    >>> len(out), float(out.index[1])
    (100, 0.01)
    """
    factor = _check_factor(factor, "decimate")
    values = decimate_array(df.to_numpy(dtype=np.float64), factor, ftype)
    index = pd.Index(np.asarray(df.index, dtype=np.float64)[::factor], name=TIME_COLUMN)
    out = pd.DataFrame(values, index=index, columns=df.columns)
    attrs = dict(df.attrs)
    record = dict(attrs.get("rplik") or {})
    record["decimated"] = {"factor": factor, "ftype": ftype, "zero_phase": True}
    attrs["rplik"] = record
    out.attrs = attrs
    return out
