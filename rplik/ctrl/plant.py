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

from dataclasses import dataclass

import control
import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik.drives.params import InductionMotorParams
from rplik.drives.transmission import Transmission
from rplik.exceptions import ParameterError
from rplik.manipulator import CylindricalManipulator

__all__ = [
    "COULOMB_SMOOTHING",
    "JointDrives",
    "arm_plant",
    "bias_forces",
    "coulomb_smoothing_correction",
    "joint_accelerations",
]

#: Velocity scale (rad/s, m/s) of the Coulomb friction the *simulated* arm feels:
#: ``Fc tanh(qd / COULOMB_SMOOTHING)`` instead of ``Fc sign(qd)``. A discontinuous right-hand
#: side makes implicit integrators chatter or stall at every velocity reversal; 1 mm/s
#: (1 mrad/s) is below the encoders' velocity resolution at 1 kHz, so the logs cannot tell.
COULOMB_SMOOTHING = 1e-3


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
    return fc * (np.tanh(qd / COULOMB_SMOOTHING) - np.sign(qd))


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
        p = np.asarray(power_W, dtype=float)
        return np.stack(
            [t.effective_efficiency(p[..., j]) for j, t in enumerate(self.transmissions)], axis=-1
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
    q2 = np.atleast_2d(np.asarray(q, dtype=float))
    qd2 = np.atleast_2d(np.asarray(qd, dtype=float))
    te = np.atleast_2d(np.asarray(T_e, dtype=float))
    r, jm, bm, bt = drives.ratio, drives.rotor_inertia, drives.rotor_friction, drives.joint_viscous
    eta = drives.efficiency(te * r * qd2)
    m = arm.inertia(q2)
    m = m.reshape(-1, 3, 3) + np.einsum("ni,ij->nij", eta * r**2 * jm, np.eye(3))
    h = bias_forces(arm, q2, qd2).reshape(-1, 3)
    rhs = eta * r * te - (eta * r**2 * bm + bt) * qd2 - h
    qdd = np.linalg.solve(m, rhs[..., None])[..., 0]
    tau = eta * r * (te - jm * r * qdd - bm * r * qd2) - bt * qd2
    if np.ndim(q) == 1:
        return qdd[0], tau[0]
    return qdd, tau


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
        Inputs ``T_e1, T_e2, T_e3`` (N·m, motor electromagnetic torques);
        states ``q1, q2, q3, qd1, qd2, qd3``;
        outputs ``q1, q2, q3`` (rad, m, m), ``qd1, qd2, qd3`` (rad/s, m/s, m/s) and
        ``omega_m1, omega_m2, omega_m3`` (motor speeds, rad/s).

    Examples
    --------
    >>> from rplik.drives import load_motor, default_transmissions
    >>> m = load_motor("Imc112M04", temperature_C=95.0)
    >>> plant = arm_plant(CylindricalManipulator(), JointDrives((m, m, m), default_transmissions()))
    >>> plant.ninputs, plant.nstates, plant.noutputs
    (3, 6, 9)
    """
    if not isinstance(arm, CylindricalManipulator):
        raise ParameterError(
            f"The 'arm' argument of arm_plant must be a CylindricalManipulator. "
            f"Got {type(arm).__name__} instead."
        )
    if not isinstance(drives, JointDrives):
        raise ParameterError(
            f"The 'drives' argument of arm_plant must be a JointDrives. "
            f"Got {type(drives).__name__} instead."
        )
    r = drives.ratio

    def updfcn(t, x, u, prm):
        qdd, _ = joint_accelerations(arm, drives, x[:3], x[3:], u)
        return np.concatenate([x[3:], qdd])

    def outfcn(t, x, u, prm):
        return np.concatenate([x, r * x[3:]])

    return control.nlsys(
        updfcn,
        outfcn,
        inputs=["T_e1", "T_e2", "T_e3"],
        outputs=[*_names("q"), *_names("qd"), *_names("omega_m")],
        states=[*_names("q"), *_names("qd")],
        name=name,
    )


def _names(prefix: str) -> list[str]:
    return [f"{prefix}{j}" for j in (1, 2, 3)]
