r"""The objective of a calibration: weighted residuals against measurements, and their Jacobian.

Three kinds of rows, each divided by its type's standard deviation (``sigma``):

* position, 3 per seen marker: ``p_model - p_measured`` (m);
* orientation, 3 per pose: ``log(R_measuredᵀ R_model)`` (rad, in the tool frame), whose
  Jacobian is ``Jlog3 R_modelᵀ ω`` (Pinocchio's ``log3`` and ``Jlog3``) for a world
  rotation ``ω`` of the tool;
* plane, 1 per contact: ``nᵀ p_model - d`` (m).

Rows come pose by pose (the order a recursive estimator reads them in).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik.calibration.measurements import Measurements
from rplik.calibration.model import CalibrationModel
from rplik.exceptions import ParameterError

__all__ = ["DEFAULT_SIGMA", "KINDS", "Residuals", "check_sigma", "pose_errors", "residuals"]

#: Row kinds, in the order of :attr:`Residuals.kind`'s codes.
KINDS: tuple[str, ...] = ("position", "orientation", "plane")

#: Default standard deviation of each kind (m, rad, m): 1 mm, 1 mrad, 1 mm.
DEFAULT_SIGMA: dict[str, float] = {"position": 1e-3, "orientation": 1e-3, "plane": 1e-3}


@dataclass(frozen=True)
class Residuals:
    """Stacked, weighted residuals.

    Attributes
    ----------
    r : numpy.ndarray, shape (N,)
        Residuals divided by their kind's sigma (dimensionless).
    J : numpy.ndarray, shape (N, p) or None
        ``d r / d delta`` (per unit of each parameter).
    pose : numpy.ndarray of int, shape (N,)
        The pose (row of the measurements) of each residual.
    kind : numpy.ndarray of int, shape (N,)
        Index into :data:`KINDS`.
    """

    r: NDArray[np.float64]
    J: NDArray[np.float64] | None
    pose: NDArray[np.intp]
    kind: NDArray[np.intp]


def check_sigma(sigma: Mapping[str, float] | None, owner: str) -> dict[str, float]:
    """:data:`DEFAULT_SIGMA` updated by ``sigma``, each value checked positive."""
    out = dict(DEFAULT_SIGMA)
    for key, value in dict(sigma or {}).items():
        if key not in KINDS:
            raise ParameterError(
                f"The 'sigma' parameter of {owner} takes the keys {', '.join(KINDS)}. Got {key!r}."
            )
        v = float(value)
        if not (v > 0 and np.isfinite(v)):
            raise ParameterError(
                f"The 'sigma' parameter of {owner} must be positive: {key} = {value!r}."
            )
        out[key] = v
    return out


def residuals(
    model: CalibrationModel,
    meas: Measurements,
    delta: ArrayLike,
    sigma: Mapping[str, float] | None = None,
    *,
    jacobian: bool = True,
) -> Residuals:
    """Weighted residuals (and Jacobian) of ``model`` at ``delta`` against ``meas``.

    Parameters
    ----------
    model : CalibrationModel
        The model.
    meas : Measurements
        The poses and what was measured.
    delta : array_like, shape (p,)
        Errors from the model's nominal values.
    sigma : mapping, optional
        Standard deviation per kind (:data:`DEFAULT_SIGMA` for the others).
    jacobian : bool, default True
        Also compute ``J``.

    Returns
    -------
    Residuals

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.calibration import CalibrationModel, simulate_measurements
    >>> model = CalibrationModel(SerialManipulator.from_urdf("ur10"))
    >>> zero = np.zeros(len(model.names))
    >>> meas = simulate_measurements(model, zero, np.zeros((2, 6)))
    >>> shifted = zero.copy(); shifted[model.index("base.x")] = 1e-3  # 1 mm
    >>> res = residuals(model, meas, shifted)
    >>> res.r.reshape(2, 6)[0].round(12).tolist()  # 1 mm / sigma 1 mm, pose by pose
    [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    >>> res.J.shape
    (12, 57)
    """
    import pinocchio as pin

    s = check_sigma(sigma, "residuals")
    d = np.asarray(delta, dtype=float)
    ev = model.evaluate(d, meas.q, jacobian=jacobian)
    n, p = meas.n_poses, len(model.names)
    parts_r, parts_j, parts_pose, parts_kind = [], [], [], []
    jp = ev.point_jacobian() if jacobian else None
    if meas.positions is not None:
        m = meas.positions.shape[1]
        if m > model.n_markers:
            raise ParameterError(
                f"{meas.source}: {m} markers measured but the model has {model.n_markers}."
            )
        seen = ~np.isnan(meas.positions).any(axis=2)  # (n, m)
        err = (ev.points[:, :m] - meas.positions)[seen]  # (K, 3)
        parts_r.append(err.reshape(-1) / s["position"])
        poses = np.repeat(np.nonzero(seen)[0], 3)
        parts_pose.append(poses)
        parts_kind.append(np.zeros(poses.size, dtype=np.intp))
        if jp is not None:
            parts_j.append(jp[:, :m][seen].reshape(-1, p) / s["position"])
    if meas.rotations is not None:
        rr = np.empty((n, 3))
        jr = np.empty((n, 3, p)) if jacobian else None
        world = ev.rotation_jacobian() if jacobian else None
        for k in range(n):
            rel = meas.rotations[k].T @ ev.tool[k, :3, :3]
            rr[k] = pin.log3(rel)
            if jr is not None and world is not None:
                jr[k] = np.asarray(pin.Jlog3(rel)) @ ev.tool[k, :3, :3].T @ world[k]
        parts_r.append(rr.reshape(-1) / s["orientation"])
        poses = np.repeat(np.arange(n), 3)
        parts_pose.append(poses)
        parts_kind.append(np.ones(poses.size, dtype=np.intp))
        if jr is not None:
            parts_j.append(jr.reshape(-1, p) / s["orientation"])
    if meas.planes is not None:
        k_idx = np.nonzero(meas.planes >= 0)[0]
        if meas.n_planes > model.n_planes:
            raise ParameterError(
                f"{meas.source}: {meas.n_planes} planes measured but the model has "
                f"{model.n_planes}."
            )
        mk = meas.plane_marker
        rp = np.empty(k_idx.size)
        jpl = np.zeros((k_idx.size, p)) if jacobian else None
        cache = {i: model.plane_normal_and_tangents(d, i) for i in range(model.n_planes)}
        offsets = model.nominal[model.plane_parameters[:, 2]] + d[model.plane_parameters[:, 2]]
        for row, k in enumerate(k_idx):
            i = int(meas.planes[k])
            nrm, dn_da, dn_db = cache[i]
            x = ev.points[k, mk]
            rp[row] = float(nrm @ x) - offsets[i]
            if jpl is not None and jp is not None:
                jpl[row] = nrm @ jp[k, mk]
                ia, ib, idd = model.plane_parameters[i]
                jpl[row, ia] = float(dn_da @ x)
                jpl[row, ib] = float(dn_db @ x)
                jpl[row, idd] = -1.0
        parts_r.append(rp / s["plane"])
        parts_pose.append(k_idx)
        parts_kind.append(np.full(k_idx.size, 2, dtype=np.intp))
        if jpl is not None:
            parts_j.append(jpl / s["plane"])
    pose = np.concatenate(parts_pose)
    order = np.argsort(pose, kind="stable")
    r = np.concatenate(parts_r)[order]
    J = np.concatenate(parts_j)[order] if jacobian else None
    return Residuals(r, J, pose[order], np.concatenate(parts_kind)[order])


def pose_errors(
    model: CalibrationModel, meas: Measurements, delta: ArrayLike
) -> tuple[NDArray[np.float64] | None, NDArray[np.float64] | None]:
    """Per-pose errors of ``model`` at ``delta``: positions and orientation angles.

    Parameters
    ----------
    model : CalibrationModel
        The model.
    meas : Measurements
        The poses.
    delta : array_like
        Errors from the model's nominal values.

    Returns
    -------
    position : numpy.ndarray, shape (n, m) or None
        The 3-D distance (m) between each measured marker point and the model's (NaN where
        not seen); None without positions.
    orientation : numpy.ndarray, shape (n,) or None
        The angle (rad) of ``R_measuredᵀ R_model``; None without orientations.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.calibration import CalibrationModel, simulate_measurements
    >>> model = CalibrationModel(SerialManipulator.from_urdf("ur10"))
    >>> zero = np.zeros(len(model.names))
    >>> meas = simulate_measurements(model, zero, np.zeros((1, 6)))
    >>> d = zero.copy(); d[model.index("base.z")] = 0.002
    >>> pos, ori = pose_errors(model, meas, d)
    >>> float(pos[0, 0].round(12)), float(ori[0])
    (0.002, 0.0)
    """
    import pinocchio as pin

    ev = model.evaluate(np.asarray(delta, dtype=float), meas.q, jacobian=False)
    pos = ori = None
    if meas.positions is not None:
        m = meas.positions.shape[1]
        pos = np.linalg.norm(ev.points[:, :m] - meas.positions, axis=2)
    if meas.rotations is not None:
        ori = np.array(
            [
                float(np.linalg.norm(pin.log3(meas.rotations[k].T @ ev.tool[k, :3, :3])))
                for k in range(meas.n_poses)
            ]
        )
    return pos, ori
