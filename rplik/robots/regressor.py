r"""The rigid-body regressor of a serial (or tree) robot, vectorised over time.

Newton-Euler in each joint frame, for all samples at once: the forward pass gives every
body's spatial velocity ``v = (v_O, omega)`` and acceleration ``a = (a_O, alpha)`` (gravity
enters as a base acceleration), the body regressor gives the wrench linear in the body's
ten standard parameters, and the backward pass projects each wrench on the axes of the
joints that carry it. With ``a~ = a_O + omega x v_O`` (the classical acceleration of the
frame origin) the wrench about the origin is

.. math::

    f &= m\,\tilde a + ([\alpha]_\times + [\omega]_\times^2)\,h \\
    n &= I_O \alpha + \omega \times I_O \omega + h \times \tilde a

with ``h = m c`` (first moment) and ``I_O`` the inertia about the frame origin. This is the
regressor Pinocchio's ``computeJointTorqueRegressor`` computes one sample at a time; here
one call covers a whole trajectory (see ``benchmarks/bench_robot.py``).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

__all__ = ["LINK_PARAMETER_NAMES", "Chain", "joint_transforms", "rigid_regressor"]

#: The ten standard parameters of a link, about its joint-frame origin (kg·m², kg·m, kg).
LINK_PARAMETER_NAMES = ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M")


class Chain(NamedTuple):
    """Kinematic data of a robot with one-degree-of-freedom joints (0-based indices).

    Attributes
    ----------
    parents : tuple of int
        Parent joint of each joint, ``-1`` for the base.
    rotations : numpy.ndarray, shape (nj, 3, 3)
        Rotation of each joint frame in its parent's frame at ``q = 0``.
    translations : numpy.ndarray, shape (nj, 3)
        Origin of each joint frame in its parent's frame, m.
    axes : numpy.ndarray, shape (nj, 3)
        Unit joint axis in the joint frame.
    revolute : numpy.ndarray of bool, shape (nj,)
        True for a revolute joint, False for a prismatic one.
    gravity : numpy.ndarray, shape (3,)
        Gravity in the base frame, m/s² (e.g. ``[0, 0, -9.81]``).
    """

    parents: tuple[int, ...]
    rotations: NDArray[np.float64]
    translations: NDArray[np.float64]
    axes: NDArray[np.float64]
    revolute: NDArray[np.bool_]
    gravity: NDArray[np.float64]


def _axis_rotation(axis: NDArray[np.float64], angle: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rodrigues: rotations ``(n, 3, 3)`` by ``angle (n,)`` about the unit ``axis (3,)``."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    return np.eye(3) + s * k + (1.0 - c) * (k @ k)


def joint_transforms(
    chain: Chain, q: NDArray[np.float64]
) -> tuple[list[NDArray[np.float64]], list[NDArray[np.float64]]]:
    """Pose of each joint frame in its parent's, per sample: rotations ``(n, 3, 3)``, origins ``(n, 3)``."""
    rots, trans = [], []
    n = q.shape[0]
    for j in range(len(chain.parents)):
        r0, p0, u = chain.rotations[j], chain.translations[j], chain.axes[j]
        if chain.revolute[j]:
            rots.append(r0 @ _axis_rotation(u, q[:, j]))
            trans.append(np.broadcast_to(p0, (n, 3)))
        else:
            rots.append(np.broadcast_to(r0, (n, 3, 3)))
            trans.append(p0 + q[:, j, None] * (r0 @ u))
    return rots, trans


def _mv(r: NDArray[np.float64], x: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.einsum("nij,nj->ni", r, x)


def _mtv(r: NDArray[np.float64], x: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.einsum("nji,nj->ni", r, x)


def _skew(w: NDArray[np.float64]) -> NDArray[np.float64]:
    z = np.zeros(w.shape[0])
    return np.stack(
        [
            np.stack([z, -w[:, 2], w[:, 1]], -1),
            np.stack([w[:, 2], z, -w[:, 0]], -1),
            np.stack([-w[:, 1], w[:, 0], z], -1),
        ],
        1,
    )


def _body_regressor(
    lin: NDArray[np.float64],
    ang: NDArray[np.float64],
    alin: NDArray[np.float64],
    aang: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Wrench regressor ``(n, 6, 10)`` (force rows, then moment rows) of one body."""
    n = lin.shape[0]
    out = np.zeros((n, 6, 10))
    acc = alin + np.cross(ang, lin)
    w, al = ang, aang
    sw = _skew(w)
    out[:, :3, 6:9] = _skew(al) + sw @ sw
    out[:, 3:, 6:9] = -_skew(acc)
    out[:, :3, 9] = acc
    # I_O w as columns XX, XY, XZ, YY, YZ, ZZ, applied to alpha and to w (then w x).
    for vec, target in ((al, None), (w, sw)):
        cols = np.zeros((n, 3, 6))
        cols[:, 0, 0] = vec[:, 0]
        cols[:, 0, 1], cols[:, 1, 1] = vec[:, 1], vec[:, 0]
        cols[:, 0, 2], cols[:, 2, 2] = vec[:, 2], vec[:, 0]
        cols[:, 1, 3] = vec[:, 1]
        cols[:, 1, 4], cols[:, 2, 4] = vec[:, 2], vec[:, 1]
        cols[:, 2, 5] = vec[:, 2]
        out[:, 3:, :6] += cols if target is None else target @ cols
    return out


def rigid_regressor(
    chain: Chain, q: NDArray[np.float64], qd: NDArray[np.float64], qdd: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Rigid-body regressor ``(n, nj, 10 nj)``: joint torques = ``Y @ link parameters``.

    Parameters
    ----------
    chain : Chain
        The robot's kinematic data.
    q, qd, qdd : numpy.ndarray, shape (n, nj)
        Joint positions (rad, m), velocities and accelerations.

    Returns
    -------
    numpy.ndarray
        ``Y[k, i, 10 j + c]`` is the torque (N·m) or force (N) on joint ``i`` per unit of
        parameter :data:`LINK_PARAMETER_NAMES` ``[c]`` of link ``j`` at sample ``k``.
    """
    n, nj = q.shape
    rots, trans = joint_transforms(chain, q)
    lin, ang, alin, aang = [], [], [], []
    zero = np.zeros((n, 3))
    for j in range(nj):
        parent = chain.parents[j]
        r, p = rots[j], trans[j]
        if parent < 0:
            v_l, v_a = zero, zero
            a_l, a_a = np.broadcast_to(-chain.gravity, (n, 3)), zero
        else:
            v_l, v_a, a_l, a_a = lin[parent], ang[parent], alin[parent], aang[parent]
        # Parent motion seen in this frame.
        w = _mtv(r, v_a)
        v = _mtv(r, v_l + np.cross(v_a, p))
        dw = _mtv(r, a_a)
        dv = _mtv(r, a_l + np.cross(a_a, p))
        u = chain.axes[j]
        s_qd, s_qdd = qd[:, j, None] * u, qdd[:, j, None] * u
        if chain.revolute[j]:
            # a += S qdd + v x (S qd), S = (0, u)
            dv = dv + np.cross(v, s_qd)
            dw = dw + s_qdd + np.cross(w, s_qd)
            w = w + s_qd
        else:
            dv = dv + s_qdd + np.cross(w, s_qd)
            v = v + s_qd
        lin.append(v)
        ang.append(w)
        alin.append(dv)
        aang.append(dw)
    y = np.zeros((n, nj, 10 * nj))
    for j in range(nj):
        f = _body_regressor(lin[j], ang[j], alin[j], aang[j])
        k = j
        while k >= 0:
            u = chain.axes[k]
            block = f[:, 3:, :] if chain.revolute[k] else f[:, :3, :]
            y[:, k, 10 * j : 10 * j + 10] = np.einsum("i,nic->nc", u, block)
            parent = chain.parents[k]
            if parent < 0:
                break
            r, p = rots[k], trans[k]
            force = np.einsum("nij,njc->nic", r, f[:, :3, :])
            moment = np.einsum("nij,njc->nic", r, f[:, 3:, :]) + np.cross(
                p[:, :, None], force, axis=1
            )
            f = np.concatenate([force, moment], axis=1)
            k = parent
    return y
