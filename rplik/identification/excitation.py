r"""Excitation trajectories for identification: optimised finite Fourier series (Swevers 1997).

Each joint follows a periodic finite Fourier series with base pulsation ``ω_f = 2π f_b``:

.. math::

    q_j(t) = q_{0,j} + \sum_{l=1}^{L} \frac{a_{jl}}{\omega_f l} \sin(\omega_f l t)
                     - \frac{b_{jl}}{\omega_f l} \cos(\omega_f l t)

so ``q̇_j = Σ a_jl cos(ω_f l t) + b_jl sin(ω_f l t)``. Positions, velocities and accelerations
are linear in ``(a, b, q0)``; the joint, speed and acceleration limits on a time grid are
therefore linear inequality constraints, and the coefficients are chosen by SLSQP to minimise
the condition number of the stacked identification regressor over one period.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array, check_positive
from rplik.exceptions import ParameterError
from rplik.manipulator import CylindricalManipulator

__all__ = ["ExcitationDesign", "FourierTrajectory", "design_excitation"]


@dataclass(frozen=True)
class FourierTrajectory:
    """A periodic finite-Fourier-series joint trajectory.

    Parameters
    ----------
    base_frequency : float
        Base frequency ``f_b``, Hz; the period is ``1 / f_b``.
    a, b : array_like, shape (L, J)
        Sine and cosine coefficients of the velocity, joint units / s.
    q0 : array_like, shape (J,)
        Offset of the positions (rad or m).

    Examples
    --------
    >>> import numpy as np
    >>> traj = FourierTrajectory(0.5, [[1.0]], [[0.0]], [0.2])
    >>> q, qd, qdd = traj.evaluate([0.0, 0.5])
    >>> np.round(qd[:, 0], 12).tolist()  # qd = cos(pi t)
    [1.0, 0.0]
    """

    base_frequency: float
    a: NDArray[np.float64]
    b: NDArray[np.float64]
    q0: NDArray[np.float64]

    def __post_init__(self) -> None:
        owner = "FourierTrajectory"
        check_positive(self.base_frequency, "base_frequency", owner)
        a = as_finite_array(self.a, "a", (None, None), owner)
        b = as_finite_array(self.b, "b", a.shape, owner)
        q0 = as_finite_array(self.q0, "q0", (a.shape[1],), owner)
        for name, v in (("a", a), ("b", b), ("q0", q0)):
            v.setflags(write=False)
            object.__setattr__(self, name, v)

    @property
    def period(self) -> float:
        """Period ``1 / f_b``, s."""
        return 1.0 / self.base_frequency

    def evaluate(
        self, t: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Positions, velocities and accelerations ``(n, J)`` at times ``t`` (s), exactly."""
        t = as_finite_array(t, "t", (None,), "FourierTrajectory.evaluate")
        basis = _basis(t, self.base_frequency, self.a.shape[0])
        coef = np.concatenate([self.a, self.b, self.q0[None]], axis=0)
        return basis[0] @ coef, basis[1] @ coef, basis[2] @ coef


def _basis(t: NDArray[np.float64], f: float, L: int) -> NDArray[np.float64]:
    """``(3, n, 2L + 1)``: position/velocity/acceleration rows in ``[a_1..a_L, b_1..b_L, q0]``."""
    w = 2 * np.pi * f * np.arange(1, L + 1)
    wt = np.outer(t, w)
    s, c = np.sin(wt), np.cos(wt)
    one, zero = np.ones((t.size, 1)), np.zeros((t.size, 1))
    pos = np.hstack([s / w, -c / w, one])
    vel = np.hstack([c, s, zero])
    acc = np.hstack([-s * w, c * w, zero])
    return np.stack([pos, vel, acc])


@dataclass(frozen=True)
class ExcitationDesign:
    """Result of :func:`design_excitation`.

    Attributes
    ----------
    trajectory : FourierTrajectory
        The optimised trajectory.
    condition_number, initial_condition_number : float
        Condition number of the stacked regressor on the design grid, after and before.
    success : bool
        Whether SLSQP reported convergence (the trajectory satisfies the limits either way).
    message : str
        SLSQP's message.
    n_iterations : int
        SLSQP iterations.

    Examples
    --------
    >>> import numpy as np
    >>> design = design_excitation(seed=0, maxiter=5)
    >>> bool(design.condition_number <= design.initial_condition_number)
    True
    >>> q, qd, qdd = design.trajectory.evaluate(np.arange(0.0, 10.0, 0.01))  # rad, m, m ...
    >>> q.shape
    (1000, 3)
    """

    trajectory: FourierTrajectory
    condition_number: float
    initial_condition_number: float
    success: bool
    message: str
    n_iterations: int


def _minimise_condition(
    cond: Any,
    x0: NDArray[np.float64],
    G: NDArray[np.float64],
    h: NDArray[np.float64],
    maxiter: int,
) -> tuple[NDArray[np.float64], float, bool, str, int]:
    """Minimise ``log cond(x)`` subject to ``G x <= h`` by SLSQP from the feasible ``x0``.

    The start is kept (``success`` False, the solver's message quoted) when the solver's end
    point breaks a limit or conditions worse than the start. Returns ``x``, ``cond(x0)``,
    ``success``, ``message`` and the number of iterations.
    """
    from scipy.optimize import minimize

    c0 = cond(x0)
    res = minimize(
        lambda x: np.log(cond(x)),
        x0,
        method="SLSQP",
        constraints=[{"type": "ineq", "fun": lambda x: h - G @ x, "jac": lambda x: -G}],
        options={"maxiter": int(maxiter), "ftol": 1e-6},
    )
    x = res.x
    if np.any(G @ x > h + 1e-9) or cond(x) > c0:
        return x0, c0, False, f"kept the feasible start ({res.message})", int(res.nit)
    return x, c0, bool(res.success), str(res.message), int(res.nit)


def design_excitation(
    arm: CylindricalManipulator | None = None,
    *,
    n_harmonics: int = 5,
    base_frequency: float = 0.1,
    grid_points: int = 200,
    joint_limits: ArrayLike | None = None,
    velocity_limits: ArrayLike = (1.0, 0.4, 0.4),
    acceleration_limits: ArrayLike = (2.0, 1.0, 1.0),
    margin: float = 0.05,
    offsets: bool = True,
    seed: int = 0,
    maxiter: int = 100,
) -> ExcitationDesign:
    """Optimise a Fourier excitation of the RPP arm for the regressor's condition number.

    Parameters
    ----------
    arm : CylindricalManipulator, optional
        The arm (geometry and limits). Default: the paper's.
    n_harmonics : int, default 5
        Harmonics ``L`` per joint.
    base_frequency : float, default 0.1
        Base frequency, Hz (period 10 s).
    grid_points : int, default 200
        Samples per period on which the condition number and the limits are evaluated.
    joint_limits : array_like (3, 2), optional
        Position limits (rad, m, m); default ``arm.joint_limits`` shrunk by ``margin`` of each
        range at both ends.
    velocity_limits, acceleration_limits : array_like (3,)
        Symmetric limits on ``|qd|`` (rad/s, m/s) and ``|qdd|`` (rad/s², m/s²).
    margin : float, default 0.05
        Fraction of each joint range kept free at both ends.
    offsets : bool, default True
        Include the offset columns in the regressor (as :func:`identify_rpp` does).
    seed : int, default 0
        Seed of the random feasible start; the same seed gives the same trajectory.
    maxiter : int, default 100
        SLSQP iterations.

    Returns
    -------
    ExcitationDesign

    Examples
    --------
    >>> design = design_excitation(seed=1, maxiter=5)
    >>> bool(design.condition_number <= design.initial_condition_number)
    True
    """

    from rplik.identification.rigid import rpp_regressor

    owner = "design_excitation"
    arm = arm if arm is not None else CylindricalManipulator()
    if (
        isinstance(n_harmonics, bool)
        or not isinstance(n_harmonics, (int, np.integer))
        or n_harmonics < 1
    ):
        raise ParameterError(
            f"The 'n_harmonics' parameter of {owner} must be an int >= 1. Got {n_harmonics!r} instead."
        )
    if (
        isinstance(grid_points, bool)
        or not isinstance(grid_points, (int, np.integer))
        or grid_points < 20
    ):
        raise ParameterError(
            f"The 'grid_points' parameter of {owner} must be an int >= 20. Got {grid_points!r} instead."
        )
    f = check_positive(base_frequency, "base_frequency", owner)
    lim = arm.joint_limits if joint_limits is None else joint_limits
    lim = as_finite_array(lim, "joint_limits", (3, 2), owner).copy()
    if not 0 <= margin < 0.5:
        raise ParameterError(
            f"The 'margin' parameter of {owner} must be in [0, 0.5). Got {margin!r}."
        )
    span = lim[:, 1] - lim[:, 0]
    if np.any(span <= 0):
        raise ParameterError(f"The 'joint_limits' of {owner} must have low < high.")
    lo, hi = lim[:, 0] + margin * span, lim[:, 1] - margin * span
    vmax = as_finite_array(velocity_limits, "velocity_limits", (3,), owner)
    amax = as_finite_array(acceleration_limits, "acceleration_limits", (3,), owner)
    if np.any(vmax <= 0) or np.any(amax <= 0):
        raise ParameterError(f"The speed and acceleration limits of {owner} must be positive.")
    L = int(n_harmonics)
    t = np.arange(grid_points) / (grid_points * f)
    B = _basis(t, f, L)  # (3, n, 2L+1)
    nc = 2 * L + 1

    def unpack(x: NDArray[np.float64]) -> NDArray[np.float64]:
        return x.reshape(nc, 3)

    def signals(x: NDArray[np.float64]) -> NDArray[np.float64]:
        return B @ unpack(x)  # (3, n, 3)

    def cond(x: NDArray[np.float64]) -> float:
        q, qd, qdd = signals(x)
        W = rpp_regressor(arm, q, qd, qdd, offsets=offsets).reshape(-1, 11 + 3 * offsets)
        s = np.linalg.svd(W, compute_uv=False)
        return float(s[0] / s[-1]) if s[-1] > 0 else 1e300

    # Linear constraints G x <= h over the grid, per joint.
    rows, rhs = [], []
    for j in range(3):
        for k, (low, high) in enumerate(((lo[j], hi[j]), (-vmax[j], vmax[j]), (-amax[j], amax[j]))):
            Gj = np.zeros((grid_points, nc, 3))
            Gj[:, :, j] = B[k]
            Gj = Gj.reshape(grid_points, -1)
            rows += [Gj, -Gj]
            rhs += [np.full(grid_points, high), np.full(grid_points, -low)]
    G, h = np.vstack(rows), np.concatenate(rhs)

    rng = np.random.default_rng(seed)
    x0 = np.zeros((nc, 3))
    x0[: 2 * L] = rng.normal(size=(2 * L, 3))
    x0[-1] = 0.5 * (lo + hi)
    # Scale each joint's harmonics into the limits (with slack), keeping q0 at the centre.
    for j in range(3):
        xj = np.zeros((nc, 3))
        xj[: 2 * L, j] = x0[: 2 * L, j]
        q, qd, qdd = (B[k] @ xj[:, j] for k in range(3))
        scale = 0.8 * min(
            0.5 * (hi[j] - lo[j]) / np.max(np.abs(q)),
            vmax[j] / np.max(np.abs(qd)),
            amax[j] / np.max(np.abs(qdd)),
        )
        x0[: 2 * L, j] *= scale
        x0[-1, j] = 0.5 * (lo[j] + hi[j]) - scale * np.mean(q)  # centre the swing
    x0 = x0.ravel()
    x, c0, success, message, nit = _minimise_condition(cond, x0, G, h, maxiter)
    coef = unpack(x)
    traj = FourierTrajectory(f, coef[:L], coef[L : 2 * L], coef[-1])
    return ExcitationDesign(traj, cond(x), c0, success, message, nit)
