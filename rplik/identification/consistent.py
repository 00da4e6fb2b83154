r"""Physically consistent identification: every link a rigid body, friction non-negative.

Plain least squares identifies the base parameters ``beta`` only, and nothing stops them from
implying a negative mass or an inertia that violates the triangle inequalities. Here the
full standard parameters ``theta`` (10 per link, then the drive terms) are estimated by the
semidefinite programme

.. math::

    \min_\theta \; \| L^T (K\theta - \hat\beta) \|^2 / \|\tau\|^2 + \epsilon \|D(\theta - \theta_0)\|^2
    \quad \text{s.t.} \quad
    J_j(\theta) = \begin{bmatrix} \tfrac12 \mathrm{tr}(I_j)\,\mathbb 1 - I_j & h_j \\
                                   h_j^T & m_j \end{bmatrix} \succeq 0,\;
    m_j \ge m_{min},\; F_V, F_C, I_A \ge 0

where ``L Lᵀ = WᵀW`` of the (weighted) identification rows, so the first term is exactly the
increase of the LS cost ``||W K theta - tau||²`` over its minimum; ``K`` is the base map,
``J_j`` the pseudo-inertia of link ``j`` (Wensing, Kim, Slotine 2017: ``J ⪰ 0`` is the
condition for a density to exist, which includes ``m > 0`` and the triangle inequalities),
and the small second term (``epsilon = 1e-8`` relative, ``D`` a diagonal scaling) picks, among
the equally good ``theta``, the one nearest the model's nominal values ``theta_0``. Solved with
cvxpy and the Clarabel interior-point solver.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rplik.exceptions import ParameterError, RplikWarning

__all__ = ["ConsistentFit", "check_physical", "identify_consistent", "pseudo_inertia"]


def pseudo_inertia(p: NDArray[np.float64]) -> NDArray[np.float64]:
    """Pseudo-inertia ``(4, 4)`` of the ten parameters ``XX XY XZ YY YZ ZZ MX MY MZ M``."""
    io = np.array([[p[0], p[1], p[2]], [p[1], p[3], p[4]], [p[2], p[4], p[5]]])
    out = np.zeros((4, 4))
    out[:3, :3] = 0.5 * np.trace(io) * np.eye(3) - io
    out[:3, 3] = out[3, :3] = p[6:9]
    out[3, 3] = p[9]
    return out


def check_physical(robot: Any, theta: NDArray[np.float64], tol: float = 1e-9) -> list[str]:
    """What makes the standard parameters ``theta`` unphysical (an empty list when nothing).

    Each entry names the link or the parameter, e.g. ``"link 7 (panda_joint7): pseudo-inertia
    eigenvalue -0.0012 < 0"`` or ``"FV1 = -0.2 < 0"``.

    Parameters
    ----------
    robot : SerialManipulator
        The model (``n_joints``, ``joint_names``, ``parameter_names`` are read).
    theta : ndarray, shape (n_params,)
        Standard parameters in the order of ``robot.parameter_names``: per link ``XX, XY, XZ,
        YY, YZ, ZZ`` [kg m^2], ``MX, MY, MZ`` [kg m], ``M`` [kg], then friction and the rest.
    tol : float, default 1e-9
        Tolerance below zero (relative to the mass for the pseudo-inertia eigenvalues).

    Returns
    -------
    list of str
        One message per problem; empty when the parameters are physical.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> arm = SimpleNamespace(n_joints=1, joint_names=["j1"],
    ...                       parameter_names=["XX1", "XY1", "XZ1", "YY1", "YZ1", "ZZ1",
    ...                                        "MX1", "MY1", "MZ1", "M1", "FV1"])
    >>> check_physical(arm, np.array([0.1, 0, 0, 0.1, 0, 0.1, 0, 0, 0, 1.0, -0.2]))
    ['FV1 = -0.2 < 0']
    """
    problems = []
    nj = robot.n_joints
    for j in range(nj):
        p = theta[10 * j : 10 * j + 10]
        scale = max(1.0, abs(p[9]))
        if p[9] <= 0:
            problems.append(f"M{j + 1} = {p[9]:.6g} kg <= 0")
        ev = np.linalg.eigvalsh(pseudo_inertia(p))
        if ev[0] < -tol * scale:
            problems.append(
                f"link {j + 1} ({robot.joint_names[j]}): pseudo-inertia eigenvalue {ev[0]:.3g} < 0"
            )
    names = robot.parameter_names
    for k in range(10 * nj, len(names)):
        if names[k].startswith(("FV", "FC", "IA")) and theta[k] < -tol:
            problems.append(f"{names[k]} = {theta[k]:.6g} < 0")
    return problems


@dataclass(frozen=True, eq=False)
class ConsistentFit:
    """A physically consistent estimate beside the plain one.

    Attributes
    ----------
    theta : numpy.ndarray
        Standard parameters (links, then drive terms) of a physical robot.
    beta : numpy.ndarray
        Its base parameters ``K theta``.
    robot : SerialManipulator
        The robot with ``theta`` (:meth:`SerialManipulator.with_parameters`).
    cost_increase : float
        ``||W K theta - tau||² / ||W beta_ls - tau||² - 1`` on the (weighted) identification
        rows: what consistency costs in squared torque error.
    plain_problems : list of str
        Why the plain estimate is not physical (empty when it is, as far as checked).
    status : str
        Solver status.

    Examples
    --------
    See :func:`identify_consistent`:

    >>> ConsistentFit.__dataclass_fields__.keys() >= {"theta", "beta", "robot"}
    True
    """

    theta: NDArray[np.float64]
    beta: NDArray[np.float64]
    robot: Any
    cost_increase: float
    plain_problems: list[str]
    status: str


def _plain_problems(robot: Any, beta: NDArray[np.float64], std: NDArray[np.float64]) -> list[str]:
    out = []
    for name, b, s in zip(robot.base_parameter_names, beta, std, strict=True):
        if name.startswith(("FV", "FC", "IA")) and name[-1] != "R" and b < 0:
            out.append(f"{name} = {b:.6g} < 0 (std {s:.3g})")
    return out


def identify_consistent(
    result: Any,
    *,
    min_mass: float = 1e-3,
    regularisation: float = 1e-8,
    warn: bool = True,
) -> ConsistentFit:
    """Physically consistent parameters from a plain :func:`identify_robot` result.

    Parameters
    ----------
    result : IdentificationResult
        From :func:`rplik.identification.robot.identify_robot` with ``method="ls"``.
    min_mass : float
        Lower bound on every link mass, kg.
    regularisation : float
        Weight ``epsilon`` of the pull towards the nominal parameters (relative).
    warn : bool
        Emit an :class:`RplikWarning` naming each parameter that makes the plain estimate
        unphysical.

    Returns
    -------
    ConsistentFit

    Raises
    ------
    ParameterError
        If the solver finds no consistent parameters.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.identification import RobotLog, identify_consistent, identify_robot
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.robots.tables import panda_dh
    >>> panda = SerialManipulator.from_dh(panda_dh(), "modified", friction="viscous")
    >>> t = np.arange(0.0, 10.0, 0.01)
    >>> w = 2 * np.pi * 0.1 * np.arange(1, 8)
    >>> q, qd, qdd = np.sin(w * t[:, None]), w * np.cos(w * t[:, None]), -w**2 * np.sin(w * t[:, None])
    >>> tau = panda.inverse_dynamics(q, qd, qdd) + np.random.default_rng(0).normal(0, 0.01, q.shape)
    >>> res = identify_robot(panda, RobotLog(t, q, tau, qd, qdd), cutoff_hz=None, decimate=1)
    >>> fit = identify_consistent(res, warn=False)
    >>> check_physical(fit.robot, fit.theta)
    []
    """
    import cvxpy as cp

    robot = result.model.robot
    beta_hat = np.asarray(result.estimate, dtype=float)
    base = robot.base
    kmat = base.map
    # L Lᵀ = WᵀW of the weighted rows; cov = sigma² (WᵀW)⁻¹.
    info = result.sigma2 * np.linalg.pinv(result.covariance, hermitian=True)
    info = 0.5 * (info + info.T)
    evals, evecs = np.linalg.eigh(info)
    sqrt_info = (evecs * np.sqrt(np.clip(evals, 0.0, None))) @ evecs.T
    theta0 = robot.dynamic_parameters
    p = len(theta0)
    nj = robot.n_joints
    # Scale of each parameter for the regularisation (masses ~ kg, inertias ~ kg m²).
    scale = np.maximum(np.abs(theta0), 1e-2 * max(1.0, float(np.abs(theta0).max())))
    theta = cp.Variable(p)
    resid = sqrt_info @ (kmat @ theta - beta_hat)
    ls_cost = float(result.sigma2 * (result.n_rows - len(beta_hat)))
    # ||tau||² of the weighted rows = ||W beta_hat||² + ||r||²: scales the objective to O(1).
    tss = float(beta_hat @ info @ beta_hat) + ls_cost
    objective = cp.sum_squares(resid) / tss + regularisation * cp.sum_squares(
        cp.multiply(1.0 / scale, theta - theta0)
    )
    constraints = []
    for j in range(nj):
        t = theta[10 * j : 10 * j + 10]
        xx, xy, xz, yy, yz, zz, mx, my, mz, m = (t[i] for i in range(10))
        tr = 0.5 * (xx + yy + zz)
        jm = cp.bmat(
            [
                [tr - xx, -xy, -xz, mx],
                [-xy, tr - yy, -yz, my],
                [-xz, -yz, tr - zz, mz],
                [mx, my, mz, m],
            ]
        )
        constraints += [0.5 * (jm + jm.T) >> 0, m >= min_mass]
    names = robot.parameter_names
    for k in range(10 * nj, p):
        if names[k].startswith(("FV", "FC", "IA")):
            constraints.append(theta[k] >= 0)
    problem = cp.Problem(cp.Minimize(objective), constraints)
    try:
        problem.solve(solver=cp.CLARABEL)
    except cp.SolverError as exc:
        raise ParameterError(f"The consistent-parameter SDP failed: {exc}") from exc
    if theta.value is None or problem.status not in ("optimal", "optimal_inaccurate"):
        raise ParameterError(
            f"No physically consistent parameters found (solver: {problem.status})."
        )
    th = np.asarray(theta.value, dtype=float)
    beta = kmat @ th
    d = sqrt_info @ (beta - beta_hat)
    cost_increase = float(d @ d) / max(ls_cost, 1e-300)
    plain = _plain_problems(robot, beta_hat, np.asarray(result.std))
    # A cost increase means no physical theta reproduces beta_hat: name what had to move.
    if float(d @ d) > 1e-6 * max(ls_cost, 1e-12 * tss):
        worst = np.argsort(-np.abs(d))[:3]
        plain.append(
            "no physical link parameters reproduce the base parameters; the largest changes: "
            + ", ".join(
                f"{robot.base_parameter_names[i]} {beta_hat[i]:.4g} -> {beta[i]:.4g}" for i in worst
            )
        )
    if warn and plain:
        warnings.warn(
            "The plain LS estimate is not physical: " + "; ".join(plain) + ".",
            RplikWarning,
            stacklevel=2,
        )
    return ConsistentFit(
        theta=th,
        beta=beta,
        robot=robot.with_parameters(th),
        cost_increase=cost_increase,
        plain_problems=plain,
        status=str(problem.status),
    )
