"""Sums whose value does not depend on the machine's thread count or the order of the terms.

A vector dot product (``r @ r``, ``numpy.dot``, ``numpy.linalg.norm`` without ``axis``) runs in
BLAS, and OpenBLAS splits a long ``ddot`` across its threads and adds the partial sums: the
result then moves in the last bits with ``OPENBLAS_NUM_THREADS``. A Dask worker runs BLAS on
one thread (distributed sets ``OMP_NUM_THREADS=1`` and its kin in every worker), a laptop on
several, so a residual variance computed by ``r @ r`` came out different on a worker and in
the calling process (issue 24: ``sigma2`` of ``rplik.fleet.sweep`` differed in 9 % of the
rows). These sums use :func:`math.fsum`, which returns the correctly rounded sum of the terms
it is given: the same float for any thread count, any batch or chunk split of the calling
code's arrays, any numpy release, and any order of the terms.

A matrix product whose inner dimension runs over the samples (``Hᵀ W H`` of ``n`` rows) has
the same defect: OpenBLAS's ``dgemm`` splits a long inner dimension across threads too (it
moved the standard deviations of a forgetting RLS between a Dask worker and the caller).
:func:`weighted_gram` sums over the samples in numpy's own loops (``numpy.einsum`` without
BLAS), in an order fixed by the array's layout, as fast as ``dgemm`` for a few tens of columns.

The terms themselves (the squares, the products) are each one IEEE multiplication, rounded
the same way everywhere. An ``fsum`` of ``10⁶`` terms costs about 10 ms, negligible beside the
fits whose residuals it sums.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik.exceptions import ShapeError

__all__ = ["exact_sum", "sum_of_squares", "weighted_gram", "weighted_sum"]


def exact_sum(values: ArrayLike) -> float:
    """The correctly rounded sum of every element of ``values``.

    Examples
    --------
    >>> exact_sum([1e16, 1.0, -1e16])
    1.0
    """
    return math.fsum(np.asarray(values, dtype=float).ravel().tolist())


def sum_of_squares(values: ArrayLike) -> float:
    """``Σ v²`` over every element of ``values``, correctly rounded from the rounded squares.

    Examples
    --------
    >>> sum_of_squares([3.0, 4.0])
    25.0
    """
    v = np.asarray(values, dtype=float)
    return exact_sum(v * v)


def weighted_gram(H: ArrayLike, weights: ArrayLike) -> NDArray[np.float64]:
    """``Σ_k w_k h_k h_kᵀ`` of the rows ``h_k`` of ``H`` (n, M): ``Hᵀ diag(w) H``, (M, M).

    Summed over the rows in numpy's loops, never in threaded BLAS, so the result does not
    depend on the thread count; symmetric to the last bit.

    Examples
    --------
    >>> weighted_gram([[1.0, 2.0], [3.0, 4.0]], [1.0, 0.5]).tolist()
    [[5.5, 8.0], [8.0, 12.0]]
    """
    Hm, w = np.asarray(H, dtype=float), np.asarray(weights, dtype=float)
    if Hm.ndim != 2 or w.shape != (Hm.shape[0],):
        raise ShapeError(
            f"The 'H' and 'weights' of weighted_gram must have shapes (n, M) and (n,). "
            f"Got {Hm.shape} and {w.shape} instead."
        )
    gram = np.einsum("ki,kj->ij", Hm * w[:, None], Hm, optimize=False)
    return 0.5 * (gram + gram.T)


def weighted_sum(weights: ArrayLike, values: ArrayLike) -> float:
    """``Σ w v`` over matching elements, correctly rounded from the rounded products.

    Examples
    --------
    >>> weighted_sum([0.5, 2.0], [4.0, 1.5])
    5.0
    """
    w, v = np.asarray(weights, dtype=float), np.asarray(values, dtype=float)
    if w.shape != v.shape:
        raise ShapeError(
            f"The 'weights' and 'values' of weighted_sum must have the same shape. "
            f"Got {w.shape} and {v.shape} instead."
        )
    return exact_sum(w * v)
