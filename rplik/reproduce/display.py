"""Lines decimated to what a figure can show, keeping every extremum a pixel column can show."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["envelope"]


def envelope(
    t: ArrayLike, y: ArrayLike, bins: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Keep the first and last sample and each bin's minimum and maximum, in time order.

    A line of ``n`` samples drawn ``bins`` pixels wide shows, in each pixel column, only the
    span between its lowest and highest sample. Splitting the samples into ``bins`` consecutive
    bins of equal count and keeping, per bin, the samples where the minimum and the maximum are
    reached draws the same columns with at most ``2 bins + 2`` points: the envelope, every
    peak and the end points are exactly those of the full line.

    Parameters
    ----------
    t, y : array_like, shape (n,)
        Abscissa (e.g. time, s) and ordinate (any unit) of the line.
    bins : int
        Number of bins, at least the width of the axes in pixels.

    Returns
    -------
    t_kept, y_kept : numpy.ndarray
        The kept samples, in their original order (the inputs, unchanged, when
        ``n <= 2 bins + 2``). A NaN in a bin is kept (it breaks the line as it would).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 10_001)
    >>> y = np.sin(40 * t) + (t == t[5000])  # a one-sample spike
    >>> tk, yk = envelope(t, y, 300)
    >>> len(tk) <= 602, float(yk.max()) == float(y.max()), float(yk.min()) == float(y.min())
    (True, True, True)
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    n = y.size
    if t.shape != y.shape or y.ndim != 1:
        raise ValueError(f"envelope needs t and y of one shape (n,); got {t.shape}, {y.shape}")
    if bins < 1:
        raise ValueError(f"envelope needs bins >= 1; got {bins}")
    if n <= 2 * bins + 2:
        return t, y
    size = -(-n // bins)  # samples per bin
    rows = -(-n // size)
    index = np.minimum(np.arange(rows * size), n - 1).reshape(rows, size)  # last bin padded
    values = y[index]
    pick = np.arange(rows)
    low = index[pick, np.argmin(values, axis=1)]
    high = index[pick, np.argmax(values, axis=1)]
    keep = np.unique(np.concatenate(([0, n - 1], low, high)))
    return t[keep], y[keep]
