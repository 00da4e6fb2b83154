"""The one robot-model protocol that control, simulation and identification program against.

:class:`RobotModel` is what a rigid-body model of a serial robot must offer: its joints, the
terms of ``M(q) q̈ + C(q, q̇) q̇ + G(q) + F(q̇) = τ``, the inverse and forward dynamics, and
the linear-in-the-parameters regressor with its link, friction and drive columns and the
base parameters. :class:`rplik.CylindricalManipulator` (the paper's RPP arm, closed form) and
:class:`rplik.robots.SerialManipulator` (any serial robot, on Pinocchio) both satisfy it, so
:mod:`rplik.ctrl` and :mod:`rplik.simulate` take either. It is a structural
:class:`typing.Protocol`: neither model imports it, and ``isinstance(model, RobotModel)``
checks that the members exist (not their signatures).

Conventions shared by every member: a method takes one configuration ``(nj,)`` or a
trajectory ``(n, nj)`` (time first) and returns the matching shape; joint ``j`` is revolute
(``"R"``, rad, N·m) or prismatic (``"P"``, m, N). :meth:`RobotModel.inertia_and_bias` is the
one **unchecked** entry, for a simulator's inner loop.

The motors and transmissions that drive the joints are not part of the rigid-body model: the
plant of :mod:`rplik.ctrl` joins a model with a :class:`rplik.ctrl.JointDrives` of one drive
train per joint (its ``drive_parameter_names`` are the regressor's columns for the friction,
offsets and rotor inertia that an identification estimates).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["JOINT_KINDS", "RobotModel"]

#: The joint kinds a model may have: revolute (rad, N·m) and prismatic (m, N).
JOINT_KINDS = ("R", "P")


@runtime_checkable
class RobotModel(Protocol):
    """A serial robot's rigid-body model: joints, dynamics, regressor and base parameters.

    Every method is a pure function of its arguments (no hidden joint state). Units: rad or m
    per joint (:attr:`joint_kinds`), their time derivatives, N·m or N.

    Examples
    --------
    >>> from rplik import CylindricalManipulator
    >>> arm = CylindricalManipulator()
    >>> isinstance(arm, RobotModel), arm.n_joints, arm.joint_kinds
    (True, 3, ('R', 'P', 'P'))
    """

    # ---------------------------------------------------------------- joints
    @property
    def n_joints(self) -> int:
        """Number of joints ``nj``."""
        ...

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Joint names, base to tip."""
        ...

    @property
    def joint_kinds(self) -> tuple[str, ...]:
        """``"R"`` (revolute) or ``"P"`` (prismatic) per joint, base to tip."""
        ...

    @property
    def joint_limits(self) -> NDArray[np.float64]:
        """``[low, high]`` per joint ``(nj, 2)`` (rad or m)."""
        ...

    @property
    def g(self) -> float:
        """Gravitational acceleration, m/s²."""
        ...

    # -------------------------------------------------------------- dynamics
    def inertia(self, q: ArrayLike) -> NDArray[np.float64]:
        """Joint-space inertia ``M(q)`` ``(nj, nj)`` or ``(n, nj, nj)``, symmetric positive definite."""
        ...

    def coriolis(self, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
        """Coriolis matrix ``C(q, q̇)`` with ``dM/dt - 2C`` skew-symmetric."""
        ...

    def gravity(self, q: ArrayLike) -> NDArray[np.float64]:
        """Gravity torques ``G(q)`` ``(nj,)`` or ``(n, nj)``."""
        ...

    def friction(self, qd: ArrayLike) -> NDArray[np.float64]:
        """Friction (and offset) torques ``F(q̇)`` of the model's drive terms."""
        ...

    def bias_torques(self, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
        """``C q̇ + G + F``: the inverse dynamics at zero acceleration."""
        ...

    def inertia_and_bias(
        self, q: NDArray[np.float64], qd: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``M`` ``(n, nj, nj)`` and :meth:`bias_torques` ``(n, nj)`` of ``(n, nj)`` float arrays, unchecked."""
        ...

    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Joint efforts ``τ = M q̈ + C q̇ + G + F``."""
        ...

    def forward_dynamics(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> NDArray[np.float64]:
        """Joint accelerations ``q̈ = M⁻¹ (τ - C q̇ - G - F)``."""
        ...

    # ---------------------------------------------------- linear parameters
    @property
    def parameter_names(self) -> tuple[str, ...]:
        """Names of :attr:`dynamic_parameters`: :attr:`link_parameter_names`, then :attr:`drive_parameter_names`."""
        ...

    @property
    def link_parameter_names(self) -> tuple[str, ...]:
        """The ``10 nj`` standard inertial parameters ``XXj, XYj, XZj, YYj, YZj, ZZj, MXj, MYj, MZj, Mj``."""
        ...

    @property
    def drive_parameter_names(self) -> tuple[str, ...]:
        """The regressor's friction and drive columns (``FV1 ..``, ``FC1 ..``, ...)."""
        ...

    @property
    def dynamic_parameters(self) -> NDArray[np.float64]:
        """All parameters, in the order of :attr:`parameter_names`."""
        ...

    def regressor(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """``Y`` ``(nj, p)`` or ``(n, nj, p)`` with ``inverse_dynamics == Y @ dynamic_parameters``."""
        ...

    @property
    def base_parameter_names(self) -> tuple[str, ...]:
        """Names of :attr:`base_parameters`."""
        ...

    @property
    def base_map(self) -> NDArray[np.float64]:
        """``K`` ``(b, p)``: ``base_parameters == K @ dynamic_parameters``."""
        ...

    @property
    def base_parameters(self) -> NDArray[np.float64]:
        """The ``b`` identifiable combinations of :attr:`dynamic_parameters`."""
        ...

    def base_regressor(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """``Y_b`` ``(nj, b)`` or ``(n, nj, b)`` with ``inverse_dynamics == Y_b @ base_parameters``."""
        ...
