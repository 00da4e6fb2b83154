"""The compiled plant of :func:`rplik.ctrl.integrate.integrate_sampled`: one call per hold.

Built only from the :func:`rplik._jit.law_kernel` twins of the laws that
:class:`rplik.ctrl.PlantModel` runs with numpy (the arm's :func:`inertia_entries` and
:func:`bias_entries`, :func:`smooth_efficiency`, :func:`drive_terms`,
:func:`coulomb_smoothing`, :func:`torque_lag_held`), on the plant's ``packed`` numbers, so the
two engines cannot drift apart; they differ at rounding level (numba's ``exp``/``tanh`` are not
numpy's, and the 3×3 solve below is not LAPACK's).

The solve uses the RPP structure of ``M + diag(η r² J)``: ``[[a, 0, b], [0, c, 0], [b, 0, d]]``
(``M12 = M23 = 0`` for every parameter vector and both geometries), so joint 2 decouples and
joints 1 and 3 are a 2×2 symmetric positive definite system solved by Cramer's rule: a few
multiplications instead of a general elimination, and no pivoting (``M`` is SPD, and the
reflected rotor inertias on its diagonal keep it well conditioned). Against LAPACK's solve the
accelerations agree to 6.5e-15 relative (``tests/ctrl/test_compiled_plant.py``).
"""

from __future__ import annotations

import math

from numba import njit

from rplik._jit import law_kernel
from rplik.ctrl.plant_laws import coulomb_smoothing, drive_terms
from rplik.drives.reduced import torque_lag_held
from rplik.drives.transmission import smooth_efficiency
from rplik.manipulator.dynamics import bias_entries, inertia_entries

__all__ = ["hold_interval", "plant_accelerations"]

_inertia = law_kernel(inertia_entries)
_bias = law_kernel(bias_entries)
_efficiency = law_kernel(smooth_efficiency)
_drive = law_kernel(drive_terms)
_coulomb = law_kernel(coulomb_smoothing)
_lag = law_kernel(torque_lag_held)

_kernel = njit(cache=True, nogil=True, error_model="numpy")

# offsets in PlantModel.packed (13 arm numbers, then the rows of JointDrives.law_table)
_R, _LOG_ETA, _J, _B, _BT, _P0 = 13, 16, 19, 22, 25, 28


@_kernel
def _joint_drive(p, j, te, qd):  # type: ignore[no-untyped-def]
    eta = _efficiency(te * p[_R + j] * qd, p[_LOG_ETA + j], p[_P0 + j])
    return _drive(eta, te, qd, p[_R + j], p[_J + j], p[_B + j], p[_BT + j])


@_kernel
def plant_accelerations(p, q3, v1, v2, v3, t1, t2, t3):  # type: ignore[no-untyped-def]
    """Joint accelerations of :meth:`PlantModel.accelerations`, compiled, for one state.

    Parameters
    ----------
    p : numpy.ndarray, shape (31,)
        ``PlantModel.packed``.
    q3 : float
        Joint-3 position, m (the only position the dynamics depend on).
    v1, v2, v3 : float
        Joint velocities (rad/s, m/s, m/s).
    t1, t2, t3 : float
        Motor torques, N·m.

    Returns
    -------
    tuple of float
        ``(qdd1, qdd2, qdd3)``: rad/s², m/s², m/s².
    """
    r = q3 + p[5]
    m11, m13, m22, m33 = _inertia(r, p[0], p[1], p[2], p[3], p[4])
    h1, h2, h3 = _bias(r, v1, v2, v3, p[2], p[3], p[4], p[6], p[7], p[8], p[9], p[10], p[11], p[12])
    j1, f1 = _joint_drive(p, 0, t1, v1)
    j2, f2 = _joint_drive(p, 1, t2, v2)
    j3, f3 = _joint_drive(p, 2, t3, v3)
    b1 = f1 - (h1 + _coulomb(v1, p[10]))
    b2 = f2 - (h2 + _coulomb(v2, p[11]))
    b3 = f3 - (h3 + _coulomb(v3, p[12]))
    a, d = m11 + j1, m33 + j3
    det = a * d - m13 * m13
    return (d * b1 - m13 * b3) / det, b2 / (m22 + j2), (a * b3 - m13 * b1) / det


@_kernel
def _advance(p, x, u, wc, span, rk_step):  # type: ignore[no-untyped-def]
    """``x = [q, qd, T_e]`` ``span`` s on under the held command ``u``: RK4, exact lag."""
    if span <= 0.0:
        return
    steps = max(1, math.ceil(span / (rk_step / wc)))
    h = span / steps
    q0, q1, q2, v0, v1, v2 = x[0], x[1], x[2], x[3], x[4], x[5]
    e0, e1, e2 = x[6], x[7], x[8]
    u0, u1, u2 = u[0], u[1], u[2]
    for step in range(steps):
        s = step * h
        # k1 .. k4 of (q, qd)' = (qd, qdd(q, qd, T_e(s))), T_e(s) the exact lag
        a0, a1, a2 = plant_accelerations(
            p, q2, v0, v1, v2, _lag(e0, u0, wc, s), _lag(e1, u1, wc, s), _lag(e2, u2, wc, s)
        )
        sm = s + 0.5 * h
        l0, l1, l2 = _lag(e0, u0, wc, sm), _lag(e1, u1, wc, sm), _lag(e2, u2, wc, sm)
        hh = 0.5 * h
        w0, w1, w2 = v0 + hh * a0, v1 + hh * a1, v2 + hh * a2
        b0, b1, b2 = plant_accelerations(p, q2 + hh * v2, w0, w1, w2, l0, l1, l2)
        y0, y1, y2 = v0 + hh * b0, v1 + hh * b1, v2 + hh * b2
        c0, c1, c2 = plant_accelerations(p, q2 + hh * w2, y0, y1, y2, l0, l1, l2)
        se = s + h
        z0, z1, z2 = v0 + h * c0, v1 + h * c1, v2 + h * c2
        d0, d1, d2 = plant_accelerations(
            p, q2 + h * y2, z0, z1, z2,
            _lag(e0, u0, wc, se), _lag(e1, u1, wc, se), _lag(e2, u2, wc, se),
        )  # fmt: skip
        g = h / 6.0
        q0 = q0 + g * (v0 + 2.0 * w0 + 2.0 * y0 + z0)
        q1 = q1 + g * (v1 + 2.0 * w1 + 2.0 * y1 + z1)
        q2 = q2 + g * (v2 + 2.0 * w2 + 2.0 * y2 + z2)
        v0 = v0 + g * (a0 + 2.0 * b0 + 2.0 * c0 + d0)
        v1 = v1 + g * (a1 + 2.0 * b1 + 2.0 * c1 + d1)
        v2 = v2 + g * (a2 + 2.0 * b2 + 2.0 * c2 + d2)
    x[0], x[1], x[2], x[3], x[4], x[5] = q0, q1, q2, v0, v1, v2
    x[6], x[7], x[8] = _lag(e0, u0, wc, span), _lag(e1, u1, wc, span), _lag(e2, u2, wc, span)


@_kernel
def hold_interval(p, x, u, wc, rk_step, t_k, t_end, last, snap, t, i_log, out, held):  # type: ignore[no-untyped-def]
    """One hold interval ``[t_k, t_end)`` of :func:`integrate_sampled`, logs included.

    Advances ``x`` (9,) in place, writing ``x`` and ``u`` into rows ``i_log, ...`` of ``out``
    and ``held`` at each log time of the interval (the last interval includes its end; a log
    time within ``snap`` of ``t_end`` belongs to the next one), exactly as the Python loop
    before it did.

    Parameters
    ----------
    p : numpy.ndarray, shape (31,)
        ``PlantModel.packed`` of the plant acting during the interval.
    x : numpy.ndarray, shape (9,)
        ``q, qd, T_e`` at ``t_k``; on return, at ``t_end``.
    u : numpy.ndarray, shape (3,)
        The held command, N·m.
    wc, rk_step : float
        Current-loop bandwidth (rad/s) and the largest RK4 step in units of ``1 / wc``.
    t_k, t_end : float
        The interval, s.
    last : bool
        Whether this is the last interval.
    snap : float
        Rounding allowance of the log times, s.
    t : numpy.ndarray, shape (n,)
        Log times, s.
    i_log : int
        First log row not yet written.
    out, held : numpy.ndarray, shape (n, 9) and (n, 3)
        The log of states and of held commands.

    Returns
    -------
    int
        The first log row not yet written after the interval.
    """
    t_now = t_k
    n = t.size
    while i_log < n and (last or t[i_log] < t_end - snap):
        _advance(p, x, u, wc, t[i_log] - t_now, rk_step)
        t_now = max(t_now, t[i_log])  # a log time snapped to t_k leaves the state at t_k
        out[i_log, :] = x
        held[i_log, :] = u
        i_log += 1
    _advance(p, x, u, wc, t_end - t_now, rk_step)
    return i_log
