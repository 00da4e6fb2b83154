"""The textbook RLS update, kept in the tests to show why rplik does not use it."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy", nogil=True)
def textbook_rls_run(x, P, lam, zs, Hs):
    """The textbook update of Eq. 23-25 for one output, with no symmetrisation.

    Returns the number of steps completed before ``P`` stopped being finite (``n`` when it
    stayed finite).
    """
    n = zs.shape[0]
    M = x.shape[0]
    for k in range(n):
        h = Hs[k]
        Ph = P @ h
        den = lam + h @ Ph
        Lg = Ph / den
        x = x + Lg * (zs[k] - h @ x)
        P = (P - np.outer(Lg, h @ P)) / lam
        for i in range(M):
            for j in range(M):
                if not math.isfinite(P[i, j]):
                    return k
    return n
