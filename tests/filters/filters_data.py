"""Data makers shared by the estimator tests (all seeded)."""

from __future__ import annotations

import numpy as np

LAYOUTS = [
    # (dim_z, shared_regressor)
    (1, False),
    (3, True),
    (3, False),
]


def make_problem(rng: np.random.Generator, n: int, M: int, dim_z: int, shared: bool, noise=0.1):
    """Random regressors, true parameters and noisy measurements in the estimators' shapes."""
    if dim_z == 1 or shared:
        Hs = rng.normal(size=(n, M))
        theta = rng.normal(size=(M, dim_z))
        zs = Hs @ theta + noise * rng.normal(size=(n, dim_z))
        return zs, Hs, theta[:, 0] if dim_z == 1 else theta
    Hs = rng.normal(size=(n, dim_z, M))
    theta = rng.normal(size=M)
    zs = Hs @ theta + noise * rng.normal(size=(n, dim_z))
    return zs, Hs, theta


def stacked(zs, Hs, dim_z, shared):
    """(Phi rows, Y) of the first k samples for closed forms: Phi (n*r, M), Y (n*r, q)."""
    n = zs.shape[0]
    if dim_z == 1 or shared:
        return Hs, zs.reshape(n, -1)
    return Hs.reshape(n * dim_z, -1), zs.reshape(n * dim_z, 1)
