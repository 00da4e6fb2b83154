"""Computed-torque feedforward as a :func:`control.nlsys`.

From the reference ``(q_d, q̇_d, q̈_d)`` the arm needs ``τ_d = M q̈_d + C q̇_d + G (+ F)``
(``arm.inverse_dynamics``; friction optional) plus the transmission's viscous force
``b q̇_d``; the motors must then produce

``T_ff = τ_d / (η_eff r) + J r q̈_d + B r q̇_d``

with ``η_eff`` the transmission efficiency at the motor power ``T_ff r q̇_d`` (``η`` while
driving, ``1/η`` while the load back-drives the motor), found by a few fixed-point
iterations so that the feedforward inverts :func:`rplik.ctrl.arm_plant` exactly.
"""

from __future__ import annotations

import control
import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik.ctrl.plant import JointDrives, vector_signals
from rplik.drives.transmission import smooth_efficiency
from rplik.exceptions import ParameterError
from rplik.manipulator import CylindricalManipulator  # noqa: F401 - the doctests use it
from rplik.model_protocol import RobotModel

__all__ = ["computed_torque", "feedforward_torque", "motor_torques"]

_ETA_ITERATIONS = 8


def feedforward_torque(
    arm: RobotModel,
    drives: JointDrives,
    q: ArrayLike,
    qd: ArrayLike,
    qdd: ArrayLike,
    *,
    include_friction: bool = True,
) -> NDArray[np.float64]:
    """Motor torques that make the arm follow ``(q, qd, qdd)`` exactly (time-first).

    Parameters
    ----------
    arm : RobotModel
        The model used for the feedforward (any number of joints ``nj``).
    drives : JointDrives
        Motors and transmissions, one per joint.
    q, qd, qdd : array_like, shape (nj,) or (n, nj)
        Reference positions, velocities, accelerations (rad, m; /s; /s²).
    include_friction : bool, optional
        Include the arm's friction model ``F(q̇)`` (default True).

    Returns
    -------
    numpy.ndarray, shape like ``q``
        Motor electromagnetic torques, N·m.

    Examples
    --------
    >>> from rplik.drives import load_motor, default_transmissions
    >>> from rplik.ctrl.plant import joint_accelerations
    >>> arm = CylindricalManipulator()
    >>> m = load_motor("Imc112M04", temperature_C=95.0)
    >>> drives = JointDrives((m, m, m), default_transmissions())
    >>> q, qd, qdd = [0.1, 0.3, 0.4], [0.5, 0.2, -0.1], [1.0, -2.0, 0.5]
    >>> t_ff = feedforward_torque(arm, drives, q, qd, qdd)
    >>> np.allclose(joint_accelerations(arm, drives, q, qd, t_ff)[0], qdd, atol=1e-9)
    True
    """
    q2 = np.atleast_2d(np.asarray(q, dtype=float))
    qd2 = np.atleast_2d(np.asarray(qd, dtype=float))
    qdd2 = np.atleast_2d(np.asarray(qdd, dtype=float))
    nj = arm.n_joints
    tau = arm.inverse_dynamics(q2, qd2, qdd2).reshape(-1, nj)
    if not include_friction:
        tau = tau - arm.friction(qd2).reshape(-1, nj)
    t_ff = motor_torques(drives, tau, qd2, qdd2)
    return t_ff[0] if np.ndim(q) == 1 else t_ff


def motor_torques(
    drives: JointDrives, tau: NDArray[np.float64], qd: NDArray[np.float64], qdd: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Motor torques that put the joint efforts ``tau`` into the arm at ``(qd, qdd)`` (unchecked).

    The transmission model from the joint to the motor: ``T = (τ + b q̇) / (η_eff r) + J r q̈ +
    B r q̇``, ``η_eff`` at the motor power ``T r q̇`` (fixed-point iterations, as in
    :func:`feedforward_torque`, which calls it with ``τ`` from the arm model).

    Parameters
    ----------
    drives : JointDrives
        Motors and transmissions.
    tau : numpy.ndarray, shape (n, nj) or (nj,)
        Joint torque/forces the arm must receive (N·m, N, N).
    qd, qdd : numpy.ndarray, shape of ``tau``
        Joint velocities and accelerations (rad, m; /s; /s²).

    Returns
    -------
    numpy.ndarray, shape of ``tau``
        Motor torques, N·m.

    Examples
    --------
    >>> from rplik.ctrl import default_drives
    >>> d = default_drives()
    >>> motor_torques(d, np.array([0.0, 357.0, 0.0]), np.zeros(3), np.zeros(3)).round(4).tolist()
    [0.0, 2.8409, 0.0]
    """
    return motor_torque_law(tau, qd, qdd, *drives.law_table())


def motor_torque_law(  # type: ignore[no-untyped-def]
    tau, qd, qdd, ratio, log_efficiency, rotor_inertia, rotor_friction, joint_viscous, power_scale_W
):
    """The law of :func:`motor_torques` on floats or arrays: the one place it is written.

    ``T = (τ + b q̇) / (η_eff r) + J r q̈ + B r q̇`` with ``η_eff`` at ``T r q̇`` after
    ``_ETA_ITERATIONS`` fixed-point steps; unchecked, numpy semantics, so :func:`motor_torques`
    runs it on arrays and a compiled controller step (:func:`rplik._jit.law_kernel`) on one
    joint's floats. Arguments: the rows of :meth:`rplik.ctrl.JointDrives.law_table`, ``log_efficiency = log(η)``.

    Examples
    --------
    >>> round(float(motor_torque_law(45.0, 1.0, 0.0, 50.0, np.log(0.9), 0.0, 0.0, 0.0, 5.0)), 6)
    1.0
    """
    tau = tau + joint_viscous * qd
    inertial = rotor_inertia * ratio * qdd + rotor_friction * ratio * qd
    t_ff = tau / ratio + inertial
    for _ in range(_ETA_ITERATIONS):  # eta at the motor power T_ff r qd, as in the plant
        eta = smooth_efficiency(t_ff * ratio * qd, log_efficiency, power_scale_W)
        t_ff = tau / (eta * ratio) + inertial
    return t_ff


def computed_torque(
    arm: RobotModel,
    drives: JointDrives,
    *,
    include_friction: bool = True,
    name: str = "ff",
) -> control.NonlinearIOSystem:
    """Computed-torque feedforward as a static :func:`control.nlsys`.

    Parameters
    ----------
    arm : RobotModel
        The model used for the feedforward (pass a perturbed one to study model error).
    drives : JointDrives
        Motors and transmissions.
    include_friction : bool, optional
        Include the arm's friction model.
    name : str, optional
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``q_ref[0..2], qd_ref[0..2], qdd_ref[0..2]``; outputs ``T_ff[0..2]`` (N·m); no
        state. Parameters ``ff_arm``, ``ff_drives``, ``include_friction`` (default: the
        arguments; named apart from the plant's ``arm`` and ``drives``, since python-control
        hands one ``params`` dict to every block of an interconnection) may be overridden in
        ``control.input_output_response(..., params=)``.

    Examples
    --------
    >>> from rplik.drives import load_motor, default_transmissions
    >>> m = load_motor("Imc112M04", temperature_C=95.0)
    >>> ff = computed_torque(CylindricalManipulator(), JointDrives((m, m, m),
    ...                      default_transmissions()))
    >>> ff.ninputs, ff.noutputs, ff.nstates
    (9, 3, 0)
    """
    if not isinstance(arm, RobotModel) or not isinstance(drives, JointDrives):
        raise ParameterError(
            "computed_torque needs a robot model (rplik.model_protocol.RobotModel) and a "
            f"JointDrives. Got {type(arm).__name__} and {type(drives).__name__} instead."
        )
    drives.check_joints(tuple(arm.joint_kinds), "computed_torque")
    nj = arm.n_joints

    def outfcn(t, x, u, prm):
        return feedforward_torque(
            prm.get("ff_arm", arm),
            prm.get("ff_drives", drives),
            u[0:nj],
            u[nj : 2 * nj],
            u[2 * nj : 3 * nj],
            include_friction=prm.get("include_friction", include_friction),
        )

    refs = [vector_signals(name, nj) for name in ("q_ref", "qd_ref", "qdd_ref")]
    return control.nlsys(
        None,
        outfcn,
        inputs=[sig for group in refs for sig in group],
        outputs=vector_signals("T_ff", nj),
        params={"ff_arm": arm, "ff_drives": drives, "include_friction": include_friction},
        name=name,
    )
