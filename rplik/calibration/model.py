r"""The kinematic error model of a serial robot: what geometric calibration estimates.

The measured frame is modelled as

.. math::

    T(q) = B \; \prod_{j=1}^{n} \big( M_j \, X_j(q_j + \delta q_j) \big) \; T_{tool},
    \qquad p_k(q) = T(q)\, m_k ,

with the base frame ``B`` (the robot base in the measurement frame), each joint's placement
``M_j`` in its parent joint's frame, the joint motion ``X_j`` (a rotation about or a
translation along the joint axis), the tool frame ``T_tool`` in the last joint's frame, and
marker points ``m_k`` in the tool frame. Every unknown is one elementary motion in this chain
(a translation along, or a rotation about, one axis of the frame it starts from), so the
nonlinear model is exact at any value and each Jacobian column is one screw:

* ``convention="origin"`` (any robot, e.g. a URDF): each placement is
  ``M_j = T(x, y, z) Rz(rz) Ry(ry) Rx(rx) R0_j`` -- the origin ``x, y, z`` in the parent frame
  (m; nominal: the URDF's) and a rotation about the parent frame's axes (rad; nominal 0)
  before the nominal rotation ``R0_j`` -- plus a joint offset ``offset`` (rad or m) added
  to ``q_j``. Parameters ``<joint>.x .y .z .rx .ry .rz .offset``.
* ``convention="dh"`` (a robot from :meth:`SerialManipulator.from_dh`): the table's own
  ``a, alpha, d, theta`` (m, rad) per row, standard or modified; ``theta`` of a revolute row
  and ``d`` of a prismatic row are its joint offset. Parameters ``<joint>.a .alpha .d .theta``.
* the base, tool frames: ``base.x ... base.rz``, ``tool.x ... tool.rz`` as in ``"origin"``;
  markers ``marker<k>.x .y .z`` (m, in the tool frame); planes of planar constraints
  ``plane<k>.a .b`` (tilts of the unit normal, rad) and ``plane<k>.d`` (offset, m).

The forward kinematics runs on Pinocchio (``forwardKinematics`` on a copy of the robot's
model whose joint placements are the calibrated ones); the Jacobian columns are the screws of
the factors at the frames Pinocchio returns (:meth:`CalibrationModel.evaluate`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array
from rplik.calibration._factors import (
    KINDS,
    Factor,
    elementary,
    frame_factors,
    rotation_about,
    segment_frames,
)
from rplik.exceptions import ParameterError, ShapeError

__all__ = ["GROUPS", "CalibrationModel", "Evaluation", "Parameter"]

#: Parameter groups, in the order the identifiability analysis prefers them when two
#: parameters have the same effect (:func:`rplik.calibration.identifiable_parameters`).
GROUPS: tuple[str, ...] = ("offset", "base", "marker", "tool", "plane", "joint")

_FRAME_NAMES = ("x", "y", "z", "rx", "ry", "rz")


@dataclass(frozen=True)
class Parameter:
    """One calibration parameter.

    Attributes
    ----------
    name : str
        E.g. ``"elbow_joint.offset"``, ``"base.x"``, ``"marker1.z"``.
    group : str
        One of :data:`GROUPS`.
    unit : str
        ``"m"`` or ``"rad"``.
    nominal : float
        Its value in the nominal model (the URDF's, the DH table's, the frames given), in
        ``unit``. A calibration estimates the error: the calibrated value is
        ``nominal + error``.

    Examples
    --------
    >>> Parameter("base.x", "base", "m", 0.0).unit
    'm'
    """

    name: str
    group: str
    unit: str
    nominal: float


@dataclass(frozen=True)
class Evaluation:
    """The model at one parameter value, over ``n`` joint configurations.

    Attributes
    ----------
    tool : numpy.ndarray, shape (n, 4, 4)
        The tool frame in the measurement frame.
    points : numpy.ndarray, shape (n, n_markers, 3)
        The marker points in the measurement frame, m.
    axes : numpy.ndarray, shape (n, p, 3) or None
        For each parameter, the unit direction (translation) or rotation axis of its motion
        in the measurement frame (None when no Jacobian was asked for).
    origins : numpy.ndarray, shape (n, p, 3) or None
        A point on each rotation axis, m (unused for translations).
    rotational : numpy.ndarray of bool, shape (p,)
        Which parameters are rotations.
    marker_of : numpy.ndarray of int, shape (p,)
        For a marker parameter, its marker's index (it moves that point only); -1 otherwise.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.calibration import CalibrationModel
    >>> model = CalibrationModel(SerialManipulator.from_urdf("ur10"))
    >>> ev = model.evaluate(np.zeros(len(model.names)), np.zeros((2, 6)))
    >>> ev.point_jacobian().shape, ev.rotation_jacobian().shape
    ((2, 1, 3, 57), (2, 3, 57))
    """

    tool: NDArray[np.float64]
    points: NDArray[np.float64]
    axes: NDArray[np.float64] | None
    origins: NDArray[np.float64] | None
    rotational: NDArray[np.bool_]
    marker_of: NDArray[np.intp]

    def point_jacobian(self) -> NDArray[np.float64]:
        """``d points / d parameters`` ``(n, n_markers, 3, p)`` (m per parameter unit)."""
        if self.axes is None or self.origins is None:
            raise ParameterError("This Evaluation was computed without its Jacobian.")
        pts = self.points[:, :, None, :]  # (n, m, 1, 3)
        ax, org = self.axes[:, None], self.origins[:, None]  # (n, 1, p, 3)
        rot = np.cross(ax, pts - org)
        out = np.where(self.rotational[None, None, :, None], rot, ax)
        own = self.marker_of
        if np.any(own >= 0):
            m = self.points.shape[1]
            mask = (own[None, :] == np.arange(m)[:, None]) | (own[None, :] < 0)  # (m, p)
            out = out * mask[None, :, :, None]
        return np.moveaxis(out, 2, 3)

    def rotation_jacobian(self) -> NDArray[np.float64]:
        """World angular displacement of the tool per parameter ``(n, 3, p)`` (rad per unit)."""
        if self.axes is None:
            raise ParameterError("This Evaluation was computed without its Jacobian.")
        out = np.where(self.rotational[None, :, None], self.axes, 0.0)
        return np.moveaxis(out, 1, 2)


class CalibrationModel:
    """The parameters of a robot's geometric calibration and its exact forward model.

    Parameters
    ----------
    robot : SerialManipulator
        The nominal robot (a serial chain; its tool frame on the last joint).
    convention : {"auto", "origin", "dh"}
        How each joint's placement is parametrised (module docstring). ``"auto"``: ``"dh"``
        for a robot built from a DH table, else ``"origin"``.
    base : array_like, shape (4, 4), optional
        Nominal base frame (the robot base in the measurement frame). Default identity.
    tool : array_like, shape (4, 4), optional
        Nominal tool frame in the last joint's frame. Default: the robot's tool frame.
    markers : int or array_like, shape (m, 3), optional
        Marker points in the tool frame (m): their nominal positions, or how many (at the
        tool origin). Default one point, the tool origin.
    planes : int or array_like, shape (k, 4), optional
        Planes of planar constraints: nominal ``[nx, ny, nz, d]`` rows (``n . p = d`` in the
        measurement frame, m), or how many (their nominal values are then set from the data
        by :func:`rplik.calibration.calibrate`). Default none.

    Attributes
    ----------
    parameters : tuple of Parameter
        Every parameter, in the order of the vectors this model takes.
    names : tuple of str
        Their names.
    nominal : numpy.ndarray
        Their nominal values.

    Examples
    --------
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.calibration import CalibrationModel
    >>> ur10 = SerialManipulator.from_urdf("ur10")
    >>> model = CalibrationModel(ur10)
    >>> len(model.names), model.names[:3]
    (57, ('shoulder_pan_joint.x', 'shoulder_pan_joint.y', 'shoulder_pan_joint.z'))
    >>> import numpy as np
    >>> bool(np.allclose(model.tool_pose(np.zeros(len(model.names)), np.zeros((1, 6)))[0],
    ...                  ur10.pose(np.zeros(6))))
    True
    """

    def __init__(
        self,
        robot: Any,
        *,
        convention: str = "auto",
        base: ArrayLike | None = None,
        tool: ArrayLike | None = None,
        markers: int | ArrayLike | None = None,
        planes: int | ArrayLike | None = None,
    ) -> None:
        from rplik.robots._pin import require_pinocchio

        pin = require_pinocchio()
        self._pin = pin
        self.robot = robot
        owner = "CalibrationModel"
        if convention == "auto":
            convention = "dh" if getattr(robot, "dh_table", None) is not None else "origin"
        if convention not in ("origin", "dh"):
            raise ParameterError(
                f"The 'convention' parameter of {owner} must be 'auto', 'origin' or 'dh'. "
                f"Got {convention!r} instead."
            )
        if convention == "dh" and getattr(robot, "dh_table", None) is None:
            raise ParameterError(
                f"convention='dh' needs a robot built from a DH table "
                f"(SerialManipulator.from_dh); {robot.name or 'this robot'!r} was not. Use "
                "convention='origin'."
            )
        self.convention = convention
        model = robot.model
        nj = robot.n_joints
        for jid in range(2, model.njoints):
            if model.parents[jid] != jid - 1:
                raise ParameterError(
                    f"{owner} needs a serial chain: joint {model.names[jid]!r} does not follow "
                    f"{model.names[jid - 1]!r}."
                )
        tool_frame = model.frames[robot.tool_frame_id]
        if tool_frame.parentJoint != nj:
            raise ParameterError(
                f"{owner} needs the tool frame on the last joint ({robot.joint_names[-1]!r})."
            )
        self.joint_names: tuple[str, ...] = tuple(robot.joint_names)
        self.axes = np.array(robot.chain.axes, dtype=float)
        self.revolute = np.array(robot.chain.revolute, dtype=bool)
        params: list[Parameter] = []

        def add(name: str, group: str, unit: str, nominal: float) -> int:
            params.append(Parameter(name, group, unit, float(nominal)))
            return len(params) - 1

        base_m = np.eye(4) if base is None else as_finite_array(base, "base", (4, 4), owner)
        tool_m = (
            np.array(tool_frame.placement.homogeneous)
            if tool is None
            else as_finite_array(tool, "tool", (4, 4), owner)
        )
        self._offset_param = np.full(nj, -1, dtype=np.intp)
        placements = [np.array(model.jointPlacements[j].homogeneous) for j in range(1, nj + 1)]
        if convention == "origin":
            self._joint_segments = []
            for j, name in enumerate(self.joint_names):
                first = len(params)
                for k, p in enumerate(_FRAME_NAMES):
                    nominal = placements[j][k, 3] if k < 3 else 0.0
                    add(f"{name}.{p}", "joint", "m" if k < 3 else "rad", nominal)
                self._joint_segments.append(frame_factors(first, placements[j][:3, :3]))
                unit = "rad" if self.revolute[j] else "m"
                self._offset_param[j] = add(f"{name}.offset", "offset", unit, 0.0)
            tool_prefix: list[Factor] = []
        else:
            self._joint_segments, tool_prefix = self._dh_segments(add, placements)
        first = len(params)
        for k, p in enumerate(_FRAME_NAMES):
            add(f"base.{p}", "base", "m" if k < 3 else "rad", base_m[k, 3] if k < 3 else 0.0)
        self._base_segment = frame_factors(first, base_m[:3, :3])
        first = len(params)
        tool_rest = _solve_prefix(tool_prefix, params, tool_m)
        for k, p in enumerate(_FRAME_NAMES):
            add(f"tool.{p}", "tool", "m" if k < 3 else "rad", tool_rest[k, 3] if k < 3 else 0.0)
        self._tool_segment = tool_prefix + frame_factors(first, tool_rest[:3, :3])
        mk = _markers(markers, owner)
        self._marker_params = np.empty((len(mk), 3), dtype=np.intp)
        for i, point in enumerate(mk):
            for a, axis in enumerate("xyz"):
                self._marker_params[i, a] = add(f"marker{i + 1}.{axis}", "marker", "m", point[a])
        pl = _planes(planes, owner)
        self.plane_normals = pl[:, :3].copy()
        self._plane_params = np.empty((len(pl), 3), dtype=np.intp)
        for i, row in enumerate(pl):
            self._plane_params[i, 0] = add(f"plane{i + 1}.a", "plane", "rad", 0.0)
            self._plane_params[i, 1] = add(f"plane{i + 1}.b", "plane", "rad", 0.0)
            self._plane_params[i, 2] = add(f"plane{i + 1}.d", "plane", "m", row[3])
        self.parameters: tuple[Parameter, ...] = tuple(params)
        self.names: tuple[str, ...] = tuple(p.name for p in params)
        self.nominal = np.array([p.nominal for p in params])
        self.groups = np.array([p.group for p in params])
        self._pin_model = model.copy()
        self._pin_data = self._pin_model.createData()
        self._check_nominal(placements, tool_m)

    # ------------------------------------------------------------------ building
    def _dh_segments(self, add: Any, placements: list[NDArray[np.float64]]) -> tuple[Any, Any]:
        robot = self.robot
        rows = [r for r in robot.dh_table if r["type"] != "F"]
        fixed = [r for r in robot.dh_table if r["type"] == "F"]
        modified = robot.dh_convention == "modified"
        order = ("alpha", "a", "theta", "d") if modified else ("theta", "d", "a", "alpha")
        kinds = {"alpha": "rx", "a": "tx", "theta": "rz", "d": "tz"}
        units = {"alpha": "rad", "a": "m", "theta": "rad", "d": "m"}
        row_factors = []
        for j, (row, name) in enumerate(zip(rows, self.joint_names, strict=True)):
            offset_key = "theta" if row["type"] == "R" else "d"
            factors = []
            for key in order:
                group = "offset" if key == offset_key else "joint"
                idx = add(f"{name}.{key}", group, units[key], row[key])
                if key == offset_key:
                    self._offset_param[j] = idx
                factors.append(Factor(kinds[key], idx))
            row_factors.append(factors)
        const_f = []
        for row in fixed:
            f = np.eye(4)
            for key in order:
                f = f @ elementary(kinds[key], row[key])
            const_f.append(Factor("const", -1, f))
        base0 = Factor("const", -1, _dh_base(robot, placements, row_factors, modified))
        if modified:
            segments = [[base0, *row_factors[0]], *row_factors[1:]]
            tool_prefix = const_f
        else:
            segments = [[base0], *row_factors[:-1]]
            tool_prefix = [*row_factors[-1], *const_f]
        return segments, tool_prefix

    def _check_nominal(self, placements: list[NDArray[np.float64]], tool: NDArray[np.float64]):  # type: ignore[no-untyped-def]
        for j, seg in enumerate(self._joint_segments):
            got, _ = segment_frames(seg, self.nominal)
            if not np.allclose(got, placements[j], rtol=0, atol=1e-9):
                raise ParameterError(
                    f"The DH table of {self.robot.name or 'the robot'!r} does not reproduce its "
                    f"model's placement of joint {self.joint_names[j]!r}."
                )
        got, _ = segment_frames(self._tool_segment, self.nominal)
        if not np.allclose(got, tool, rtol=0, atol=1e-9):  # pragma: no cover - by construction
            raise ParameterError("The tool frame's factors do not reproduce the tool frame.")

    # ------------------------------------------------------------------ facts
    def __repr__(self) -> str:
        return (
            f"CalibrationModel(robot={self.robot.name!r}, convention={self.convention!r}, "
            f"parameters={len(self.names)}, markers={self.n_markers}, planes={self.n_planes})"
        )

    @property
    def n_markers(self) -> int:
        """Number of marker points."""
        return int(self._marker_params.shape[0])

    @property
    def n_planes(self) -> int:
        """Number of planes."""
        return int(self._plane_params.shape[0])

    @property
    def plane_parameters(self) -> NDArray[np.intp]:
        """Indices ``(k, 3)`` of each plane's ``a, b, d`` parameters."""
        return self._plane_params.copy()

    def index(self, name: str) -> int:
        """Position of the parameter ``name`` in the model's vectors."""
        try:
            return self.names.index(name)
        except ValueError:
            raise ParameterError(
                f"{name!r} is not a parameter of this model. Its parameters: "
                f"{', '.join(self.names)}."
            ) from None

    def with_nominal(self, values: ArrayLike) -> CalibrationModel:
        """A copy whose nominal values are ``values`` (e.g. registered frames, a calibration)."""
        vals = as_finite_array(
            values, "values", (len(self.names),), "CalibrationModel.with_nominal"
        )
        out = object.__new__(CalibrationModel)
        out.__dict__.update(self.__dict__)
        out.parameters = tuple(
            Parameter(p.name, p.group, p.unit, float(v))
            for p, v in zip(self.parameters, vals, strict=True)
        )
        out.nominal = vals.copy()
        out._pin_model = self._pin_model.copy()
        out._pin_data = out._pin_model.createData()
        return out

    # ------------------------------------------------------------------ evaluation
    def _check_q(self, q: ArrayLike) -> NDArray[np.float64]:
        arr = np.asarray(q, dtype=float)
        nj = len(self.joint_names)
        if arr.ndim != 2 or arr.shape[1] != nj:
            raise ShapeError(
                f"The 'q' argument of CalibrationModel must have shape (n, {nj}) for the joints "
                f"{', '.join(self.joint_names)}. Got shape {arr.shape} instead."
            )
        return arr

    def evaluate(self, delta: ArrayLike, q: ArrayLike, *, jacobian: bool = True) -> Evaluation:
        """Tool frames, marker points and (optionally) every parameter's screw at ``q``.

        Parameters
        ----------
        delta : array_like, shape (p,)
            Errors from the nominal values (in each parameter's unit).
        q : array_like, shape (n, n_joints)
            Joint values (rad, m).
        jacobian : bool, default True
            Also return the axes and origins of the parameters' motions.

        Returns
        -------
        Evaluation
        """
        pin = self._pin
        values = self.nominal + np.asarray(delta, dtype=float)
        qq = self._check_q(q)
        n, nj = qq.shape
        base, base_frames = segment_frames(self._base_segment, values)
        joint_frames = []
        model, data = self._pin_model, self._pin_data
        for j, seg in enumerate(self._joint_segments):
            placement, frames = segment_frames(seg, values)
            model.jointPlacements[j + 1] = pin.SE3(
                placement[:3, :3].copy(), placement[:3, 3].copy()
            )
            joint_frames.append(frames)
        tool, tool_frames = segment_frames(self._tool_segment, values)
        offsets = np.zeros(nj)
        if self.convention == "origin":
            offsets = values[self._offset_param]
        world = np.empty((n, nj, 4, 4))
        for k in range(n):
            pin.forwardKinematics(model, data, qq[k] + offsets)
            for j in range(nj):
                world[k, j] = data.oMi[j + 1].homogeneous
        world = np.einsum("ab,njbc->njac", base, world)
        tool_w = world[:, -1] @ tool
        markers = values[self._marker_params]  # (m, 3)
        points = np.einsum("nab,mb->nma", tool_w[:, :3, :3], markers) + tool_w[:, None, :3, 3]
        p = len(self.names)
        rotational = np.zeros(p, dtype=bool)
        marker_of = np.full(p, -1, dtype=np.intp)
        for i, row in enumerate(self._marker_params):
            marker_of[row] = i
        if not jacobian:
            return Evaluation(tool_w, points, None, None, rotational, marker_of)
        axes = np.zeros((n, p, 3))
        origins = np.zeros((n, p, 3))

        def put(f: Factor, frame: NDArray[np.float64]) -> None:
            axis, rot = KINDS[f.kind]
            rotational[f.param] = rot
            axes[:, f.param] = frame[..., :3, axis]
            origins[:, f.param] = frame[..., :3, 3]

        for f, local in base_frames:
            put(f, np.broadcast_to(local, (n, 4, 4)))
        for j, frames in enumerate(joint_frames):
            parent = (
                np.broadcast_to(base, (n, 4, 4)) if j == 0 else world[:, j - 1]
            )  # the frame the placement starts from
            for f, local in frames:
                put(f, parent @ local)
        for f, local in tool_frames:
            put(f, world[:, -1] @ local)
        if self.convention == "origin":
            for j in range(nj):
                idx = self._offset_param[j]
                rotational[idx] = self.revolute[j]
                axes[:, idx] = world[:, j, :3, :3] @ self.axes[j]
                origins[:, idx] = world[:, j, :3, 3]
        for row in self._marker_params:
            for a in range(3):
                axes[:, row[a]] = tool_w[:, :3, a]
        return Evaluation(tool_w, points, axes, origins, rotational, marker_of)

    def tool_pose(self, delta: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        """Tool frames ``(n, 4, 4)`` in the measurement frame at ``delta``."""
        return self.evaluate(delta, q, jacobian=False).tool

    def marker_points(self, delta: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        """Marker points ``(n, n_markers, 3)`` in the measurement frame at ``delta``, m."""
        return self.evaluate(delta, q, jacobian=False).points

    def plane(self, delta: ArrayLike, k: int) -> tuple[NDArray[np.float64], float]:
        """Unit normal and offset ``(n, d)`` of plane ``k`` at ``delta``."""
        n, _, _ = self.plane_normal_and_tangents(delta, k)
        values = self.nominal + np.asarray(delta, dtype=float)
        return n, float(values[self._plane_params[k, 2]])

    def plane_normal_and_tangents(
        self, delta: ArrayLike, k: int
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Plane ``k``'s unit normal and its derivatives by the tilts ``a`` and ``b``."""
        values = self.nominal + np.asarray(delta, dtype=float)
        n0 = self.plane_normals[k] / np.linalg.norm(self.plane_normals[k])
        t1, t2 = _tangents(n0)
        a, b = values[self._plane_params[k, 0]], values[self._plane_params[k, 1]]
        v = n0 + a * t1 + b * t2
        norm = float(np.linalg.norm(v))
        n = v / norm
        dn_da = (t1 - n * float(n @ t1)) / norm
        dn_db = (t2 - n * float(n @ t2)) / norm
        return n, dn_da, dn_db

    def placements(self, delta: ArrayLike) -> dict[str, NDArray[np.float64]]:
        """Every calibrated transform at ``delta``: ``"base"``, each joint, ``"tool"``.

        A joint's entry is its placement in its parent joint's frame with its offset folded
        in (``M_j X_j(offset)``), so that the joint's zero is the calibrated one; the
        markers are under ``"markers"`` ``(m, 3)`` in the tool frame.
        """
        values = self.nominal + np.asarray(delta, dtype=float)
        out: dict[str, NDArray[np.float64]] = {}
        out["base"] = segment_frames(self._base_segment, values)[0]
        for j, seg in enumerate(self._joint_segments):
            placement = segment_frames(seg, values)[0]
            if self.convention == "origin":
                off = np.eye(4)
                value = float(values[self._offset_param[j]])
                if self.revolute[j]:
                    off[:3, :3] = rotation_about(self.axes[j], value)
                else:
                    off[:3, 3] = self.axes[j] * value
                placement = placement @ off
            out[self.joint_names[j]] = placement
        out["tool"] = segment_frames(self._tool_segment, values)[0]
        out["markers"] = values[self._marker_params].copy()
        return out


def _dh_base(
    robot: Any,
    placements: list[NDArray[np.float64]],
    row_factors: list[list[Factor]],
    modified: bool,
) -> NDArray[np.float64]:
    """The DH table's constant base transform (``base`` of ``from_dh``), from joint 1."""
    if not modified:
        return placements[0]
    rows = [r for r in robot.dh_table if r["type"] != "F"]
    keys = ("alpha", "a", "theta", "d")
    local = np.eye(4)
    for f, key in zip(row_factors[0], keys, strict=True):
        local = local @ elementary(f.kind, rows[0][key])
    return placements[0] @ np.linalg.inv(local)


def _solve_prefix(
    prefix: list[Factor], params: list[Parameter], target: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The transform left after a segment's prefix factors: ``prefix^-1 @ target``."""
    values = np.array([p.nominal for p in params])
    head, _ = segment_frames(prefix, values) if prefix else (np.eye(4), [])
    return np.linalg.inv(head) @ target


def _markers(markers: int | ArrayLike | None, owner: str) -> NDArray[np.float64]:
    if markers is None:
        return np.zeros((1, 3))
    if isinstance(markers, (int, np.integer)):
        if markers < 1:
            raise ParameterError(
                f"The 'markers' parameter of {owner} must be at least 1. Got {markers}."
            )
        return np.zeros((int(markers), 3))
    return as_finite_array(markers, "markers", (None, 3), owner)


def _planes(planes: int | ArrayLike | None, owner: str) -> NDArray[np.float64]:
    if planes is None:
        return np.zeros((0, 4))
    if isinstance(planes, (int, np.integer)):
        if planes < 0:
            raise ParameterError(f"The 'planes' parameter of {owner} must be >= 0. Got {planes}.")
        return np.tile([0.0, 0.0, 1.0, 0.0], (int(planes), 1))
    arr = as_finite_array(planes, "planes", (None, 4), owner)
    norms = np.linalg.norm(arr[:, :3], axis=1)
    if np.any(norms < 1e-12):
        raise ParameterError(f"Each plane of {owner} needs a non-zero normal [nx, ny, nz].")
    return arr


def _tangents(n: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Two unit vectors orthogonal to ``n`` and to each other (a fixed, smooth choice)."""
    helper = np.eye(3)[int(np.argmin(np.abs(n)))]
    t1 = np.cross(n, helper)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)
