"""Side-by-side tables of per-joint validation errors (plain text, for tests and benchmarks)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

__all__ = ["error_table"]


def error_table(joints: Sequence[str], rows: Mapping[str, Sequence[float]], title: str = "") -> str:
    """A table with one column per joint and one row per model, plus the mean.

    Parameters
    ----------
    joints : sequence of str
        Column labels.
    rows : mapping of str to sequence of float
        Model label -> relative error per joint (dimensionless).
    title : str
        First line.

    Returns
    -------
    str
        The table, one line per model, the errors with 3 decimals.

    Examples
    --------
    >>> print(error_table(["j1", "j2"], {"ls": [0.1, 0.3]}))
    model     j1     j2   mean
    ls     0.100  0.300  0.200
    """
    width = max(5, *(len(k) for k in rows))
    head = f"{'model':<{width}} " + " ".join(f"{j:>6}" for j in joints) + "   mean"
    lines = [title] if title else []
    lines.append(head)
    for label, errs in rows.items():
        e = np.asarray(errs, dtype=float)
        lines.append(
            f"{label:<{width}} " + " ".join(f"{v:6.3f}" for v in e) + f"  {np.nanmean(e):.3f}"
        )
    return "\n".join(lines)
