"""Simulated calibration data: random poses, known errors, measurement noise (all seeded).

What the tests, the tutorial and the benchmark calibrate against: a model with known errors
(:func:`random_errors` over the identifiable parameters), poses inside the joint limits
(:func:`random_configurations`) and the measurements the erroneous robot would give, with
Gaussian noise of a stated standard deviation (:func:`simulate_measurements`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik.calibration.measurements import MEASURES, Measurements
from rplik.calibration.model import CalibrationModel
from rplik.exceptions import ParameterError

__all__ = [
    "planar_configurations",
    "random_configurations",
    "random_errors",
    "simulate_measurements",
]


def random_configurations(robot: Any, n: int, seed: int = 0, margin: float = 0.1) -> NDArray:
    """``n`` joint configurations uniform inside the joint limits, ``margin`` of each range in.

    Unlimited (or wider than ``2 pi``) revolute ranges become ``[-pi, pi]``.

    Parameters
    ----------
    robot : SerialManipulator
        The robot.
    n : int
        Number of configurations.
    seed : int, default 0
        Seed.
    margin : float, default 0.1
        Share of each range kept clear at both ends.

    Returns
    -------
    numpy.ndarray, shape (n, n_joints)

    Examples
    --------
    >>> from rplik.robots import SerialManipulator
    >>> random_configurations(SerialManipulator.from_urdf("ur10"), 3).shape
    (3, 6)
    """
    lim = np.clip(np.array(robot.joint_limits, dtype=float), -1e6, 1e6)
    bad = (lim[:, 1] - lim[:, 0] > 2 * np.pi) | (lim[:, 1] <= lim[:, 0])
    lim[bad] = [-np.pi, np.pi]
    width = lim[:, 1] - lim[:, 0]
    lo, hi = lim[:, 0] + margin * width, lim[:, 1] - margin * width
    return np.random.default_rng(seed).uniform(lo, hi, size=(n, robot.n_joints))


def random_errors(
    model: CalibrationModel,
    names: Sequence[str],
    *,
    length: float = 1e-3,
    angle: float = 1e-3,
    seed: int = 0,
) -> NDArray[np.float64]:
    """Gaussian errors of the parameters ``names`` (others 0): ``length`` m, ``angle`` rad.

    Parameters
    ----------
    model : CalibrationModel
        The model.
    names : sequence of str
        The parameters to perturb (e.g. an analysis' ``kept``).
    length : float, default 1e-3
        Standard deviation of the errors in metres.
    angle : float, default 1e-3
        Standard deviation of the errors in radians.
    seed : int, default 0
        Seed.

    Returns
    -------
    numpy.ndarray, shape (p,)

    Examples
    --------
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.calibration import CalibrationModel
    >>> model = CalibrationModel(SerialManipulator.from_urdf("ur10"))
    >>> d = random_errors(model, ["base.x", "elbow_joint.offset"], seed=1)
    >>> int((d != 0).sum())
    2
    """
    rng = np.random.default_rng(seed)
    out = np.zeros(len(model.names))
    for name in names:
        i = model.index(name)
        out[i] = rng.normal(0.0, length if model.parameters[i].unit == "m" else angle)
    return out


def simulate_measurements(
    model: CalibrationModel,
    delta: ArrayLike,
    q: ArrayLike,
    measure: str = "pose",
    *,
    noise: Mapping[str, float] | None = None,
    planes: ArrayLike | None = None,
    seed: int = 0,
    source: str = "simulated",
) -> Measurements:
    """What a sensor sees of the robot ``model`` at ``delta`` in the configurations ``q``.

    Parameters
    ----------
    model : CalibrationModel
        The true robot (its nominal values plus ``delta``).
    delta : array_like, shape (p,)
        The true errors.
    q : array_like, shape (n, n_joints)
        Configurations (rad, m).
    measure : {"pose", "position", "plane"}
        ``pose``: the tool origin and orientation; ``position``: every marker point;
        ``plane``: the plane index of each pose (``planes``), the contact point being marker 1.
    noise : mapping, optional
        Standard deviation per kind: ``position`` (m, per coordinate), ``orientation`` (rad,
        a rotation vector of independent components applied in the tool frame). Default 0.
    planes : array_like of int, shape (n,), optional
        Plane index per pose for ``measure="plane"``.
    seed : int, default 0
        Seed of the noise.
    source : str, default "simulated"
        The label of the data.

    Returns
    -------
    Measurements

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.calibration import CalibrationModel
    >>> model = CalibrationModel(SerialManipulator.from_urdf("ur10"))
    >>> meas = simulate_measurements(model, np.zeros(len(model.names)), np.zeros((2, 6)),
    ...                              noise={"position": 1e-3}, seed=3)
    >>> meas.kinds, meas.positions.shape
    (('pose',), (2, 1, 3))
    """
    import pinocchio as pin

    if measure not in MEASURES:
        raise ParameterError(f"The 'measure' parameter must be one of {MEASURES}. Got {measure!r}.")
    rng = np.random.default_rng(seed)
    nz = {"position": 0.0, "orientation": 0.0, **dict(noise or {})}
    qq = np.asarray(q, dtype=float)
    ev = model.evaluate(np.asarray(delta, dtype=float), qq, jacobian=False)
    n = qq.shape[0]
    names = model.joint_names
    if measure == "plane":
        if planes is None:
            raise ParameterError("measure='plane' needs the plane index of each pose ('planes').")
        return Measurements(qq, names, planes=np.asarray(planes), source=source)
    pts = ev.points[:, :1] if measure == "pose" else ev.points
    pts = pts + rng.normal(0.0, nz["position"], size=pts.shape)
    rot = None
    if measure == "pose":
        w = rng.normal(0.0, nz["orientation"], size=(n, 3))
        rot = np.array([ev.tool[k, :3, :3] @ pin.exp3(w[k]) for k in range(n)])
    return Measurements(qq, names, positions=pts, rotations=rot, source=source)


def planar_configurations(
    model: CalibrationModel,
    delta: ArrayLike,
    q: ArrayLike,
    planes: ArrayLike,
    assignment: ArrayLike,
    *,
    joint: int = 1,
    marker: int = 0,
    iterations: int = 50,
) -> NDArray[np.float64]:
    """Move one joint of each configuration until the contact point touches its plane.

    Newton's method on ``n . p(q) - d`` in the joint ``joint`` (0-based; the next joints in
    turn where that one cannot reach the plane), the other joints fixed: the configurations
    of a probe touching planes (planar-constraint calibration).

    Parameters
    ----------
    model : CalibrationModel
        The true robot (nominal values plus ``delta``).
    delta : array_like, shape (p,)
        The true errors.
    q : array_like, shape (n, n_joints)
        Starting configurations.
    planes : array_like, shape (k, 4)
        Planes ``[nx, ny, nz, d]`` in the measurement frame (``n`` normalised here).
    assignment : array_like of int, shape (n,)
        The plane of each configuration.
    joint : int, default 1
        The joint moved first.
    marker : int, default 0
        The contact point.
    iterations : int, default 50
        Newton steps at most.

    Returns
    -------
    numpy.ndarray, shape (n, n_joints)
        The configurations, each point within 1e-13 m of its plane.

    Raises
    ------
    ParameterError
        If a configuration's point cannot reach its plane by that joint.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.calibration import CalibrationModel
    >>> model = CalibrationModel(SerialManipulator.from_urdf("ur10"))
    >>> zero = np.zeros(len(model.names))
    >>> q = planar_configurations(model, zero, np.full((2, 6), 0.3), [[0, 0, 1, 0.2]], [0, 0])
    >>> model.marker_points(zero, q)[:, 0, 2].round(12).tolist()
    [0.2, 0.2]
    """
    qq = np.array(q, dtype=float)
    pl = np.asarray(planes, dtype=float)
    normals = pl[:, :3] / np.linalg.norm(pl[:, :3], axis=1)[:, None]
    which = np.asarray(assignment, dtype=np.intp)
    d = np.asarray(delta, dtype=float)
    for k in range(qq.shape[0]):
        row = touch_plane(model, d, qq[k], normals[which[k]], pl[which[k], 3], joint, marker)
        if row is None:
            raise ParameterError(
                f"Configuration {k} cannot bring its point onto plane {which[k]} by any joint."
            )
        qq[k] = row
    return qq


def touch_plane(
    model: CalibrationModel,
    delta: NDArray[np.float64],
    q: NDArray[np.float64],
    normal: NDArray[np.float64],
    offset: float,
    joint: int = 1,
    marker: int = 0,
    iterations: int = 50,
) -> NDArray[np.float64] | None:
    """``q`` with one joint moved so that the point lies on the plane, or None if none can."""
    h = 1e-7
    nj = q.shape[0]
    for j in [joint, *[i for i in range(nj) if i != joint]]:
        row = q[None, :].astype(float).copy()
        for _ in range(iterations):
            f = float(normal @ model.marker_points(delta, row)[0, marker]) - offset
            if abs(f) < 1e-13:
                break
            bumped = row.copy()
            bumped[0, j] += h
            slope = (float(normal @ model.marker_points(delta, bumped)[0, marker]) - offset - f) / h
            if abs(slope) < 1e-9:
                break
            row[0, j] -= float(np.clip(f / slope, -0.5, 0.5))
        if abs(float(normal @ model.marker_points(delta, row)[0, marker]) - offset) <= 1e-13:
            return row[0]
    return None
