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
    return np.matmul(r, x[:, :, None])[:, :, 0]


def _mtv(r: NDArray[np.float64], x: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.matmul(x[:, None, :], r)[:, 0, :]


def _cross(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Row-wise ``a x b`` of ``(n, 3)`` arrays (faster than numpy.cross for small rows)."""
    a0, a1, a2 = a[:, 0], a[:, 1], a[:, 2]
    b0, b1, b2 = b[:, 0], b[:, 1], b[:, 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=1)


def _body_regressor(
    lin: NDArray[np.float64],
    ang: NDArray[np.float64],
    alin: NDArray[np.float64],
    aang: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Wrench regressor ``(n, 6, 10)`` (force rows, then moment rows) of one body."""
    n = lin.shape[0]
    out = np.zeros((n, 6, 10))
    acc = alin + _cross(ang, lin)
    w0, w1, w2 = ang[:, 0], ang[:, 1], ang[:, 2]
    a0, a1, a2 = aang[:, 0], aang[:, 1], aang[:, 2]
    # f = m acc + ([alpha]x + [w]x[w]x) h
    out[:, :3, 9] = acc
    out[:, 0, 6], out[:, 0, 7], out[:, 0, 8] = -(w1 * w1 + w2 * w2), w0 * w1 - a2, w0 * w2 + a1
    out[:, 1, 6], out[:, 1, 7], out[:, 1, 8] = w0 * w1 + a2, -(w0 * w0 + w2 * w2), w1 * w2 - a0
    out[:, 2, 6], out[:, 2, 7], out[:, 2, 8] = w0 * w2 - a1, w1 * w2 + a0, -(w0 * w0 + w1 * w1)
    # n = h x acc = -[acc]x h
    c0, c1, c2 = acc[:, 0], acc[:, 1], acc[:, 2]
    out[:, 3, 7], out[:, 3, 8] = c2, -c1
    out[:, 4, 6], out[:, 4, 8] = -c2, c0
    out[:, 5, 6], out[:, 5, 7] = c1, -c0
    # n += I_O alpha + w x (I_O w), columns XX, XY, XZ, YY, YZ, ZZ
    # I w = [XX w0 + XY w1 + XZ w2, XY w0 + YY w1 + YZ w2, XZ w0 + YZ w1 + ZZ w2]
    # w x (I w): row 0 = w1 (I w)_2 - w2 (I w)_1, row 1 = w2 (I w)_0 - w0 (I w)_2,
    # row 2 = w0 (I w)_1 - w1 (I w)_0.
    out[:, 3, 0], out[:, 3, 1], out[:, 3, 2] = a0, a1 - w0 * w2, a2 + w0 * w1
    out[:, 3, 3], out[:, 3, 4], out[:, 3, 5] = -w1 * w2, w1 * w1 - w2 * w2, w1 * w2
    out[:, 4, 0], out[:, 4, 1], out[:, 4, 2] = w0 * w2, a0 + w1 * w2, w2 * w2 - w0 * w0
    out[:, 4, 3], out[:, 4, 4], out[:, 4, 5] = a1, a2 - w0 * w1, -w0 * w2
    out[:, 5, 0], out[:, 5, 1], out[:, 5, 2] = -w0 * w1, w0 * w0 - w1 * w1, a0 - w1 * w2
    out[:, 5, 3], out[:, 5, 4], out[:, 5, 5] = w0 * w1, a1 + w0 * w2, a2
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

    Notes
    -----
    The backward pass is done in the base frame: each body's wrench regressor is expressed
    about the base origin, and joint ``i`` takes ``s_i . W_j`` for every body ``j`` it
    carries, with the Plücker axis ``s_i = (o_i x z_i, z_i)`` (revolute) or ``(z_i, 0)``
    (prismatic) of its world axis ``z_i`` through its origin ``o_i``.
    """
    n, nj = q.shape
    rots, trans = joint_transforms(chain, q)
    zero = np.zeros((n, 3))
    walls = np.empty((n, 6, 10 * nj))
    plucker = np.empty((n, nj, 6))
    lin: list[NDArray[np.float64]] = []
    ang: list[NDArray[np.float64]] = []
    alin: list[NDArray[np.float64]] = []
    aang: list[NDArray[np.float64]] = []
    rw: list[NDArray[np.float64]] = []
    ow: list[NDArray[np.float64]] = []
    for j in range(nj):
        parent = chain.parents[j]
        r, p = rots[j], trans[j]
        if parent < 0:
            v_l, v_a = zero, zero
            a_l, a_a = np.broadcast_to(-chain.gravity, (n, 3)), zero
            r_w, o_w = np.array(r), np.array(p)
        else:
            v_l, v_a, a_l, a_a = lin[parent], ang[parent], alin[parent], aang[parent]
            r_w = np.matmul(rw[parent], r)
            o_w = ow[parent] + _mv(rw[parent], p)
        # Parent motion seen in this frame.
        w = _mtv(r, v_a)
        v = _mtv(r, v_l + _cross(v_a, p))
        dw = _mtv(r, a_a)
        dv = _mtv(r, a_l + _cross(a_a, p))
        u = chain.axes[j]
        s_qd, s_qdd = qd[:, j, None] * u, qdd[:, j, None] * u
        z = _mv(r_w, np.broadcast_to(u, (n, 3)))
        if chain.revolute[j]:
            # a += S qdd + v x (S qd), S = (0, u)
            dv = dv + _cross(v, s_qd)
            dw = dw + s_qdd + _cross(w, s_qd)
            w = w + s_qd
            plucker[:, j, :3], plucker[:, j, 3:] = _cross(o_w, z), z
        else:
            dv = dv + s_qdd + _cross(w, s_qd)
            v = v + s_qd
            plucker[:, j, :3], plucker[:, j, 3:] = z, 0.0
        lin.append(v)
        ang.append(w)
        alin.append(dv)
        aang.append(dw)
        rw.append(r_w)
        ow.append(o_w)
        f = _body_regressor(v, w, dv, dw)
        force = np.matmul(r_w, f[:, :3, :])
        moment = np.matmul(r_w, f[:, 3:, :])
        o = o_w[:, :, None]
        moment[:, 0] += o[:, 1] * force[:, 2] - o[:, 2] * force[:, 1]
        moment[:, 1] += o[:, 2] * force[:, 0] - o[:, 0] * force[:, 2]
        moment[:, 2] += o[:, 0] * force[:, 1] - o[:, 1] * force[:, 0]
        walls[:, :3, 10 * j : 10 * j + 10] = force
        walls[:, 3:, 10 * j : 10 * j + 10] = moment
    carries = np.zeros((nj, nj))
    for j in range(nj):
        k = j
        while k >= 0:
            carries[k, j] = 1.0
            k = chain.parents[k]
    y = np.matmul(plucker, walls)
    y *= np.repeat(carries, 10, axis=1)
    return y
