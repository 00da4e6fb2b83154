"""The manipulator with its joint transmissions and motor rotors, as a :func:`control.nlsys`.

Joint ``j`` is driven by a motor of rotor inertia ``J_m`` (plus the transmission's
``J_extra``) and viscous friction ``B_m`` through a rigid transmission of ratio ``r``
(:class:`rplik.drives.Transmission`).  With ``T_t = T_e - J r q̈ - B r q̇`` the torque entering
the transmission, the arm receives ``τ = η_eff r T_t - b q̇`` and obeys
``M(q) q̈ + C(q, q̇) q̇ + G(q) + F(q̇) = τ``, so

``(M + diag(η_eff r² J)) q̈ = η_eff r T_e - (η_eff r² B + b) q̇ - C q̇ - G - F``.

``η_eff`` is taken at the motor power ``T_e ω_m`` (the sign of ``T_t ω_m`` would need ``q̈``;
the two differ only while the rotor's inertial torque exceeds the load torque).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import control
import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array, as_trajectory
from rplik.ctrl.plant_laws import COULOMB_SMOOTHING, coulomb_smoothing, drive_terms
from rplik.drives.drivetrain import joint_effort
from rplik.drives.params import InductionMotorParams, load_motor
from rplik.drives.transmission import (
    Transmission,
    default_transmissions,
    effective_efficiency,
    smooth_efficiency,
)
from rplik.exceptions import ParameterError
from rplik.manipulator import CylindricalManipulator
from rplik.model_protocol import RobotModel

__all__ = [
    "COULOMB_SMOOTHING",
    "JointDrives",
    "PlantModel",
    "arm_plant",
    "bias_forces",
    "coulomb_smoothing_correction",
    "default_drives",
    "joint_accelerations",
    "vector_signals",
]


def bias_forces(arm: RobotModel, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
    """``C qd + G + Fv qd + Fc tanh(qd / COULOMB_SMOOTHING)``: the arm's bias as simulated.

    Parameters
    ----------
    arm : CylindricalManipulator
        The arm.
    q, qd : array_like, shape (3,) or (n, 3)
        Joint positions (rad, m, m) and velocities (rad/s, m/s, m/s).

    Returns
    -------
    numpy.ndarray
        Joint torque/forces (N·m, N, N); equal to ``arm.inverse_dynamics(q, qd, 0)``
        wherever ``|qd| >> COULOMB_SMOOTHING`` or the arm has no Coulomb friction.

    Examples
    --------
    >>> arm = CylindricalManipulator(coulomb_friction=[0.0, 5.0, 0.0])
    >>> bias_forces(arm, [0.0, 0.3, 0.4], [0.0, 0.0, 0.0])[1] == arm.gravity([0, 0.3, 0.4])[1]
    np.True_
    """
    qd_arr = np.asarray(qd, dtype=float)
    return arm.bias_torques(q, qd_arr) + coulomb_smoothing_correction(arm, qd_arr)


def coulomb_smoothing_correction(
    arm: RobotModel, qd: NDArray[np.float64]
) -> NDArray[np.float64] | float:
    """``Fc (tanh(qd / COULOMB_SMOOTHING) - sign(qd))``: the simulated minus the model's Coulomb term.

    Parameters
    ----------
    arm : CylindricalManipulator
        The arm (its ``coulomb_friction``, N·m or N).
    qd : numpy.ndarray, shape (3,) or (n, 3)
        Joint velocities (rad/s, m/s, m/s).

    Returns
    -------
    numpy.ndarray or float
        Joint torque/forces (N·m, N, N); ``0.0`` when the arm has no Coulomb friction, and for
        a model other than :class:`~rplik.manipulator.CylindricalManipulator` (a
        :class:`~rplik.robots.SerialManipulator` smooths its own Coulomb terms, e.g.
        ``"coulomb-tanh"``, and is simulated with the friction it states).

    Examples
    --------
    >>> arm = CylindricalManipulator(coulomb_friction=[0.0, 5.0, 0.0])
    >>> coulomb_smoothing_correction(arm, np.array([0.0, 1e-3, 1.0])).round(3).tolist()
    [0.0, -1.192, 0.0]
    """
    if not isinstance(arm, CylindricalManipulator):
        return 0.0
    fc = arm.coulomb_friction
    if not np.any(fc):
        return 0.0
    return coulomb_smoothing(qd, fc)


@dataclass(frozen=True)
class JointDrives:
    """The joint drive trains of a robot, one per joint: motors and transmissions.

    Parameters
    ----------
    motors : sequence of InductionMotorParams
        Motor of each joint (rotor inertia ``J`` and friction ``B`` enter the dynamics).
    transmissions : sequence of Transmission
        Transmission of each joint, as many as ``motors``: a gear for a revolute joint, a lead
        screw for a prismatic one (:meth:`check_joints`; the RPP arm's are gear, lead screw,
        lead screw).

    Examples
    --------
    >>> from rplik.drives import load_motor, default_transmissions
    >>> m = load_motor("Imc112M04", temperature_C=95.0)
    >>> drives = JointDrives((m, m, m), default_transmissions())
    >>> drives.ratio.round(2).tolist(), drives.n_joints
    ([50.0, 125.66, 125.66], 3)
    """

    motors: tuple[InductionMotorParams, ...]
    transmissions: tuple[Transmission, ...]

    def __post_init__(self) -> None:
        motors, trs = tuple(self.motors), tuple(self.transmissions)
        if not motors or not all(isinstance(m, InductionMotorParams) for m in motors):
            raise ParameterError(
                "The 'motors' parameter of JointDrives must be a non-empty sequence of "
                f"InductionMotorParams. Got {self.motors!r} instead."
            )
        if len(trs) != len(motors) or not all(isinstance(t, Transmission) for t in trs):
            raise ParameterError(
                f"The 'transmissions' parameter of JointDrives must be {len(motors)} Transmission "
                f"(one per motor). Got {self.transmissions!r} instead."
            )
        object.__setattr__(self, "motors", motors)
        object.__setattr__(self, "transmissions", trs)

    @property
    def n_joints(self) -> int:
        """Number of drive trains (joints)."""
        return len(self.motors)

    def check_joints(self, joint_kinds: tuple[str, ...], owner: str) -> None:
        """Raise unless there is one drive train per joint, a gear on "R", a lead screw on "P".

        Parameters
        ----------
        joint_kinds : tuple of str
            The model's :attr:`~rplik.model_protocol.RobotModel.joint_kinds`.
        owner : str
            The caller, named in the message.

        Raises
        ------
        ParameterError
            On a count or a kind that does not match.

        Examples
        --------
        >>> default_drives().check_joints(("R", "P", "P"), "demo")
        >>> default_drives().check_joints(("R", "R", "P"), "demo")
        Traceback (most recent call last):
        ...
        rplik.exceptions.ParameterError: The 'drives' of demo must put a gear on each revolute joint and a lead screw on each prismatic one (joints R, R, P). Got ['gear', 'leadscrew', 'leadscrew'] instead.
        """
        kinds = [t.kind for t in self.transmissions]
        want = ["gear" if k == "R" else "leadscrew" for k in joint_kinds]
        if len(kinds) != len(want):
            raise ParameterError(
                f"The 'drives' of {owner} must have one drive train per joint ({len(want)}). "
                f"Got {len(kinds)} instead."
            )
        if kinds != want:
            raise ParameterError(
                f"The 'drives' of {owner} must put a gear on each revolute joint and a lead "
                f"screw on each prismatic one (joints {', '.join(joint_kinds)}). "
                f"Got {kinds} instead."
            )

    @property
    def ratio(self) -> NDArray[np.float64]:
        """Transmission ratios ``r`` (rad/rad, rad/m, rad/m)."""
        return np.array([t.ratio for t in self.transmissions])

    @property
    def rotor_inertia(self) -> NDArray[np.float64]:
        """Inertia on each motor shaft, rotor plus transmission, kg·m²."""
        return np.array(
            [m.J + t.J_extra for m, t in zip(self.motors, self.transmissions, strict=True)]
        )

    @property
    def rotor_friction(self) -> NDArray[np.float64]:
        """Viscous friction of each rotor, N·m·s/rad."""
        return np.array([m.B for m in self.motors])

    @property
    def joint_viscous(self) -> NDArray[np.float64]:
        """Joint-side viscous friction of each transmission (N·m·s/rad, N·s/m, N·s/m)."""
        return np.array([t.viscous for t in self.transmissions])

    def efficiency(self, power_W: ArrayLike) -> NDArray[np.float64]:
        """Effective efficiency of each transmission at motor-side power ``power_W`` (..., nj)."""
        eta = np.array([t.efficiency for t in self.transmissions])
        p0 = np.array([t.power_scale_W for t in self.transmissions])
        return effective_efficiency(power_W, eta, p0)

    def joint_effort(self, T_e: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Joint torque/forces from motor torques ``T_e`` (..., nj): :func:`rplik.drives.joint_effort`."""
        return joint_effort(T_e, qd, qdd, **self._law())

    def _law(self) -> dict[str, NDArray[np.float64]]:
        trs = self.transmissions
        return {
            "ratio": self.ratio,
            "efficiency": np.array([t.efficiency for t in trs]),
            "rotor_inertia": self.rotor_inertia,
            "rotor_friction": self.rotor_friction,
            "joint_viscous": self.joint_viscous,
            "power_scale_W": np.array([t.power_scale_W for t in trs]),
        }

    def law_table(self) -> NDArray[np.float64]:
        """The drive-train law's numbers, one row each, a column per joint: ``(6, nj)``.

        Rows ``r``, ``log(η)``, ``J``, ``B``, ``b``, ``P0``: the arguments after ``(·, q̇, q̈)``
        of :func:`rplik.ctrl.feedforward.motor_torque_law` and
        :func:`rplik.drives.drivetrain.drive_effort`, in their order (the numbers of
        :meth:`joint_effort`'s law, with ``log η`` for ``η``).

        Examples
        --------
        >>> default_drives().law_table()[0].round(2).tolist()
        [50.0, 125.66, 125.66]
        """
        law = self._law()
        return np.array(
            [
                law["ratio"],
                np.log(law["efficiency"]),
                law["rotor_inertia"],
                law["rotor_friction"],
                law["joint_viscous"],
                law["power_scale_W"],
            ]
        )

    def reflected_inertia(self) -> NDArray[np.float64]:
        """Rotor inertia seen at each joint while driving, ``η r² J`` (kg·m², kg, kg)."""
        eff = np.array([t.efficiency for t in self.transmissions])
        return eff * self.ratio**2 * self.rotor_inertia


def joint_accelerations(
    arm: CylindricalManipulator,
    drives: JointDrives,
    q: ArrayLike,
    qd: ArrayLike,
    T_e: ArrayLike,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Joint accelerations and the joint torques/forces applied to the arm.

    Parameters
    ----------
    arm : CylindricalManipulator
        The arm.
    drives : JointDrives
        Motors and transmissions.
    q, qd : array_like, shape (3,) or (n, 3)
        Joint positions (rad, m, m) and velocities (rad/s, m/s, m/s).
    T_e : array_like, shape (3,) or (n, 3)
        Electromagnetic motor torques, N·m.

    Returns
    -------
    qdd : numpy.ndarray
        Joint accelerations (rad/s², m/s², m/s²), same shape as ``q``.
    tau : numpy.ndarray
        Torque/forces the transmissions apply to the arm (N·m, N, N), so that
        ``arm.inverse_dynamics(q, qd, qdd) == tau`` (up to the smoothing of Coulomb
        friction, see :func:`bias_forces`).

    Examples
    --------
    >>> from rplik.drives import load_motor, default_transmissions
    >>> arm = CylindricalManipulator()
    >>> m = load_motor("Imc112M04", temperature_C=95.0)
    >>> drives = JointDrives((m, m, m), default_transmissions())
    >>> q, qd = [0.0, 0.3, 0.4], [0.0, 0.0, 0.0]
    >>> qdd, tau = joint_accelerations(arm, drives, q, qd, [0.0, 3.2, 0.0])
    >>> np.allclose(arm.inverse_dynamics(q, qd, qdd), tau)
    True
    """
    owner = "joint_accelerations"
    model = PlantModel(arm, drives)
    q2, single = as_trajectory(q, "q", owner=owner)
    qd2 = as_finite_array(np.atleast_2d(np.asarray(qd, dtype=float)), "qd", q2.shape, owner)
    te = as_finite_array(np.atleast_2d(np.asarray(T_e, dtype=float)), "T_e", q2.shape, owner)
    qdd, tau = model.accelerations_and_torques(q2, qd2, te)
    if single:
        return qdd[0], tau[0]
    return qdd, tau


class PlantModel:
    """The arm with its drive trains, prepared for a simulator's inner loop.

    The one implementation of the plant's law (module docstring): :func:`joint_accelerations`,
    the :func:`arm_plant` system and rplik's integrators (:mod:`rplik.ctrl.integrate`) all call
    :meth:`accelerations`. Its methods are **unchecked**: they take float arrays of shape
    ``(nj,)`` or ``(n, nj)`` and validate nothing (the constructor checks the types once).

    Parameters
    ----------
    arm : RobotModel
        The rigid-body model (:class:`rplik.model_protocol.RobotModel`): the RPP arm or any
        :class:`~rplik.robots.SerialManipulator`.
    drives : JointDrives
        Motors and transmissions, one per joint (:meth:`JointDrives.check_joints`).

    Attributes
    ----------
    packed : numpy.ndarray, shape (31,), or None
        For the RPP arm, every number of the plant law, read-only, for the compiled plant of
        :func:`rplik.ctrl.integrate.integrate_sampled`: the arm's
        :meth:`~rplik.manipulator.CylindricalManipulator.packed_parameters` (13), then the rows
        of :meth:`JointDrives.law_table` (``r``, ``log η``, ``J``, ``B``, ``b``, ``P0``; 3 each).
        None for any other model, whose sampled loop runs the numpy plant.

    Examples
    --------
    >>> drives = default_drives()
    >>> model = PlantModel(CylindricalManipulator(), drives)
    >>> q, qd, te = np.array([[0.0, 0.3, 0.4]]), np.zeros((1, 3)), np.array([[0.0, 3.2, 0.0]])
    >>> bool(np.allclose(model.accelerations(q, qd, te),
    ...                  joint_accelerations(model.arm, drives, q, qd, te)[0]))
    True
    """

    __slots__ = (
        "arm", "bm", "bt", "drives", "eye", "fast", "jm", "law", "log_eta", "p0", "packed", "r"
    )  # fmt: skip

    def __init__(self, arm: RobotModel, drives: JointDrives) -> None:
        _check_types(arm, drives, "PlantModel")
        self.arm, self.drives = arm, drives
        self.law = drives._law()  # the drive-train law's numbers, for joint_efforts
        table = drives.law_table()
        self.eye = np.eye(arm.n_joints)
        self.packed: NDArray[np.float64] | None = None
        if isinstance(arm, CylindricalManipulator):
            # every number of the plant law, once, for the compiled plant (rplik.ctrl._sampled)
            self.packed = np.concatenate([arm.packed_parameters(), table.ravel()])
            self.packed.setflags(write=False)
            table = self.packed[13:].reshape(6, 3)
        self.r, self.log_eta, self.jm, self.bm, self.bt, self.p0 = table
        # one state of a model with its own forward dynamics under an added diagonal inertia
        # (SerialManipulator: Pinocchio's ABA), the inner loop of the numpy sampled plant
        self.fast = (
            None if self.packed is not None else getattr(arm, "accelerations_with_armature", None)
        )

    def _terms(self, q, qd, te):  # type: ignore[no-untyped-def]
        r = self.r
        eta = smooth_efficiency(te * r * qd, self.log_eta, self.p0)
        single = q.ndim == 1
        if single and self.fast is not None:
            reflected, force = drive_terms(eta, te, qd, r, self.jm, self.bm, self.bt)
            return self.fast(q, qd, force, reflected), eta
        m_arm, h = (
            self.arm.inertia_and_bias(q[None], qd[None])
            if single
            else (self.arm.inertia_and_bias(q, qd))
        )
        if single:
            m_arm, h = m_arm[0], h[0]
        reflected, force = drive_terms(eta, te, qd, r, self.jm, self.bm, self.bt)
        m = m_arm + reflected[..., None] * self.eye  # + diag(η r² J)
        h = h + coulomb_smoothing_correction(self.arm, qd)  # = bias_forces(arm, q, qd)
        rhs = force - h
        qdd = np.linalg.solve(m, rhs) if single else np.linalg.solve(m, rhs[..., None])[..., 0]
        return qdd, eta

    def accelerations(
        self, q: NDArray[np.float64], qd: NDArray[np.float64], T_e: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Joint accelerations, shape of ``q``, under motor torques ``T_e`` (N·m); unchecked."""
        return self._terms(q, qd, T_e)[0]

    def accelerations_and_torques(
        self, q: NDArray[np.float64], qd: NDArray[np.float64], T_e: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Accelerations and the joint torque/forces applied to the arm, shape of ``q``."""
        qdd = self._terms(q, qd, T_e)[0]
        return qdd, self.joint_efforts(qd, qdd, T_e)

    def joint_efforts(
        self, qd: NDArray[np.float64], qdd: NDArray[np.float64], T_e: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Joint torque/forces the transmissions deliver under motor torques ``T_e`` (unchecked).

        ``τ = η_eff r (T_e - J r q̈ - B r q̇) - b q̇``, ``η_eff`` at the motor power ``T_e r q̇``:
        the transmission model from the motor to the joint (:func:`rplik.drives.joint_effort`,
        the one place it is written), as in :meth:`accelerations_and_torques` (a controller uses
        it with its own filtered ``q̇, q̈`` and its commands).

        Parameters
        ----------
        qd, qdd : numpy.ndarray, shape (nj,) or (n, nj)
            Joint velocities and accelerations (rad, m; /s; /s²).
        T_e : numpy.ndarray, shape of ``qd``
            Motor torques, N·m.

        Returns
        -------
        numpy.ndarray, shape of ``qd``
            N·m, N, N.
        """
        return joint_effort(T_e, qd, qdd, **self.law)


def _check_types(arm: Any, drives: Any, owner: str) -> None:
    if not isinstance(arm, RobotModel):
        raise ParameterError(
            f"The 'arm' argument of {owner} must be a robot model (rplik.model_protocol."
            f"RobotModel: a CylindricalManipulator or a SerialManipulator). "
            f"Got {type(arm).__name__} instead."
        )
    if not isinstance(drives, JointDrives):
        raise ParameterError(
            f"The 'drives' argument of {owner} must be a JointDrives. "
            f"Got {type(drives).__name__} instead."
        )
    drives.check_joints(tuple(arm.joint_kinds), owner)


def arm_plant(
    arm: RobotModel, drives: JointDrives, *, name: str = "arm"
) -> control.NonlinearIOSystem:
    """The arm with its drive trains as a :func:`control.nlsys`.

    Parameters
    ----------
    arm : RobotModel
        The rigid-body model of ``nj`` joints (its friction, if any, is part of the plant).
    drives : JointDrives
        Motors and transmissions, one per joint.
    name : str, optional
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``T_e[0..nj-1]`` (N·m, motor electromagnetic torques);
        states ``q[0..nj-1], qd[0..nj-1]``;
        outputs ``q`` (rad or m), ``qd`` (rad/s or m/s) and ``omega_m`` (motor speeds, rad/s).
        Parameters ``arm`` and ``drives`` (default: the arguments) may be overridden in
        ``control.input_output_response(..., params=)``.

    Examples
    --------
    >>> from rplik.drives import load_motor, default_transmissions
    >>> m = load_motor("Imc112M04", temperature_C=95.0)
    >>> plant = arm_plant(CylindricalManipulator(), JointDrives((m, m, m), default_transmissions()))
    >>> plant.ninputs, plant.nstates, plant.noutputs
    (3, 6, 9)
    """
    model = PlantModel(arm, drives)
    nj = arm.n_joints
    cache = [model]  # the model of the last params seen (input_output_response repeats them)

    def current(prm):  # type: ignore[no-untyped-def]
        a, d = prm.get("arm", model.arm), prm.get("drives", model.drives)
        if a is not cache[0].arm or d is not cache[0].drives:
            cache[0] = model if (a is model.arm and d is model.drives) else PlantModel(a, d)
        return cache[0]

    def updfcn(t, x, u, prm):
        return np.concatenate([x[nj:], current(prm).accelerations(x[:nj], x[nj:], u)])

    def outfcn(t, x, u, prm):
        return np.concatenate([x, current(prm).r * x[nj:]])

    return control.nlsys(
        updfcn,
        outfcn,
        inputs=vector_signals("T_e", nj),
        outputs=[
            *vector_signals("q", nj),
            *vector_signals("qd", nj),
            *vector_signals("omega_m", nj),
        ],
        states=[*vector_signals("q", nj), *vector_signals("qd", nj)],
        params={"arm": arm, "drives": drives},
        name=name,
    )


def vector_signals(name: str, n: int = 3) -> list[str]:
    """python-control's vector signal names ``name[0] .. name[n-1]``.

    Parameters
    ----------
    name : str
        The vector's name.
    n : int, optional
        Its length (default 3, one per joint).

    Returns
    -------
    list of str

    Examples
    --------
    >>> vector_signals("q")
    ['q[0]', 'q[1]', 'q[2]']
    """
    return [f"{name}[{i}]" for i in range(n)]


def default_drives(
    motor: str = "Imc112M04",
    temperature_C: float = 95.0,
    joint_kinds: tuple[str, ...] = ("R", "P", "P"),
) -> JointDrives:
    """rplik's drive trains: one equal motor per joint, a gear on "R", a lead screw on "P".

    The default is the paper's arm (gear + two lead screws). The rotor friction ``B`` is set
    from the record's friction loss at rated speed (``B = P_friction / ω_rated²``) when the
    record has rated data. The gear and the lead screw are those of
    :func:`rplik.drives.default_transmissions`.

    Parameters
    ----------
    motor : str, optional
        A :func:`rplik.drives.list_motors` name (default the 4 kW ``"Imc112M04"``).
    temperature_C : float, optional
        Winding temperature, degC (records without temperature data are used as stored).
    joint_kinds : tuple of str, optional
        The model's :attr:`~rplik.model_protocol.RobotModel.joint_kinds` (default the RPP arm's).

    Returns
    -------
    JointDrives

    Examples
    --------
    >>> d = default_drives()
    >>> d.motors[0].name, round(d.motors[0].B, 5)
    ('Imc112M04', 0.00267)
    >>> [t.kind for t in default_drives(joint_kinds=("R",) * 7).transmissions][:2]
    ['gear', 'gear']
    """
    kinds = tuple(joint_kinds)
    if not kinds or any(k not in ("R", "P") for k in kinds):
        raise ParameterError(
            f"The 'joint_kinds' argument of default_drives must be a non-empty sequence of "
            f"'R' and 'P'. Got {joint_kinds!r} instead."
        )
    m = load_motor(motor)
    if m.rated is not None:
        m = m.at_temperature(temperature_C)
        w = m.rated.n_rpm * 2.0 * math.pi / 60.0
        m = dataclasses.replace(m, B=m.rated.P_friction_W / w**2)
    gear, screw = default_transmissions()[:2]
    trs = tuple(gear if k == "R" else screw for k in kinds)
    return JointDrives((m,) * len(kinds), trs)
