"""Kinematics of the RPP cylindrical arm: pure functions of the joint values.

Joint vector ``q = [theta1, d2, d3]`` (rad, m, m). Standard DH chain:

==== ====== ========= ============ ========
link a_i    alpha_i   d_i          theta_i
==== ====== ========= ============ ========
1    0      0         h            theta1
2    a2     -pi/2     d2           0
3    0      0         d3 + b       0
==== ====== ========= ============ ========

with base height ``h = 0.245`` m and two geometries from the paper
(see ``docs/paper-errata.md``):

* ``"paper"`` (Eq. 4-5): ``a2 = 0``, offset ``b = 0.35`` m on joint 3;
* ``"table2"`` (Table 2 as printed): ``a2 = 0.11`` m, ``b = 0``.

The tip is ``p = [a2 c1 - r s1, a2 s1 + r c1, h + d2]`` with ``r = d3 + b``.
All functions take ``(n, 3)`` arrays; :class:`rplik.CylindricalManipulator`
wraps them for single configurations.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from rplik._validation import check_choice
from rplik.exceptions import WorkspaceError

__all__ = [
    "GEOMETRIES",
    "Geometry",
    "fkine",
    "geometric_jacobian",
    "ikine",
    "jacobian_dot_qd",
    "linear_jacobian",
]


class Geometry(NamedTuple):
    """Kinematic constants of the arm.

    Attributes
    ----------
    a2 : float
        DH link length of link 2, m.
    d3_offset : float
        Constant offset added to the joint-3 displacement, m.
    base_height : float
        DH offset d1 of link 1, m.

    Examples
    --------
    >>> from rplik.manipulator import GEOMETRIES
    >>> GEOMETRIES["paper"]
    Geometry(a2=0.0, d3_offset=0.35, base_height=0.245)
    """

    a2: float
    d3_offset: float
    base_height: float = 0.245


#: The two geometries the paper describes.
GEOMETRIES: dict[str, Geometry] = {
    "paper": Geometry(a2=0.0, d3_offset=0.35),
    "table2": Geometry(a2=0.11, d3_offset=0.0),
}


def get_geometry(name: str) -> Geometry:
    """Look up a geometry by name, with a clear error for unknown names."""
    return GEOMETRIES[check_choice(name, "geometry", sorted(GEOMETRIES), "CylindricalManipulator")]


def fkine(q: NDArray[np.float64], geo: Geometry) -> NDArray[np.float64]:
    """Tip positions ``(n, 3)``, m, of joint values ``q`` ``(n, 3)``."""
    c, s = np.cos(q[:, 0]), np.sin(q[:, 0])
    r = q[:, 2] + geo.d3_offset
    return np.column_stack([geo.a2 * c - r * s, geo.a2 * s + r * c, geo.base_height + q[:, 1]])


def _wrap(angle: NDArray[np.float64]) -> NDArray[np.float64]:
    """Wrap angles to (-pi, pi]."""
    wrapped = np.mod(angle + np.pi, 2 * np.pi) - np.pi
    return np.where(wrapped == -np.pi, np.pi, wrapped)


def ikine(
    p: NDArray[np.float64], geo: Geometry, limits: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Closed-form inverse kinematics of tip positions ``p`` ``(n, 3)``.

    ``theta1 = atan2(py, px) - atan2(r, a2)``, ``r = sqrt(px² + py² - a2²)``,
    ``d3 = r - b``, ``d2 = pz - h``. For the paper geometry this is
    ``theta1 = atan2(-px, py)`` (the paper's Eq. 6 has the sign wrong).

    Raises
    ------
    WorkspaceError
        If a target's joint values fall outside ``limits`` (3, 2) or no real
        solution exists, naming the target's row and the offending coordinate.
    """
    px, py, pz = p[:, 0], p[:, 1], p[:, 2]
    rho2 = px**2 + py**2
    # Targets a rounding error inside the a2 circle (d3 + b = 0 in Table 2) are on it.
    reachable = rho2 >= geo.a2**2 - 1e-12
    if not np.all(reachable):
        i = int(np.flatnonzero(~reachable)[0])
        raise WorkspaceError(
            f"Target row {i}: the horizontal radius sqrt(px² + py²) = {np.sqrt(rho2[i]):.6g} m "
            f"is below a2 = {geo.a2:g} m; no joint values reach it."
        )
    r = np.sqrt(np.maximum(rho2 - geo.a2**2, 0.0))
    theta = _wrap(np.arctan2(py, px) - np.arctan2(r, geo.a2))
    q = np.column_stack([theta, pz - geo.base_height, r - geo.d3_offset])
    _check_limits(q, p, limits)
    return q


_COORDINATE = ("theta1 from (px, py)", "d2 from pz", "d3 from the radius sqrt(px² + py²)")
_UNIT = ("rad", "m", "m")


def _check_limits(q: NDArray[np.float64], p: NDArray[np.float64], limits: NDArray) -> None:
    # A tolerance of a few ulps keeps targets computed by fkine at a limit inside it.
    tol = 1e-12
    low = q < limits[:, 0] - tol
    high = q > limits[:, 1] + tol
    bad = low | high
    if not bad.any():
        return
    row, joint = (int(v) for v in np.argwhere(bad)[0])
    coordinate = ("px, py", "pz", "px, py")[joint]
    value = p[row, 2] if joint == 1 else p[row, :2].tolist()
    raise WorkspaceError(
        f"Target row {row} ({coordinate} = {value}) is outside the workspace: it needs "
        f"{_COORDINATE[joint]} = {q[row, joint]:.6g} {_UNIT[joint]}, outside the joint-{joint + 1} "
        f"limits [{limits[joint, 0]:.6g}, {limits[joint, 1]:.6g}] {_UNIT[joint]}. "
        f"{int(bad.any(axis=1).sum())} of {len(q)} target(s) are outside."
    )


def linear_jacobian(q: NDArray[np.float64], geo: Geometry) -> NDArray[np.float64]:
    """Linear-velocity Jacobians ``(n, 3, 3)``: ``p_dot = J(q) q_dot``.

    Column 1 ``[-a2 s1 - r c1, a2 c1 - r s1, 0]``, column 2 ``[0, 0, 1]``,
    column 3 ``[-s1, c1, 0]`` (the paper's Eq. 12-13 have its sign wrong).
    """
    n = q.shape[0]
    c, s = np.cos(q[:, 0]), np.sin(q[:, 0])
    r = q[:, 2] + geo.d3_offset
    jac = np.zeros((n, 3, 3))
    jac[:, 0, 0] = -geo.a2 * s - r * c
    jac[:, 1, 0] = geo.a2 * c - r * s
    jac[:, 2, 1] = 1.0
    jac[:, 0, 2] = -s
    jac[:, 1, 2] = c
    return jac


def geometric_jacobian(q: NDArray[np.float64], geo: Geometry) -> NDArray[np.float64]:
    """Geometric Jacobians ``(n, 6, 3)``: ``[v; omega] = J(q) q_dot``, in the base frame."""
    jac = np.zeros((q.shape[0], 6, 3))
    jac[:, :3, :] = linear_jacobian(q, geo)
    jac[:, 5, 0] = 1.0  # joint 1 rotates about z0; the prismatic joints add no rotation
    return jac


def jacobian_dot_qd(
    q: NDArray[np.float64], qd: NDArray[np.float64], geo: Geometry
) -> NDArray[np.float64]:
    """The velocity-product term ``dJ/dt qd`` ``(n, 3)`` of ``p_ddot = J qdd + dJ/dt qd``."""
    c, s = np.cos(q[:, 0]), np.sin(q[:, 0])
    r = q[:, 2] + geo.d3_offset
    th_d, d3_d = qd[:, 0], qd[:, 2]
    return np.column_stack(
        [
            th_d**2 * (-geo.a2 * c + r * s) - 2 * th_d * d3_d * c,
            th_d**2 * (-geo.a2 * s - r * c) - 2 * th_d * d3_d * s,
            np.zeros_like(th_d),
        ]
    )
