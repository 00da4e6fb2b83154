"""The numpy hold interval of :func:`rplik.ctrl.integrate.integrate_sampled`, for any model.

The compiled plant (``rplik.ctrl._sampled``) is written for the RPP arm's three joints; a
model of any number of joints (:class:`rplik.model_protocol.RobotModel`) runs this twin: the
same scheme (classical Runge-Kutta on the arm, each drive's lag solved exactly under the held
command, :func:`rplik.drives.torque_lag_held`) on :meth:`rplik.ctrl.PlantModel.accelerations`,
with vectors of ``nj`` joints instead of unrolled scalars. Both are held against each other on
the RPP arm in ``tests/ctrl/test_any_robot_loop.py``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from rplik.ctrl.plant import PlantModel
from rplik.drives.reduced import torque_lag_held

__all__ = ["hold_interval_numpy"]


def _advance(plant: PlantModel, x: NDArray, u: NDArray, wc: float, span: float, rk: float) -> None:
    """``x = [q, qd, T_e]`` ``span`` s on under the held command ``u``: RK4, exact lag."""
    if span <= 0.0:
        return
    n = u.shape[0]
    steps = max(1, math.ceil(span / (rk / wc)))
    h = span / steps
    q, v, e0 = x[0:n].copy(), x[n : 2 * n].copy(), x[2 * n : 3 * n].copy()
    acc = plant.accelerations
    for step in range(steps):
        s = step * h
        lag_s, lag_m = torque_lag_held(e0, u, wc, s), torque_lag_held(e0, u, wc, s + 0.5 * h)
        lag_e = torque_lag_held(e0, u, wc, s + h)
        a = acc(q, v, lag_s)
        w = v + 0.5 * h * a
        b = acc(q + 0.5 * h * v, w, lag_m)
        y = v + 0.5 * h * b
        c = acc(q + 0.5 * h * w, y, lag_m)
        z = v + h * c
        d = acc(q + h * y, z, lag_e)
        q = q + h / 6.0 * (v + 2.0 * w + 2.0 * y + z)
        v = v + h / 6.0 * (a + 2.0 * b + 2.0 * c + d)
    x[0:n], x[n : 2 * n], x[2 * n : 3 * n] = q, v, torque_lag_held(e0, u, wc, span)


def hold_interval_numpy(
    plant: PlantModel,
    x: NDArray[np.float64],
    u: NDArray[np.float64],
    wc: float,
    rk_step: float,
    t_k: float,
    t_end: float,
    last: bool,
    snap: float,
    t: NDArray[np.float64],
    i_log: int,
    out: NDArray[np.float64],
    held: NDArray[np.float64],
) -> int:
    """One hold interval ``[t_k, t_end)``, logs included: :func:`rplik.ctrl._sampled.hold_interval`.

    Arguments as there, with the plant itself for its packed numbers and ``nj`` joints: ``x``
    (3 nj,) ``q, qd, T_e``, ``u`` (nj,), ``out`` (n, 3 nj), ``held`` (n, nj).

    Returns
    -------
    int
        The first log row not yet written after the interval.
    """
    t_now = t_k
    n = t.size
    while i_log < n and (last or t[i_log] < t_end - snap):
        _advance(plant, x, u, wc, t[i_log] - t_now, rk_step)
        t_now = max(t_now, t[i_log])
        out[i_log, :] = x
        held[i_log, :] = u
        i_log += 1
    _advance(plant, x, u, wc, t_end - t_now, rk_step)
    return i_log
