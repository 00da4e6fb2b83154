"""The drive-train law between a motor's torque (or current) and the effort at its joint.

A motor of rotor inertia ``J`` (kg·m², the transmission's own inertia on the motor shaft
included) and viscous friction ``B`` (N·m·s/rad) drives its joint through a rigid
transmission of ratio ``r = dθ_m/dq`` (:class:`rplik.drives.Transmission`: ``N`` for a gear,
``2π N / lead`` for a lead screw) and efficiency ``η``, with viscous friction ``b`` on the
joint side. From the electromagnetic torque ``T_e = k_t i`` (``k_t`` in N·m/A, ``i`` the
torque-producing current, A) the joint receives

``τ = η_eff r (T_e - J r q̈ - B r q̇) - b q̇``

with ``η_eff`` the transmission's effective efficiency at the motor power ``P = T_e r q̇``
(:func:`rplik.drives.effective_efficiency`): ``η`` while the motor drives the joint
(motoring, ``P > 0``), ``1/η`` while the joint back-drives the motor (generating, ``P < 0``),
switched smoothly over ``P0``. This module is the one place the law is written:
:class:`rplik.ctrl.PlantModel` (the efforts of the simulated arm, which its logs record) and
:func:`rplik.identification.rpp_signals` (efforts from logged currents) call it.

:func:`joint_effort` evaluates it; :func:`motor_torque` inverts it for ``T_e`` (a safeguarded
Newton iteration inside the bracket that ``η ≤ η_eff ≤ 1/η`` gives, so it always converges);
:class:`DriveTrain` holds one joint's numbers and converts currents both ways.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba.extending import register_jitable
from numpy.typing import ArrayLike, NDArray

from rplik._validation import check_positive
from rplik.drives.transmission import Transmission, smooth_efficiency
from rplik.exceptions import ParameterError

__all__ = ["DriveTrain", "joint_effort", "motor_torque"]

# the efficiency law, called by drive_effort, compiles inside its twin (rplik._jit.law_kernel);
# in Python it stays the plain numpy function
register_jitable(smooth_efficiency)

_MAX_ITERATIONS = 100
_RTOL = 1e-13


def joint_effort(
    T_e: ArrayLike,
    qd: ArrayLike,
    qdd: ArrayLike,
    *,
    ratio: ArrayLike,
    efficiency: ArrayLike,
    rotor_inertia: ArrayLike,
    rotor_friction: ArrayLike = 0.0,
    joint_viscous: ArrayLike = 0.0,
    power_scale_W: ArrayLike = 5.0,
) -> NDArray[np.float64]:
    """Joint effort ``τ = η_eff r (T_e - J r q̈ - B r q̇) - b q̇`` (unchecked, broadcasting).

    Parameters
    ----------
    T_e : array_like
        Electromagnetic motor torque, N·m.
    qd, qdd : array_like
        Joint velocity (rad/s or m/s) and acceleration (rad/s² or m/s²).
    ratio : array_like
        Transmission ratio ``r``: rad/rad (gear) or rad/m (lead screw).
    efficiency : array_like
        Forward efficiency ``η`` in (0, 1]: ``η`` applies while motoring, ``1/η`` while
        generating (back-driven).
    rotor_inertia : array_like
        Inertia on the motor shaft ``J``, kg·m².
    rotor_friction : array_like, optional
        Viscous friction of the rotor ``B``, N·m·s/rad.
    joint_viscous : array_like, optional
        Joint-side viscous friction of the transmission ``b``: N·m·s/rad or N·s/m.
    power_scale_W : array_like, optional
        ``P0`` of the smooth motoring/generating switch, W.

    Returns
    -------
    numpy.ndarray
        Joint torque (N·m) or force (N), the broadcast shape of the arguments.

    Examples
    --------
    A 50 mm/rev ball screw (``r = 2π/0.05 = 125.66`` rad/m) at rest turns 1 N·m into 125.66 N
    with no losses, and 90 % of that while motoring:

    >>> r = Transmission("leadscrew", lead_m_per_rev=0.05).ratio
    >>> round(float(joint_effort(1.0, 0.0, 0.0, ratio=r, efficiency=1.0, rotor_inertia=0.0)), 3)
    125.664
    >>> round(float(joint_effort(1.0, 1.0, 0.0, ratio=r, efficiency=0.9, rotor_inertia=0.0)), 3)
    113.097
    """
    T_e, qd, qdd = (np.asarray(x, dtype=float) for x in (T_e, qd, qdd))
    r = np.asarray(ratio, dtype=float)
    log_eta = np.log(efficiency)
    return drive_effort(
        T_e, qd, qdd, r, log_eta, rotor_inertia, rotor_friction, joint_viscous, power_scale_W
    )


def drive_effort(  # type: ignore[no-untyped-def]
    T_e, qd, qdd, ratio, log_efficiency, rotor_inertia, rotor_friction, joint_viscous, power_scale_W
):
    """The law of :func:`joint_effort` on floats or arrays, from ``log(η)``: written only here.

    Unchecked and unconverted, with numpy semantics: :func:`joint_effort` calls it on arrays,
    a compiled controller step (:func:`rplik._jit.law_kernel` of this function) on one joint's
    floats. Arguments as in :func:`joint_effort`, with ``log_efficiency = log(η)``.

    Examples
    --------
    >>> round(float(drive_effort(1.0, 1.0, 0.0, 50.0, np.log(0.9), 0.0, 0.0, 0.0, 5.0)), 6)
    45.0
    """
    eta = smooth_efficiency(T_e * ratio * qd, log_efficiency, power_scale_W)
    torque = T_e - rotor_inertia * ratio * qdd - rotor_friction * ratio * qd
    return eta * ratio * torque - joint_viscous * qd


def motor_torque(
    tau: ArrayLike,
    qd: ArrayLike,
    qdd: ArrayLike,
    *,
    ratio: ArrayLike,
    efficiency: ArrayLike,
    rotor_inertia: ArrayLike,
    rotor_friction: ArrayLike = 0.0,
    joint_viscous: ArrayLike = 0.0,
    power_scale_W: ArrayLike = 5.0,
) -> NDArray[np.float64]:
    """The motor torque ``T_e`` that makes :func:`joint_effort` equal ``tau`` (unchecked).

    With ``L = τ + b q̇`` the effort the transmission must deliver and ``c = J r q̈ + B r q̇`` the
    rotor's own torque, ``T_e = c + L / (η_eff r)``; since ``η ≤ η_eff ≤ 1/η``, the root lies
    between ``c + η L / r`` and ``c + L / (η r)``, where Newton steps that leave the bracket are
    replaced by bisection. The result satisfies ``joint_effort(T_e) = τ`` to about 1e-13
    relative. The root is unique where the rotor's own torque ``c`` is small against the load
    (``T_e`` and ``T_e - c`` of one sign) and ``η > 0.11``; while ``c`` dominates, ``η_eff`` taken
    at ``T_e r q̇`` lets a motoring and a generating torque give the same effort, and either
    may be returned.

    Parameters
    ----------
    tau : array_like
        Joint torque (N·m) or force (N).
    qd, qdd, ratio, efficiency, rotor_inertia, rotor_friction, joint_viscous, power_scale_W
        As in :func:`joint_effort`.

    Returns
    -------
    numpy.ndarray
        Electromagnetic motor torque, N·m, the broadcast shape of the arguments.

    Examples
    --------
    >>> kw = dict(ratio=50.0, efficiency=0.9, rotor_inertia=0.008, rotor_friction=0.003)
    >>> t_e = motor_torque(100.0, 1.0, 2.0, **kw)
    >>> round(float(joint_effort(t_e, 1.0, 2.0, **kw)), 9)
    100.0
    """
    tau, qd, qdd = (np.asarray(x, dtype=float) for x in (tau, qd, qdd))
    r = np.asarray(ratio, dtype=float)
    shape = np.broadcast_shapes(
        tau.shape,
        qd.shape,
        qdd.shape,
        r.shape,
        *(np.shape(x) for x in (efficiency, rotor_inertia, rotor_friction, joint_viscous)),
        np.shape(power_scale_W),
    )
    eta0, p0 = (
        np.broadcast_to(np.asarray(x, dtype=float), shape) for x in (efficiency, power_scale_W)
    )
    r, qd = np.broadcast_to(r, shape), np.broadcast_to(qd, shape)
    load = np.broadcast_to(tau + joint_viscous * qd, shape)
    c = np.broadcast_to(rotor_inertia * r * qdd + rotor_friction * r * qd, shape)
    a, b = c + eta0 * load / r, c + load / (eta0 * r)
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    # h(T) = η_eff r (T - c) - L is <= 0 at lo and >= 0 at hi, whatever the sign of L
    log_eta = np.log(eta0)
    t_e = c + load / r
    tol = _RTOL * np.abs(load)
    for _ in range(_MAX_ITERATIONS):
        th = np.tanh(t_e * r * qd / p0)
        eta = np.exp(log_eta * th)
        h = eta * r * (t_e - c) - load
        if np.all(np.abs(h) <= tol):
            break
        below = h < 0.0
        lo, hi = np.where(below, t_e, lo), np.where(below, hi, t_e)
        slope = r * eta * (1.0 + (t_e - c) * log_eta * r * qd * (1.0 - th * th) / p0)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = t_e - h / slope
        inside = np.isfinite(step) & (step > lo) & (step < hi)
        t_e = np.where(np.abs(h) <= tol, t_e, np.where(inside, step, 0.5 * (lo + hi)))
    return t_e


@dataclass(frozen=True)
class DriveTrain:
    """One joint's motor and transmission: currents to joint efforts and back.

    Parameters
    ----------
    transmission : Transmission
        Gear or lead screw: ratio, efficiency ``η``, joint-side viscous friction ``b`` and
        the ``P0`` of the motoring/generating switch.
    rotor_inertia : float
        Inertia on the motor shaft, kg·m², >= 0 (the transmission's ``J_extra`` is added).
    rotor_friction : float, optional
        Viscous friction of the rotor, N·m·s/rad, >= 0.
    torque_constant : float or None, optional
        ``k_t`` of the drive, N·m/A (non-zero; negative for a reversed sign convention);
        needed by :meth:`effort_from_current` and :meth:`current`.

    Examples
    --------
    The screw joint 2 of the shipped closed-loop logs at rest holding 357 N:

    >>> tr = Transmission("leadscrew", lead_m_per_rev=0.05, efficiency=0.9)
    >>> dt = DriveTrain(tr, rotor_inertia=0.008, torque_constant=2.827)
    >>> i = dt.current(357.0, 0.0, 0.0)
    >>> round(float(i), 4), round(float(dt.effort_from_current(i, 0.0, 0.0)), 9)
    (1.0049, 357.0)
    """

    transmission: Transmission
    rotor_inertia: float
    rotor_friction: float = 0.0
    torque_constant: float | None = None

    def __post_init__(self) -> None:
        owner = "DriveTrain"
        if not isinstance(self.transmission, Transmission):
            raise ParameterError(
                f"The 'transmission' parameter of {owner} must be a Transmission. "
                f"Got {type(self.transmission).__name__} instead."
            )
        check_positive(self.rotor_inertia, "rotor_inertia", owner, strict=False)
        check_positive(self.rotor_friction, "rotor_friction", owner, strict=False)
        if self.torque_constant is not None:
            k = self.torque_constant
            if isinstance(k, bool) or not isinstance(k, (int, float, np.integer, np.floating)):
                raise ParameterError(
                    f"The 'torque_constant' parameter of {owner} must be a finite non-zero "
                    f"float. Got {k!r} instead."
                )
            if not math.isfinite(float(k)) or float(k) == 0.0:
                raise ParameterError(
                    f"The 'torque_constant' parameter of {owner} must be a finite non-zero "
                    f"float. Got {k!r} instead."
                )

    def _law(self) -> dict[str, float]:
        tr = self.transmission
        return {
            "ratio": tr.ratio,
            "efficiency": tr.efficiency,
            "rotor_inertia": self.rotor_inertia + tr.J_extra,
            "rotor_friction": self.rotor_friction,
            "joint_viscous": tr.viscous,
            "power_scale_W": tr.power_scale_W,
        }

    def _k_t(self, what: str) -> float:
        if self.torque_constant is None:
            raise ParameterError(f"DriveTrain.{what} needs the 'torque_constant' parameter.")
        return float(self.torque_constant)

    def effort(self, T_e: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Joint effort (N·m or N) from the motor torque ``T_e`` (N·m): :func:`joint_effort`."""
        return joint_effort(T_e, qd, qdd, **self._law())

    def torque(self, tau: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Motor torque (N·m) that produces the joint effort ``tau``: :func:`motor_torque`."""
        return motor_torque(tau, qd, qdd, **self._law())

    def effort_from_current(
        self, current_A: ArrayLike, qd: ArrayLike, qdd: ArrayLike
    ) -> NDArray[np.float64]:
        """Joint effort (N·m or N) from the torque-producing current (A), ``T_e = k_t i``."""
        k_t = self._k_t("effort_from_current")
        return self.effort(k_t * np.asarray(current_A, dtype=float), qd, qdd)

    def current(self, tau: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Torque-producing current (A) that produces the joint effort ``tau`` (N·m or N)."""
        k_t = self._k_t("current")
        return self.torque(tau, qd, qdd) / k_t
