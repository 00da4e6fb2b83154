"""A serial robot of any number of revolute/prismatic joints, on Pinocchio."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array
from rplik.exceptions import ParameterError, ShapeError
from rplik.robots import build
from rplik.robots._pin import require_pinocchio
from rplik.robots.drive import DriveModel, as_terms
from rplik.robots.regressor import LINK_PARAMETER_NAMES, Chain, rigid_regressor

__all__ = ["SerialManipulator"]


def _chain_of(pin: Any, model: Any) -> Chain:
    parents, rots, trans, axes, revolute = [], [], [], [], []
    for jid in range(1, model.njoints):
        joint = model.joints[jid]
        kind = joint.shortname()
        placement = model.jointPlacements[jid]
        parents.append(model.parents[jid] - 1)
        rots.append(np.array(placement.rotation))
        trans.append(np.array(placement.translation))
        if kind.endswith("Unaligned"):
            axis = np.array(joint.extract().axis, dtype=float)
        else:
            axis = np.eye(3)["XYZ".index(kind[-1])]
        axes.append(axis / np.linalg.norm(axis))
        revolute.append(kind.startswith("JointModelR"))
    return Chain(
        tuple(parents),
        np.array(rots),
        np.array(trans),
        np.array(axes),
        np.array(revolute),
        np.array(model.gravity.linear),
    )


def _link_parameters(inertia: Any) -> NDArray[np.float64]:
    m = float(inertia.mass)
    c = np.array(inertia.lever)
    io = np.array(inertia.inertia) + m * (float(c @ c) * np.eye(3) - np.outer(c, c))
    return np.array([io[0, 0], io[0, 1], io[0, 2], io[1, 1], io[1, 2], io[2, 2], *(m * c), m])


def _inertia_of(pin: Any, p: NDArray[np.float64]) -> Any:
    m = p[9]
    c = p[6:9] / m if m != 0 else np.zeros(3)
    io = np.array([[p[0], p[1], p[2]], [p[1], p[3], p[4]], [p[2], p[4], p[5]]])
    ic = io - m * (float(c @ c) * np.eye(3) - np.outer(c, c))
    return pin.Inertia(float(m), c, ic)


class SerialManipulator:
    """A robot of revolute/prismatic joints: kinematics, dynamics, regressor, drive terms.

    Built on a Pinocchio model (use :meth:`from_urdf` or :meth:`from_dh`). Like
    :class:`rplik.CylindricalManipulator` it keeps no joint state: every method takes one
    configuration ``(nj,)`` or a trajectory ``(n, nj)`` (time first).

    Parameters
    ----------
    model : pinocchio.Model
        The rigid-body model (fixed base, one-degree-of-freedom joints, a ``"tool"`` frame).
    friction : str or sequence of str
        Drive terms of :data:`rplik.robots.drive.DRIVE_TERMS`, e.g.
        ``("viscous", "coulomb", "offset")`` (default) or ``"viscous+coulomb+armature"``.
    drive_parameters : array_like, optional
        Values of the drive parameters (:attr:`drive_parameter_names`). Default zeros.
    reduction : array_like, shape (nj, nj), optional
        Motor positions ``q_m = reduction @ q`` (gear ratios, a coupled wrist); the drive
        terms then act at the motors. Default identity (drive terms on the joints).
    tanh_velocity, sigmoid_alpha, sigmoid_shift
        Shapes of the smooth Coulomb terms (see :class:`rplik.robots.drive.DriveModel`).
    name : str
        A label.

    Attributes
    ----------
    urdf_path : pathlib.Path or None
        The URDF file the model was read from (:meth:`from_urdf`), else None.
    locked_joints : dict of str to float
        The joints :meth:`from_urdf` froze, with their values (rad or m); empty otherwise.
    dh_table : tuple of dict or None
        The DH rows :meth:`from_dh` built the model from (keys ``a, alpha, d, theta, type``
        and the row's others), else None; :mod:`rplik.calibration` calibrates these numbers.
    dh_convention : str or None
        ``"standard"`` or ``"modified"`` for a model from :meth:`from_dh`, else None.

    Notes
    -----
    Parameters of link ``j`` are ``XX, XY, XZ, YY, YZ, ZZ`` (inertia about the origin of
    joint ``j``'s frame, kg·m²), ``MX, MY, MZ`` (first moment, kg·m) and ``M`` (kg), named
    ``XX1 ... M1, XX2 ...``; then the drive parameters (``FV1 .. FVn`` and so on). The
    seam with the estimators is ``inverse_dynamics == regressor @ dynamic_parameters``.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.robots.tables import panda_dh
    >>> panda = SerialManipulator.from_dh(panda_dh(), "modified")
    >>> panda.n_joints, len(panda.parameter_names), len(panda.base_parameter_names)
    (7, 91, 64)
    >>> q, qd, qdd = np.full(7, 0.3), np.full(7, 0.5), np.ones(7)
    >>> bool(np.allclose(panda.regressor(q, qd, qdd) @ panda.dynamic_parameters,
    ...                  panda.inverse_dynamics(q, qd, qdd)))
    True
    """

    def __init__(
        self,
        model: Any,
        *,
        friction: str | Sequence[str] = ("viscous", "coulomb", "offset"),
        drive_parameters: ArrayLike | None = None,
        reduction: ArrayLike | None = None,
        tanh_velocity: float | ArrayLike = 0.01,
        sigmoid_alpha: ArrayLike | None = None,
        sigmoid_shift: ArrayLike | None = None,
        name: str = "",
    ) -> None:
        pin = require_pinocchio()
        self._pin = pin
        self.model = model
        self.data = model.createData()
        self.name = name
        self.chain = _chain_of(pin, model)
        nj = model.nv
        self.drive = DriveModel(
            as_terms(friction),
            nj,
            None if reduction is None else np.asarray(reduction, dtype=float),
            tanh_velocity,  # type: ignore[arg-type]
            None if sigmoid_alpha is None else np.asarray(sigmoid_alpha, dtype=float),
            None if sigmoid_shift is None else np.asarray(sigmoid_shift, dtype=float),
        )
        nd = self.drive.n_parameters
        dp = np.zeros(nd) if drive_parameters is None else drive_parameters
        self._drive_p = as_finite_array(dp, "drive_parameters", (nd,), "SerialManipulator")
        self._tool = model.getFrameId("tool") if model.existFrame("tool") else len(model.frames) - 1
        self._base: Any = None
        self._fd: Any = None  # the model copy of accelerations_with_armature, made when first used
        self.urdf_path: Path | None = None
        self.locked_joints: dict[str, float] = {}
        self.dh_table: tuple[dict[str, Any], ...] | None = None
        self.dh_convention: str | None = None
        # Pinocchio's per-link order m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz -> rplik's.
        order = np.array([4, 5, 7, 6, 8, 9, 1, 2, 3, 0])
        self._from_pin = np.concatenate([10 * j + order for j in range(nj)])

    # ------------------------------------------------------------ builders
    @classmethod
    def from_urdf(
        cls,
        source: str | Path,
        *,
        locked_joints: Mapping[str, float] | None = None,
        inertia: str = "error",
        **kwargs: Any,
    ) -> SerialManipulator:
        """A robot from a URDF file or an ``example-robot-data`` name (e.g. ``"panda"``).

        ``locked_joints`` freezes joints (e.g. ``{"panda_finger_joint1": 0.0, ...}``);
        ``inertia="warn"`` accepts a moving link whose nominal inertia is physically
        impossible with a warning (:func:`rplik.robots.checks.check_urdf`); other keyword
        arguments go to :class:`SerialManipulator`.

        Raises
        ------
        DataFormatError
            If the file does not exist or does not parse (the message names the file).
        """
        model, path = build.model_from_urdf(source, locked_joints, inertia)
        kwargs.setdefault("name", Path(path).stem)
        robot = cls(model, **kwargs)
        robot.urdf_path = Path(path)
        robot.locked_joints = {str(k): float(v) for k, v in (locked_joints or {}).items()}
        return robot

    @classmethod
    def from_dh(
        cls,
        table: Sequence[Any],
        convention: str = "standard",
        *,
        links: Sequence[Any] | None = None,
        base: ArrayLike | None = None,
        g: float = 9.81,
        **kwargs: Any,
    ) -> SerialManipulator:
        """A robot from a Denavit-Hartenberg table (see :func:`rplik.robots.build.model_from_dh`)."""
        model = build.model_from_dh(
            table, convention, links, None if base is None else np.asarray(base), g
        )
        robot = cls(model, **kwargs)
        robot.dh_table = tuple(build.dh_rows(table))
        robot.dh_convention = convention
        return robot

    # --------------------------------------------------------------- basics
    def __repr__(self) -> str:
        return (
            f"SerialManipulator(name={self.name!r}, joints={list(self.joint_names)}, "
            f"friction={self.drive.terms})"
        )

    @property
    def n_joints(self) -> int:
        """Number of joints."""
        return int(self.model.nv)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Joint names, base to tip."""
        return tuple(self.model.names[j] for j in range(1, self.model.njoints))

    @property
    def joint_kinds(self) -> tuple[str, ...]:
        """``"R"`` (revolute, rad) or ``"P"`` (prismatic, m) per joint, base to tip."""
        return tuple("R" if r else "P" for r in self.chain.revolute)

    @property
    def tool_frame_id(self) -> int:
        """Index of the tool frame in ``model.frames`` (the frame :meth:`pose` reports)."""
        return int(self._tool)

    @property
    def joint_limits(self) -> NDArray[np.float64]:
        """``[low, high]`` per joint ``(nj, 2)`` (rad or m)."""
        return np.column_stack(
            [np.array(self.model.lowerPositionLimit), np.array(self.model.upperPositionLimit)]
        )

    @property
    def velocity_limits(self) -> NDArray[np.float64]:
        """Joint speed limits ``(nj,)`` (rad/s or m/s) from the model (URDF ``velocity``)."""
        return np.array(self.model.velocityLimit)

    @property
    def effort_limits(self) -> NDArray[np.float64]:
        """Joint effort limits ``(nj,)`` (N·m or N) from the model (URDF ``effort``)."""
        return np.array(self.model.effortLimit)

    @property
    def g(self) -> float:
        """Gravitational acceleration, m/s²."""
        return float(np.linalg.norm(self.model.gravity.linear))

    def _traj(self, method: str, **arrays: ArrayLike) -> tuple[list[NDArray[np.float64]], bool]:
        nj = self.n_joints
        owner = f"SerialManipulator.{method}"
        out, singles = [], set()
        for key, value in arrays.items():
            arr = np.asarray(value, dtype=float)
            if arr.ndim == 1:
                arr, single = arr[None, :], True
            elif arr.ndim == 2:
                single = False
            else:
                raise ShapeError(
                    f"The '{key}' argument of {owner} must have shape ({nj},) or (n, {nj}). "
                    f"Got shape {arr.shape} instead."
                )
            if arr.shape[1] != nj:
                raise ShapeError(
                    f"The '{key}' argument of {owner} must have shape ({nj},) or (n, {nj}) "
                    f"for the joints {', '.join(self.joint_names)}. Got shape "
                    f"{np.shape(value)} instead."
                )
            if not np.all(np.isfinite(arr)):
                raise ShapeError(f"The '{key}' argument of {owner} must be finite.")
            out.append(arr)
            singles.add(single)
        if len({a.shape for a in out}) != 1 or len(singles) != 1:
            raise ShapeError(f"The arguments of {owner} must all have the same shape.")
        return out, singles.pop()

    def _each(self, fn: Any, *arrays: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.array([np.array(fn(*(a[k] for a in arrays))) for k in range(arrays[0].shape[0])])

    # ----------------------------------------------------------- kinematics
    def pose(self, q: ArrayLike) -> NDArray[np.float64]:
        """Homogeneous pose(s) ``(4, 4)`` or ``(n, 4, 4)`` of the tool frame in the base frame."""
        (qq,), single = self._traj("pose", q=q)
        pin, model, data = self._pin, self.model, self.data

        def one(qk):  # type: ignore[no-untyped-def]
            pin.framesForwardKinematics(model, data, qk)
            return data.oMf[self._tool].homogeneous

        out = self._each(one, qq)
        return out[0] if single else out

    def fkine(self, q: ArrayLike) -> NDArray[np.float64]:
        """Tool position(s) ``(3,)`` or ``(n, 3)``, m."""
        return self.pose(q)[..., :3, 3]

    def geometric_jacobian(self, q: ArrayLike) -> NDArray[np.float64]:
        """Tool Jacobian(s) ``(6, nj)`` or ``(n, 6, nj)``: ``[v; omega]`` in base-aligned axes."""
        (qq,), single = self._traj("geometric_jacobian", q=q)
        pin, model, data = self._pin, self.model, self.data
        ref = pin.LOCAL_WORLD_ALIGNED

        def one(qk):  # type: ignore[no-untyped-def]
            return pin.computeFrameJacobian(model, data, qk, self._tool, ref)

        out = self._each(one, qq)
        return out[0] if single else out

    def jacobian(self, q: ArrayLike) -> NDArray[np.float64]:
        """Linear-velocity Jacobian(s) ``(3, nj)`` or ``(n, 3, nj)`` of the tool origin."""
        return self.geometric_jacobian(q)[..., :3, :]

    # ------------------------------------------------------------- dynamics
    def inertia(self, q: ArrayLike) -> NDArray[np.float64]:
        """Joint-space inertia ``M(q)`` ``(nj, nj)`` or ``(n, nj, nj)``, rotors included."""
        (qq,), single = self._traj("inertia", q=q)
        pin, model, data = self._pin, self.model, self.data
        arm = self.drive.armature_matrix(self._drive_p)

        def one(qk):  # type: ignore[no-untyped-def]
            m = np.array(pin.crba(model, data, qk))
            return np.triu(m) + np.triu(m, 1).T + arm

        out = self._each(one, qq)
        return out[0] if single else out

    def coriolis(self, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
        """Coriolis matrix ``C(q, qd)`` with ``dM/dt - 2C`` skew-symmetric."""
        (qq, vv), single = self._traj("coriolis", q=q, qd=qd)
        pin, model, data = self._pin, self.model, self.data
        out = self._each(lambda a, b: pin.computeCoriolisMatrix(model, data, a, b), qq, vv)
        return out[0] if single else out

    def gravity(self, q: ArrayLike) -> NDArray[np.float64]:
        """Gravity torques ``G(q)`` ``(nj,)`` or ``(n, nj)``."""
        (qq,), single = self._traj("gravity", q=q)
        pin, model, data = self._pin, self.model, self.data
        out = self._each(lambda a: pin.computeGeneralizedGravity(model, data, a), qq)
        return out[0] if single else out

    def friction(self, qd: ArrayLike) -> NDArray[np.float64]:
        """Friction and offset torques of the drive terms (rotor inertia excluded)."""
        (vv,), single = self._traj("friction", qd=qd)
        out = self.drive.torques(self._drive_p, vv, None, include_armature=False)
        return out[0] if single else out

    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Joint torques ``M qdd + C qd + G + drive terms`` (Pinocchio's RNEA + drive terms)."""
        (qq, vv, aa), single = self._traj("inverse_dynamics", q=q, qd=qd, qdd=qdd)
        pin, model, data = self._pin, self.model, self.data
        tau = self._each(lambda a, b, c: pin.rnea(model, data, a, b, c), qq, vv, aa)
        tau = tau + self.drive.torques(self._drive_p, vv, aa)
        return tau[0] if single else tau

    def bias_torques(self, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
        """``inverse_dynamics(q, qd, 0)``."""
        (qq, vv), single = self._traj("bias_torques", q=q, qd=qd)
        out = self.inverse_dynamics(qq, vv, np.zeros_like(qq))
        return out[0] if single else out

    def inertia_and_bias(
        self, q: NDArray[np.float64], qd: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``M(q)`` ``(n, nj, nj)`` and :meth:`bias_torques` ``(n, nj)``, **unchecked**.

        The entry for a simulator's inner loop (:class:`rplik.model_protocol.RobotModel`):
        ``q`` and ``qd`` must be float arrays of shape ``(n, nj)``; nothing is validated.
        Pinocchio's ``crba`` (rotor inertia added) and ``nonLinearEffects`` plus the drive
        terms at zero acceleration.

        Examples
        --------
        >>> from rplik.robots.tables import panda_dh
        >>> panda = SerialManipulator.from_dh(panda_dh(), "modified")
        >>> q, qd = np.full((1, 7), 0.3), np.full((1, 7), 0.5)
        >>> m, h = panda.inertia_and_bias(q, qd)
        >>> bool(np.allclose(m, panda.inertia(q)) and np.allclose(h, panda.bias_torques(q, qd)))
        True
        """
        pin, model, data = self._pin, self.model, self.data
        n, nj = q.shape
        arm = self.drive.armature_matrix(self._drive_p)
        m = np.empty((n, nj, nj))
        h = np.empty((n, nj))
        for k in range(n):
            mk = pin.crba(model, data, q[k])
            m[k] = np.triu(mk) + np.triu(mk, 1).T + arm
            h[k] = pin.nonLinearEffects(model, data, q[k], qd[k])
        h += self.drive.torques(self._drive_p, qd, None, include_armature=False)
        return m, h

    def accelerations_with_armature(
        self,
        q: NDArray[np.float64],
        qd: NDArray[np.float64],
        tau: NDArray[np.float64],
        armature: NDArray[np.float64],
    ) -> NDArray[np.float64]:
        """``q̈`` of ``(M(q) + diag(armature)) q̈ = tau - bias(q, q̇)`` for one state, **unchecked**.

        A simulator's inner loop adds the drive trains' reflected rotor inertia on the diagonal
        (:class:`rplik.ctrl.PlantModel`). Pinocchio's ABA on a copy of the model whose armature
        is ``armature`` plus the model's own rotor inertia (when the drive terms' armature
        matrix is diagonal, i.e. no coupled reduction; otherwise ``crba`` and a solve), and the
        drive terms' friction at ``q̇`` subtracted from ``tau``.

        Parameters
        ----------
        q, qd, tau : numpy.ndarray, shape (nj,)
            Joint positions (rad or m), velocities and efforts (N·m or N), float arrays.
        armature : numpy.ndarray, shape (nj,)
            Inertia added to the diagonal of ``M`` (kg·m² or kg).

        Returns
        -------
        numpy.ndarray, shape (nj,)
            Joint accelerations.

        Examples
        --------
        >>> from rplik.robots.tables import panda_dh
        >>> panda = SerialManipulator.from_dh(panda_dh(), "modified", friction="viscous")
        >>> q, qd, tau, extra = np.full(7, 0.3), np.full(7, 0.5), np.ones(7), np.full(7, 2.0)
        >>> qdd = panda.accelerations_with_armature(q, qd, tau, extra)
        >>> bool(np.allclose((panda.inertia(q) + np.diag(extra)) @ qdd,
        ...                  tau - panda.bias_torques(q, qd)))
        True
        """
        if self._fd is None:
            self._fd = self._forward_dynamics_cache()
        model, data, own_diag, diagonal, friction = self._fd
        if not diagonal:
            m, h = self.inertia_and_bias(q[None], qd[None])
            return np.linalg.solve(m[0] + np.diag(armature), tau - h[0])
        model.armature = own_diag + armature
        return np.array(self._pin.aba(model, data, q, qd, tau - friction(qd)))

    def _forward_dynamics_cache(self) -> tuple[Any, ...]:
        """The model copy, its rotor inertia and a one-state friction law for the ABA path."""
        drive, p = self.drive, self._drive_p
        own = drive.armature_matrix(p)
        diagonal = bool(np.array_equal(own, np.diag(np.diag(own))))
        model = self.model.copy()
        rows = dict(zip(drive.terms, p.reshape(len(drive.terms), self.n_joints), strict=True))
        if drive.is_identity and set(rows) <= {"viscous", "coulomb", "offset", "armature"}:
            fv, fc, off = (
                rows.get(k, np.zeros(self.n_joints)) for k in ("viscous", "coulomb", "offset")
            )

            def friction(qd):  # type: ignore[no-untyped-def]
                return fv * qd + fc * np.sign(qd) + off  # DriveModel.motor_functions' terms

        else:

            def friction(qd):  # type: ignore[no-untyped-def]
                return drive.friction_one(p, qd)

        return model, model.createData(), np.diag(own).copy(), diagonal, friction

    def forward_dynamics(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> NDArray[np.float64]:
        """Joint accelerations ``M^-1 (tau - bias)``, rotors included."""
        (qq, vv, tt), single = self._traj("forward_dynamics", q=q, qd=qd, tau=tau)
        rhs = tt - self.inverse_dynamics(qq, vv, np.zeros_like(qq))
        out = np.linalg.solve(self.inertia(qq), rhs[..., None])[..., 0]
        return out[0] if single else out

    # --------------------------------------------------- linear parameters
    @property
    def link_parameter_names(self) -> tuple[str, ...]:
        """Names of the ``10 nj`` link parameters."""
        return tuple(f"{p}{j + 1}" for j in range(self.n_joints) for p in LINK_PARAMETER_NAMES)

    @property
    def drive_parameter_names(self) -> tuple[str, ...]:
        """Names of the drive parameters."""
        return self.drive.parameter_names

    @property
    def parameter_names(self) -> tuple[str, ...]:
        """Names of :attr:`dynamic_parameters`."""
        return self.link_parameter_names + self.drive_parameter_names

    @property
    def link_parameters(self) -> NDArray[np.float64]:
        """The ``10 nj`` link parameters of the model."""
        return np.concatenate(
            [_link_parameters(self.model.inertias[j]) for j in range(1, self.model.njoints)]
        )

    @property
    def dynamic_parameters(self) -> NDArray[np.float64]:
        """All parameters: link parameters then drive parameters."""
        return np.concatenate([self.link_parameters, self._drive_p])

    def regressor(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        qdd: ArrayLike,
        *,
        engine: str = "numba",
        threads: int = 1,
    ) -> NDArray[np.float64]:
        """Regressor ``(nj, p)`` or ``(n, nj, p)``: ``inverse_dynamics = Y @ dynamic_parameters``.

        Parameters
        ----------
        q, qd, qdd : array_like, shape (nj,) or (n, nj)
            Joint positions (rad, m), velocities (rad/s, m/s) and accelerations (rad/s²,
            m/s²).
        engine : {"numba", "numpy", "pinocchio"}
            ``"numba"`` (default, the fastest): rplik's Newton-Euler regressor compiled with
            numba (:mod:`rplik.robots.regressor_kernel`; compiled on the first call and
            cached on disk); ``"numpy"``: the same recursion vectorised over the samples in
            numpy (:mod:`rplik.robots.regressor`); ``"pinocchio"``:
            ``computeJointTorqueRegressor`` once per sample. ``benchmarks/bench_robot.py``
            times all three; the tests hold them to agree to 1e-10.
        threads : int
            ``engine="numba"`` only: threads that share the samples (the result does not
            depend on the count). Default 1.
        """
        if engine not in ("numba", "numpy", "pinocchio"):
            raise ParameterError(
                f"The 'engine' parameter of SerialManipulator.regressor must be 'numba', "
                f"'numpy' or 'pinocchio'. Got {engine!r} instead."
            )
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
            raise ParameterError(
                f"The 'threads' parameter of SerialManipulator.regressor must be a whole "
                f"number >= 1. Got {threads!r} instead."
            )
        (qq, vv, aa), single = self._traj("regressor", q=q, qd=qd, qdd=qdd)
        n, nj = qq.shape
        r = 10 * nj
        if engine == "numba":
            # Zeroed pages cost no more than fresh ones; the kernel then skips the zeros.
            y = np.zeros((n, nj, r + self.drive.n_parameters))
            # Imported here: numba loads only when a regressor is first asked for.
            from rplik.robots.regressor_kernel import regressor_into

            phi = self.drive.motor_functions(vv, aa)
            regressor_into(
                self.chain, qq, vv, aa, phi, self.drive.reduction, y, threads, zeroed=True
            )
        else:
            y = np.empty((n, nj, r + self.drive.n_parameters))
            if engine == "numpy":
                y[:, :, :r] = rigid_regressor(self.chain, qq, vv, aa)
            else:
                pin, model, data = self._pin, self.model, self.data
                fn = pin.computeJointTorqueRegressor
                for k in range(n):
                    y[k, :, :r] = fn(model, data, qq[k], vv[k], aa[k])
                y[:, :, :r] = y[:, :, self._from_pin]
            y[:, :, r:] = self.drive.regressor(vv, aa)
        return y[0] if single else y

    def with_parameters(self, theta: ArrayLike) -> SerialManipulator:
        """A copy whose :attr:`dynamic_parameters` are ``theta`` (e.g. consistent estimates)."""
        p = as_finite_array(
            theta, "theta", (len(self.parameter_names),), "SerialManipulator.with_parameters"
        )
        model = self.model.copy()
        for j in range(self.n_joints):
            model.inertias[j + 1] = _inertia_of(self._pin, p[10 * j : 10 * j + 10])
        d = self.drive
        return SerialManipulator(
            model,
            friction=d.terms,
            drive_parameters=p[10 * self.n_joints :],
            reduction=d.reduction,
            tanh_velocity=d.tanh_velocity,
            sigmoid_alpha=d.sigmoid_alpha,
            sigmoid_shift=d.sigmoid_shift,
            name=self.name,
        )

    # ------------------------------------------------------ base parameters
    @property
    def base(self) -> Any:
        """The numerical base parameters (:class:`rplik.robots.base.BaseParameters`), cached."""
        if self._base is None:
            from rplik.robots.base import base_parameters

            self._base = base_parameters(self)
        return self._base

    @property
    def base_parameter_names(self) -> tuple[str, ...]:
        """Names of the base parameters (``ZZ1R``, ``FV1``, ...; :attr:`base` gives their meaning)."""
        return self.base.names

    @property
    def base_map(self) -> NDArray[np.float64]:
        """``K`` ``(b, p)``: ``base_parameters = K @ dynamic_parameters``."""
        return self.base.map

    @property
    def base_parameters(self) -> NDArray[np.float64]:
        """The identifiable combinations of :attr:`dynamic_parameters`."""
        return self.base.map @ self.dynamic_parameters

    def base_regressor(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Base regressor: ``inverse_dynamics = Y_b @ base_parameters``."""
        return self.regressor(q, qd, qdd)[..., self.base.columns]
