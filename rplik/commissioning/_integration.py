"""The commissioning simulations' output times and their piecewise integration.

Shared by the standstill (:mod:`rplik.commissioning.standstill`) and rotating
(:mod:`rplik.commissioning.rotating`) tests: a test's true signals are sampled at the drive's
rate, and LSODA (rtol 1e-10) integrates piece by piece between the reference's corners.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from rplik.commissioning.sensors import DriveSensors
from rplik.exceptions import SimulationError

_RTOL, _ATOL = 1e-10, 1e-10

#: A test's true signals: t (n,), v_ab (n, 2), i_ab (n, 2), theta_m (n,).
Signals = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]


def output_times(duration: float, sensors: DriveSensors) -> NDArray[np.float64]:
    n = math.floor(duration * sensors.sample_rate_Hz + 1e-9) + 1
    return np.arange(n) * sensors.dt


def integrate(
    rhs: Callable[[float, NDArray[np.float64]], NDArray[np.float64]],
    x0: NDArray[np.float64],
    t: NDArray[np.float64],
    corners: list[float],
    jac: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    """States at ``t`` (n, nx): LSODA piece by piece between the input's corners."""
    edges = sorted({t[0], t[-1], *[c for c in corners if t[0] < c < t[-1]]})
    jacobian = None if jac is None else (lambda tt, xx: jac)
    out = np.empty((t.size, x0.size))
    x = np.asarray(x0, dtype=float)
    for lo, hi in itertools.pairwise(edges):
        sol = solve_ivp(
            rhs,
            (lo, hi),
            x,
            method="LSODA",
            dense_output=True,
            rtol=_RTOL,
            atol=_ATOL,
            jac=jacobian,
        )
        if not sol.success:
            raise SimulationError(
                f"The commissioning simulation failed between t = {lo} and {hi} s: {sol.message}"
            )
        sel = (t >= lo) & (t <= hi)
        out[sel] = sol.sol(t[sel]).T
        x = sol.y[:, -1]
    return out
