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


_EYE3 = np.eye(3)


def bias_forces(arm: CylindricalManipulator, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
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
    arm: CylindricalManipulator, qd: NDArray[np.float64]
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
        Joint torque/forces (N·m, N, N); ``0.0`` when the arm has no Coulomb friction.

    Examples
    --------
    >>> arm = CylindricalManipulator(coulomb_friction=[0.0, 5.0, 0.0])
    >>> coulomb_smoothing_correction(arm, np.array([0.0, 1e-3, 1.0])).round(3).tolist()
    [0.0, -1.192, 0.0]
    """
    fc = arm.coulomb_friction
    if not np.any(fc):
        return 0.0
    return coulomb_smoothing(qd, fc)


@dataclass(frozen=True)
class JointDrives:
    """The three joint drive trains of the arm: motors and transmissions.

    Parameters
    ----------
    motors : sequence of three InductionMotorParams
        Motor of each joint (rotor inertia ``J`` and friction ``B`` enter the dynamics).
    transmissions : sequence of three Transmission
        Transmission of each joint: a gear for the revolute joint 1, lead screws for 2-3.

    Examples
    --------
    >>> from rplik.drives import load_motor, default_transmissions
    >>> m = load_motor("Imc112M04", temperature_C=95.0)
    >>> drives = JointDrives((m, m, m), default_transmissions())
    >>> drives.ratio.round(2).tolist()
    [50.0, 125.66, 125.66]
    """

    motors: tuple[InductionMotorParams, InductionMotorParams, InductionMotorParams]
    transmissions: tuple[Transmission, Transmission, Transmission]

    def __post_init__(self) -> None:
        motors, trs = tuple(self.motors), tuple(self.transmissions)
        if len(motors) != 3 or not all(isinstance(m, InductionMotorParams) for m in motors):
            raise ParameterError(
                "The 'motors' parameter of JointDrives must be three InductionMotorParams. "
                f"Got {self.motors!r} instead."
            )
        if len(trs) != 3 or not all(isinstance(t, Transmission) for t in trs):
            raise ParameterError(
                "The 'transmissions' parameter of JointDrives must be three Transmission. "
                f"Got {self.transmissions!r} instead."
            )
        if trs[0].kind != "gear" or trs[1].kind != "leadscrew" or trs[2].kind != "leadscrew":
            raise ParameterError(
                "The 'transmissions' of JointDrives must be (gear, leadscrew, leadscrew) for the "
                f"RPP arm. Got {[t.kind for t in trs]} instead."
            )
        object.__setattr__(self, "motors", motors)
        object.__setattr__(self, "transmissions", trs)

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
        """Effective efficiency of each transmission at motor-side power ``power_W`` (..., 3)."""
        eta = np.array([t.efficiency for t in self.transmissions])
        p0 = np.array([t.power_scale_W for t in self.transmissions])
        return effective_efficiency(power_W, eta, p0)

    def joint_effort(self, T_e: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Joint torque/forces from motor torques ``T_e`` (..., 3): :func:`rplik.drives.joint_effort`."""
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
        """The drive-train law's numbers, one row each, a column per joint: ``(6, 3)``.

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
    ``(3,)`` or ``(n, 3)`` and validate nothing (the constructor checks the types once).

    Parameters
    ----------
    arm : CylindricalManipulator
        The arm.
    drives : JointDrives
        Motors and transmissions.

    Attributes
    ----------
    packed : numpy.ndarray, shape (31,)
        Every number of the plant law, read-only, for the compiled plant of
        :func:`rplik.ctrl.integrate.integrate_sampled`: the arm's
        :meth:`~rplik.manipulator.CylindricalManipulator.packed_parameters` (13), then the rows
        of :meth:`JointDrives.law_table` (``r``, ``log η``, ``J``, ``B``, ``b``, ``P0``; 3 each).

    Examples
    --------
    >>> drives = default_drives()
    >>> model = PlantModel(CylindricalManipulator(), drives)
    >>> q, qd, te = np.array([[0.0, 0.3, 0.4]]), np.zeros((1, 3)), np.array([[0.0, 3.2, 0.0]])
    >>> bool(np.allclose(model.accelerations(q, qd, te),
    ...                  joint_accelerations(model.arm, drives, q, qd, te)[0]))
    True
    """

    __slots__ = ("arm", "bm", "bt", "drives", "jm", "law", "log_eta", "p0", "packed", "r")

    def __init__(self, arm: CylindricalManipulator, drives: JointDrives) -> None:
        _check_types(arm, drives, "PlantModel")
        self.arm, self.drives = arm, drives
        self.law = drives._law()  # the drive-train law's numbers, for joint_efforts
        # every number of the plant law, once, for the compiled plant (rplik.ctrl._sampled)
        self.packed = np.concatenate([arm.packed_parameters(), drives.law_table().ravel()])
        self.packed.setflags(write=False)
        self.r, self.log_eta, self.jm, self.bm, self.bt, self.p0 = self.packed[13:].reshape(6, 3)

    def _terms(self, q, qd, te):  # type: ignore[no-untyped-def]
        r = self.r
        eta = smooth_efficiency(te * r * qd, self.log_eta, self.p0)
        single = q.ndim == 1
        m_arm, h = (
            self.arm.inertia_and_bias(q[None], qd[None])
            if single
            else (self.arm.inertia_and_bias(q, qd))
        )
        if single:
            m_arm, h = m_arm[0], h[0]
        reflected, force = drive_terms(eta, te, qd, r, self.jm, self.bm, self.bt)
        m = m_arm + reflected[..., None] * _EYE3  # + diag(η r² J)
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
        qd, qdd : numpy.ndarray, shape (3,) or (n, 3)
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
    if not isinstance(arm, CylindricalManipulator):
        raise ParameterError(
            f"The 'arm' argument of {owner} must be a CylindricalManipulator. "
            f"Got {type(arm).__name__} instead."
        )
    if not isinstance(drives, JointDrives):
        raise ParameterError(
            f"The 'drives' argument of {owner} must be a JointDrives. "
            f"Got {type(drives).__name__} instead."
        )


def arm_plant(
    arm: CylindricalManipulator, drives: JointDrives, *, name: str = "arm"
) -> control.NonlinearIOSystem:
    """The arm with its drive trains as a :func:`control.nlsys`.

    Parameters
    ----------
    arm : CylindricalManipulator
        The arm (its friction, if any, is part of the plant).
    drives : JointDrives
        Motors and transmissions.
    name : str, optional
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``T_e[0..2]`` (N·m, motor electromagnetic torques);
        states ``q[0..2], qd[0..2]``;
        outputs ``q[0..2]`` (rad, m, m), ``qd[0..2]`` (rad/s, m/s, m/s) and
        ``omega_m[0..2]`` (motor speeds, rad/s). Parameters ``arm`` and ``drives`` (default:
        the arguments) may be overridden in ``control.input_output_response(..., params=)``.

    Examples
    --------
    >>> from rplik.drives import load_motor, default_transmissions
    >>> m = load_motor("Imc112M04", temperature_C=95.0)
    >>> plant = arm_plant(CylindricalManipulator(), JointDrives((m, m, m), default_transmissions()))
    >>> plant.ninputs, plant.nstates, plant.noutputs
    (3, 6, 9)
    """
    model = PlantModel(arm, drives)
    cache = [model]  # the model of the last params seen (input_output_response repeats them)

    def current(prm):  # type: ignore[no-untyped-def]
        a, d = prm.get("arm", model.arm), prm.get("drives", model.drives)
        if a is not cache[0].arm or d is not cache[0].drives:
            cache[0] = model if (a is model.arm and d is model.drives) else PlantModel(a, d)
        return cache[0]

    def updfcn(t, x, u, prm):
        return np.concatenate([x[3:], current(prm).accelerations(x[:3], x[3:], u)])

    def outfcn(t, x, u, prm):
        return np.concatenate([x, current(prm).r * x[3:]])

    return control.nlsys(
        updfcn,
        outfcn,
        inputs=vector_signals("T_e"),
        outputs=[*vector_signals("q"), *vector_signals("qd"), *vector_signals("omega_m")],
        states=[*vector_signals("q"), *vector_signals("qd")],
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


def default_drives(motor: str = "Imc112M04", temperature_C: float = 95.0) -> JointDrives:
    """rplik's drive trains for the paper's arm: three equal motors, gear + two lead screws.

    The rotor friction ``B`` is set from the record's friction loss at rated speed
    (``B = P_friction / ω_rated²``) when the record has rated data.

    Parameters
    ----------
    motor : str, optional
        A :func:`rplik.drives.list_motors` name (default the 4 kW ``"Imc112M04"``).
    temperature_C : float, optional
        Winding temperature, degC (records without temperature data are used as stored).

    Returns
    -------
    JointDrives

    Examples
    --------
    >>> d = default_drives()
    >>> d.motors[0].name, round(d.motors[0].B, 5)
    ('Imc112M04', 0.00267)
    """
    m = load_motor(motor)
    if m.rated is not None:
        m = m.at_temperature(temperature_C)
        w = m.rated.n_rpm * 2.0 * math.pi / 60.0
        m = dataclasses.replace(m, B=m.rated.P_friction_W / w**2)
    return JointDrives((m, m, m), default_transmissions())
