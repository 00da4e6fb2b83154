"""Transmissions between a motor shaft and a manipulator joint.

A gear (revolute joint) or a lead screw (prismatic joint) is rigid with ratio
``r = dθ_m / dq``: rad/rad for a gear of ratio ``N`` (``r = N``), rad/m for a screw of lead
``l`` behind a reduction ``N`` (``r = 2π N / l``).  Power flows with efficiency ``η``: the
joint receives ``τ = η_eff r T_t`` from the torque ``T_t`` entering the transmission, with
``η_eff = η`` while the motor drives the joint and ``1/η`` while the joint back-drives the
motor.  The switch is smoothed as ``η_eff = η ** tanh(P / P0)`` over the motor-side power
``P`` (W), so the simulated dynamics stay differentiable.  Viscous friction ``b`` acts on
the joint side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import check_choice, check_in_interval, check_positive
from rplik.exceptions import ParameterError

__all__ = [
    "Transmission",
    "default_transmissions",
    "effective_efficiency",
    "smooth_efficiency",
]


@dataclass(frozen=True)
class Transmission:
    """A rigid gear or lead-screw transmission with efficiency and viscous friction.

    Parameters
    ----------
    kind : {"gear", "leadscrew"}
        Gear for a revolute joint, lead screw for a prismatic one.
    gear_ratio : float, optional
        Reduction ``N`` (motor revolutions per joint revolution, or per screw revolution), > 0.
    lead_m_per_rev : float or None, optional
        Lead of the screw, m per screw revolution (required for ``"leadscrew"``).
    efficiency : float, optional
        Forward efficiency ``η`` in (0, 1].
    viscous : float, optional
        Joint-side viscous friction, N·m·s/rad (gear) or N·s/m (screw), >= 0.
    J_extra : float, optional
        Inertia of the transmission referred to the motor shaft (screw, coupling), kg·m².
    power_scale_W : float, optional
        ``P0`` of the smooth efficiency switch, W.

    Examples
    --------
    >>> tr = Transmission("leadscrew", lead_m_per_rev=0.05)
    >>> round(tr.ratio, 3)
    125.664
    >>> round(float(tr.joint_position(tr.motor_angle(0.2))), 12)
    0.2
    """

    kind: str
    gear_ratio: float = 1.0
    lead_m_per_rev: float | None = None
    efficiency: float = 1.0
    viscous: float = 0.0
    J_extra: float = 0.0
    power_scale_W: float = 5.0

    def __post_init__(self) -> None:
        owner = "Transmission"
        check_choice(self.kind, "kind", ("gear", "leadscrew"), owner)
        check_positive(self.gear_ratio, "gear_ratio", owner)
        if self.kind == "leadscrew":
            if self.lead_m_per_rev is None:
                raise ParameterError(f"The 'lead_m_per_rev' parameter of {owner} is required.")
            check_positive(self.lead_m_per_rev, "lead_m_per_rev", owner)
        elif self.lead_m_per_rev is not None:
            raise ParameterError(
                f"The 'lead_m_per_rev' parameter of {owner} only applies to a lead screw. "
                f"Got {self.lead_m_per_rev!r} for a gear."
            )
        check_in_interval(self.efficiency, "efficiency", 0.0, 1.0, owner, closed="right")
        check_positive(self.viscous, "viscous", owner, strict=False)
        check_positive(self.J_extra, "J_extra", owner, strict=False)
        check_positive(self.power_scale_W, "power_scale_W", owner)

    @property
    def ratio(self) -> float:
        """``r = dθ_m/dq``: rad/rad (gear) or rad/m (lead screw)."""
        if self.kind == "gear":
            return float(self.gear_ratio)
        return 2.0 * math.pi * self.gear_ratio / float(self.lead_m_per_rev)

    def motor_angle(self, q: ArrayLike) -> NDArray[np.float64]:
        """Motor shaft angle ``r q``, rad, for joint position ``q`` (rad or m)."""
        return self.ratio * np.asarray(q, dtype=float)

    def joint_position(self, theta_m: ArrayLike) -> NDArray[np.float64]:
        """Joint position ``θ_m / r`` (rad or m) for motor angle ``theta_m`` (rad)."""
        return np.asarray(theta_m, dtype=float) / self.ratio

    def effective_efficiency(self, power_W: ArrayLike) -> NDArray[np.float64]:
        """``η ** tanh(P / P0)``: ``η`` while driving (P > 0), ``1/η`` while back-driven.

        Examples
        --------
        >>> tr = Transmission("gear", gear_ratio=50.0, efficiency=0.9)
        >>> np.round(tr.effective_efficiency([1e3, -1e3]), 6).tolist()
        [0.9, 1.111111]
        """
        return effective_efficiency(power_W, self.efficiency, self.power_scale_W)


def effective_efficiency(
    power_W: ArrayLike, efficiency: ArrayLike, power_scale_W: ArrayLike
) -> NDArray[np.float64]:
    """The smoothed efficiency law ``η ** tanh(P / P0)`` (the one place it is written).

    ``η`` while the motor drives the joint (``P >> P0``), ``1/η`` while the joint back-drives
    the motor (``P << -P0``). Unchecked and broadcasting, so a simulator's inner loop calls it
    with the three joints' ``η`` and ``P0`` at once.

    Parameters
    ----------
    power_W : array_like
        Motor-side power ``P``, W.
    efficiency : array_like
        Forward efficiency ``η`` in (0, 1].
    power_scale_W : array_like
        ``P0`` of the smooth switch, W.

    Returns
    -------
    numpy.ndarray
        The effective efficiency, broadcast shape of the arguments.

    Examples
    --------
    >>> np.round(effective_efficiency([1e3, -1e3, 0.0], 0.9, 5.0), 6).tolist()
    [0.9, 1.111111, 1.0]
    """
    return smooth_efficiency(np.asarray(power_W, dtype=float), np.log(efficiency), power_scale_W)


def smooth_efficiency(
    power_W: NDArray[np.float64], log_efficiency: ArrayLike, power_scale_W: ArrayLike
) -> NDArray[np.float64]:
    """:func:`effective_efficiency` from ``log(η)``, unconverted: for an inner loop.

    Examples
    --------
    >>> float(smooth_efficiency(np.array(1e3), np.log(0.9), 5.0)) == 0.9
    True
    """
    return np.exp(log_efficiency * np.tanh(power_W / power_scale_W))


def default_transmissions() -> tuple[Transmission, Transmission, Transmission]:
    """The transmissions rplik uses for the paper's RPP arm (see docs/drives.md).

    Joint 1: gear ``N = 50``, η = 0.9 (50 deg/s at the joint is 417 rpm at the motor).
    Joints 2 and 3: ball screws of lead 50 mm, η = 0.9 (1 m/s is 1200 rpm at the motor).

    Returns
    -------
    tuple of Transmission
        One per joint; ``ratio`` in rad/rad (joint 1) and rad/m (joints 2 and 3).

    Examples
    --------
    >>> [round(t.ratio, 2) for t in default_transmissions()]
    [50.0, 125.66, 125.66]
    """
    return (
        Transmission("gear", gear_ratio=50.0, efficiency=0.9, viscous=2.0),
        Transmission("leadscrew", lead_m_per_rev=0.05, efficiency=0.9, viscous=20.0),
        Transmission("leadscrew", lead_m_per_rev=0.05, efficiency=0.9, viscous=20.0),
    )
