r"""Closed-form starting frames: the base, tool, markers and planes before any joint error.

A calibration starts from the nominal joints and frames that fit the data in closed form,
so that the iterations only refine them:

* poses ``M_k = B F_k X`` (a camera or tracker seeing the tool frame): the robot-world /
  hand-eye problem. The rotations solve the linear system ``R_Mk Z - Y R_Fk = 0`` in
  ``(Y, Z) = (R_B, R_X^T)`` (the null vector of the stacked Kronecker form, projected on
  SO(3)), the translations a linear least-squares problem; with one frame known the other is
  the average of ``B^-1 M_k F_k^-1`` or ``F_k^-1 B^-1 M_k`` projected on SE(3).
* marker points ``P_km = B F_k m_m``: alternately the base by Kabsch's SVD registration and
  the markers by linear least squares, from the markers' nominal positions.
* planes: the plane through each plane's contact points (SVD of the centred points).

Here ``F_k`` is the nominal model's tool frame; every function returns frames to put in a
new :class:`~rplik.calibration.model.CalibrationModel` (its nominal values).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from rplik.calibration.measurements import Measurements
from rplik.calibration.model import CalibrationModel

__all__ = ["Frames", "kabsch", "project_rotation", "register_frames"]


@dataclass(frozen=True)
class Frames:
    """The frames of a calibration model: where a calibration starts from.

    Attributes
    ----------
    base : numpy.ndarray, shape (4, 4)
        The robot base in the measurement frame.
    tool : numpy.ndarray, shape (4, 4)
        The tool frame in the last joint's frame.
    markers : numpy.ndarray, shape (m, 3)
        Marker points in the tool frame, m.
    planes : numpy.ndarray, shape (k, 4)
        Planes ``[nx, ny, nz, d]`` (``n . p = d``, m) in the measurement frame.

    Examples
    --------
    >>> import numpy as np
    >>> Frames(np.eye(4), np.eye(4), np.zeros((1, 3)), np.zeros((0, 4))).markers.shape
    (1, 3)
    """

    base: NDArray[np.float64]
    tool: NDArray[np.float64]
    markers: NDArray[np.float64]
    planes: NDArray[np.float64]


def project_rotation(m: NDArray[np.float64]) -> NDArray[np.float64]:
    """The rotation nearest to a 3x3 matrix (SVD), ``det = +1``.

    Examples
    --------
    >>> import numpy as np
    >>> bool(np.allclose(project_rotation(2 * np.eye(3)), np.eye(3)))
    True
    """
    u, _, vt = np.linalg.svd(m)
    d = np.sign(np.linalg.det(u @ vt))
    return u @ np.diag([1.0, 1.0, d]) @ vt


def kabsch(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """The rigid transform ``T`` (4x4) minimising ``sum |T a_i - b_i|^2`` over points ``(k, 3)``.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.eye(3); b = a + [1.0, 2.0, 3.0]
    >>> kabsch(a, b)[:3, 3].round(12).tolist()
    [1.0, 2.0, 3.0]
    """
    ca, cb = a.mean(axis=0), b.mean(axis=0)
    r = project_rotation((b - cb).T @ (a - ca))
    out = np.eye(4)
    out[:3, :3] = r
    out[:3, 3] = cb - r @ ca
    return out


def _average_pose(ts: NDArray[np.float64]) -> NDArray[np.float64]:
    out = np.eye(4)
    out[:3, :3] = project_rotation(ts[:, :3, :3].sum(axis=0))
    out[:3, 3] = ts[:, :3, 3].mean(axis=0)
    return out


def _hand_eye(m: NDArray[np.float64], f: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    """``B, X`` with ``m_k = B f_k X`` (rotation null space, then translations)."""
    n = m.shape[0]
    eye = np.eye(3)
    rows = []
    for k in range(n):
        rows.append(np.hstack([np.kron(eye, m[k, :3, :3]), -np.kron(f[k, :3, :3].T, eye)]))
    a = np.vstack(rows)
    _, _, vt = np.linalg.svd(a)
    v = vt[-1]
    z = v[:9].reshape(3, 3, order="F")
    y = v[9:].reshape(3, 3, order="F")
    scale = np.cbrt(np.linalg.det(y))
    z, y = project_rotation(z / scale), project_rotation(y / scale)
    lhs = np.vstack([np.hstack([m[k, :3, :3], -eye]) for k in range(n)])
    rhs = np.concatenate([y @ f[k, :3, 3] - m[k, :3, 3] for k in range(n)])
    sol, *_ = np.linalg.lstsq(lhs, rhs, rcond=None)
    xinv = np.eye(4)
    xinv[:3, :3], xinv[:3, 3] = z, sol[:3]
    base = np.eye(4)
    base[:3, :3], base[:3, 3] = y, sol[3:]
    return base, np.linalg.inv(xinv)


def register_frames(
    model: CalibrationModel,
    meas: Measurements,
    *,
    base: bool = True,
    tool: bool = True,
    markers: bool = True,
    planes: bool = True,
    iterations: int = 50,
) -> Frames:
    """Frames that fit ``meas`` with the nominal joints (the unknown ones only).

    Parameters
    ----------
    model : CalibrationModel
        The nominal model (its frames are the starting point and the known values).
    meas : Measurements
        The data.
    base, tool, markers, planes : bool
        Which frames are unknown (the others keep the model's nominal values).
    iterations : int, default 50
        Rounds of the alternating base / marker registration.

    Returns
    -------
    Frames

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.calibration import CalibrationModel, Measurements
    >>> ur10 = SerialManipulator.from_urdf("ur10")
    >>> model = CalibrationModel(ur10)
    >>> q = np.random.default_rng(0).uniform(-2, 2, (10, 6))
    >>> shift = np.eye(4); shift[:3, 3] = [0.1, -0.2, 0.9]
    >>> poses = shift @ model.tool_pose(np.zeros(len(model.names)), q)
    >>> meas = Measurements(q, ur10.joint_names, positions=poses[:, None, :3, 3],
    ...                     rotations=poses[:, :3, :3])
    >>> register_frames(model, meas).base[:3, 3].round(9).tolist()
    [0.1, -0.2, 0.9]
    """
    zero = np.zeros(len(model.names))
    values = model.nominal
    placements = model.placements(zero)
    b0, t0 = placements["base"], placements["tool"]
    mk = placements["markers"].copy()
    tool_w = model.tool_pose(zero, meas.q)  # B0 F_k T0
    chain = np.einsum("ab,nbc,cd->nad", np.linalg.inv(b0), tool_w, np.linalg.inv(t0))
    b, t = b0.copy(), t0.copy()
    if meas.rotations is not None and meas.positions is not None:
        mpose = np.tile(np.eye(4), (meas.n_poses, 1, 1))
        mpose[:, :3, :3] = meas.rotations
        mpose[:, :3, 3] = meas.positions[:, 0]
        if base and tool:
            b, t = _hand_eye(mpose, chain)
        elif base:
            b = _average_pose(mpose @ np.linalg.inv(chain @ t0))
        elif tool:
            t = _average_pose(np.linalg.inv(b0 @ chain) @ mpose)
    elif meas.positions is not None and (base or markers):
        seen = ~np.isnan(meas.positions).any(axis=2)
        ftool = chain @ t0
        for _ in range(iterations if (base and markers) else 1):
            if base:
                pred = np.einsum("nab,mb->nma", ftool[:, :3, :3], mk) + ftool[:, None, :3, 3]
                b = kabsch(pred[seen], meas.positions[seen])
            if markers:
                world = b @ ftool
                for i in range(meas.positions.shape[1]):
                    rows = seen[:, i]
                    lhs = world[rows, :3, :3].reshape(-1, 3)
                    rhs = (meas.positions[rows, i] - world[rows, :3, 3]).reshape(-1)
                    mk[i], *_ = np.linalg.lstsq(lhs, rhs, rcond=None)
    pl = np.column_stack([model.plane_normals, values[model.plane_parameters[:, 2]]])
    if planes and meas.planes is not None and model.n_planes:
        tmp = CalibrationModel(model.robot, convention=model.convention, base=b, tool=t, markers=mk)
        pts = tmp.marker_points(np.zeros(len(tmp.names)), meas.q)[:, meas.plane_marker]
        for i in range(model.n_planes):
            on = pts[meas.planes == i]
            if len(on) < 3:
                continue
            c = on.mean(axis=0)
            normal = np.linalg.svd(on - c)[2][-1]
            if normal @ pl[i, :3] < 0:
                normal = -normal
            pl[i] = [*normal, float(normal @ c)]
    return Frames(b, t, mk, pl)
