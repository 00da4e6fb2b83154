r"""Excitation trajectories for any serial robot: Fourier series with a well-conditioned regressor.

The same finite Fourier series as :mod:`rplik.identification.excitation` (Swevers 1997), one
per joint of a :class:`rplik.robots.SerialManipulator`; the coefficients minimise the 2-norm
condition number of the stacked *base* regressor (friction and drive columns included) on a
grid over one period, with the joint position, velocity and acceleration limits as linear
inequality constraints on that grid (SLSQP; between grid points a limit can be exceeded
slightly, so choose ``grid_points`` well above the highest harmonic). The start is random
but seeded and feasible.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array, check_positive
from rplik.exceptions import ParameterError
from rplik.identification.excitation import (
    ExcitationDesign,
    FourierTrajectory,
    _basis,
    _minimise_condition,
)

__all__ = ["design_serial_excitation"]


def design_serial_excitation(
    robot: Any,
    *,
    n_harmonics: int = 5,
    base_frequency: float = 0.1,
    grid_points: int = 100,
    joint_limits: ArrayLike | None = None,
    velocity_limits: ArrayLike | None = None,
    acceleration_limits: float | ArrayLike = 5.0,
    margin: float = 0.05,
    seed: int = 0,
    maxiter: int = 50,
) -> ExcitationDesign:
    """Optimise a Fourier excitation of ``robot`` for its base regressor's condition number.

    Parameters
    ----------
    robot : rplik.robots.SerialManipulator
        The model (joints, friction terms; its base parameters fix the regressor columns).
    n_harmonics : int, default 5
        Harmonics per joint.
    base_frequency : float, default 0.1
        Base frequency, Hz (period 10 s).
    grid_points : int, default 100
        Samples per period where the condition number and the limits are evaluated.
    joint_limits : array_like (nj, 2), optional
        Position limits (rad or m); default the model's, shrunk by ``margin`` at both ends
        (``[-pi, pi]`` where the model has none).
    velocity_limits : array_like (nj,), optional
        ``|qd|`` limits (rad/s or m/s); default the model's, 1 where it has none.
    acceleration_limits : float or array_like (nj,), default 5
        ``|qdd|`` limits (rad/s² or m/s²).
    margin : float, default 0.05
        Fraction of each joint range kept free at both ends.
    seed : int, default 0
        Seed of the random feasible start.
    maxiter : int, default 50
        SLSQP iterations.

    Returns
    -------
    ExcitationDesign
        ``trajectory.evaluate(t)`` gives ``q, qd, qdd`` ``(n, nj)``.

    Examples
    --------
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.robots.tables import panda_dh
    >>> panda = SerialManipulator.from_dh(panda_dh(), "modified", friction="viscous")
    >>> design = design_serial_excitation(panda, n_harmonics=2, grid_points=30, maxiter=1)
    >>> bool(design.condition_number <= design.initial_condition_number)
    True
    """
    owner = "design_serial_excitation"
    nj = robot.n_joints
    f = check_positive(base_frequency, "base_frequency", owner)
    if int(grid_points) != grid_points or grid_points < 20:
        raise ParameterError(f"The 'grid_points' parameter of {owner} must be an int >= 20.")
    if int(n_harmonics) != n_harmonics or n_harmonics < 1:
        raise ParameterError(f"The 'n_harmonics' parameter of {owner} must be a positive int.")
    if not 0 <= margin < 0.5:
        raise ParameterError(f"The 'margin' parameter of {owner} must be in [0, 0.5).")
    lim = np.clip(robot.joint_limits if joint_limits is None else joint_limits, -1e6, 1e6)
    lim = as_finite_array(lim, "joint_limits", (nj, 2), owner).copy()
    wide = lim[:, 1] - lim[:, 0] > 2 * np.pi
    lim[wide] = [-np.pi, np.pi]
    span = lim[:, 1] - lim[:, 0]
    if np.any(span <= 0):
        bad = robot.joint_names[int(np.argmax(span <= 0))]
        raise ParameterError(f"The joint limits of {owner} must have low < high (joint {bad!r}).")
    lo, hi = lim[:, 0] + margin * span, lim[:, 1] - margin * span
    if velocity_limits is None:
        vmax = np.array(robot.velocity_limits, dtype=float)
        vmax[~(vmax > 0) | (vmax > 1e6)] = 1.0
    else:
        vmax = as_finite_array(velocity_limits, "velocity_limits", (nj,), owner)
    amax = np.broadcast_to(as_finite_array(acceleration_limits, "acceleration_limits"), (nj,))
    if np.any(vmax <= 0) or np.any(amax <= 0):
        raise ParameterError(f"The speed and acceleration limits of {owner} must be positive.")
    L = int(n_harmonics)
    t = np.arange(int(grid_points)) / (grid_points * f)
    B = _basis(t, f, L)  # (3, n, 2L+1)
    nc = 2 * L + 1
    cols = robot.base.columns

    def cond(x: NDArray[np.float64]) -> float:
        q, qd, qdd = B @ x.reshape(nc, nj)
        W = robot.regressor(q, qd, qdd, engine="numpy")[:, :, cols].reshape(-1, len(cols))
        s = np.linalg.svd(W, compute_uv=False)
        return float(s[0] / s[-1]) if s[-1] > 0 else 1e300

    rows, rhs = [], []
    for j in range(nj):
        for k, (low, high) in enumerate(((lo[j], hi[j]), (-vmax[j], vmax[j]), (-amax[j], amax[j]))):
            Gj = np.zeros((len(t), nc, nj))
            Gj[:, :, j] = B[k]
            Gj = Gj.reshape(len(t), -1)
            rows += [Gj, -Gj]
            rhs += [np.full(len(t), high), np.full(len(t), -low)]
    G, h = np.vstack(rows), np.concatenate(rhs)
    rng = np.random.default_rng(seed)
    x0 = np.zeros((nc, nj))
    for j in range(nj):
        xj = np.zeros(nc)
        xj[: 2 * L] = rng.normal(size=2 * L)
        q, qd, qdd = (B[k] @ xj for k in range(3))
        scale = 0.8 * min(
            0.5 * (hi[j] - lo[j]) / np.max(np.abs(q)),
            vmax[j] / np.max(np.abs(qd)),
            amax[j] / np.max(np.abs(qdd)),
        )
        x0[: 2 * L, j] = scale * xj[: 2 * L]
        x0[-1, j] = 0.5 * (lo[j] + hi[j]) - scale * np.mean(q)
    x0 = x0.ravel()
    x, c0, success, message, nit = _minimise_condition(cond, x0, G, h, maxiter)
    coef = x.reshape(nc, nj)
    traj = FourierTrajectory(f, coef[:L], coef[L : 2 * L], coef[-1])
    return ExcitationDesign(traj, cond(x), c0, success, message, nit)
