"""Decentralised PD/PID joint feedback as :func:`control.ss` systems, with a gain design.

Per joint ``T_fb = (Kp e + Kd ė + Ki ∫e)``, ``e = q_ref - q``, ``ė = q̇_ref - q̇`` (the
velocity error is formed from the measured joint velocity, so no derivative filter).
Gains are motor torques (N·m) per joint error (rad or m).
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array, check_positive
from rplik.ctrl.plant import JointDrives, vector_signals
from rplik.exceptions import ParameterError
from rplik.manipulator import CylindricalManipulator  # noqa: F401 - the doctests use it
from rplik.model_protocol import RobotModel

__all__ = ["PidGains", "design_gains", "pid_controller"]


@dataclass(frozen=True)
class PidGains:
    """Per-joint PID gains on the motor side.

    Parameters
    ----------
    kp : array_like, shape (nj,)
        N·m/rad (revolute joints), N·m/m (prismatic); >= 0. Its length is the number of
        joints (a scalar: three equal gains, the RPP arm's).
    kd : array_like, shape (nj,)
        N·m·s/rad, N·m·s/m; >= 0 (a scalar: the same for every joint).
    ki : array_like, shape (nj,), optional
        N·m/(rad·s), N·m/(m·s); >= 0 (zero: PD).

    Examples
    --------
    >>> PidGains([1.0, 2.0, 3.0], [0.1, 0.2, 0.3]).is_pd
    True
    """

    kp: NDArray[np.float64]
    kd: NDArray[np.float64]
    ki: NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        kp = np.asarray(self.kp, dtype=float)
        nj = 3 if kp.ndim == 0 else (kp.shape[0] if kp.ndim == 1 else -1)
        if nj < 1:
            raise ParameterError(
                f"The 'kp' parameter of PidGains must be a scalar or a non-empty 1-D array. "
                f"Got shape {kp.shape} instead."
            )
        for key in ("kp", "kd", "ki"):
            val = getattr(self, key)
            if val is None:
                val = np.zeros(nj)
            val = np.asarray(val, dtype=float)
            if val.ndim == 0:
                val = np.full(nj, float(val))
            arr = as_finite_array(val, key, (nj,), "PidGains")
            if np.any(arr < 0):
                raise ParameterError(
                    f"The '{key}' parameter of PidGains must be non-negative. Got {arr.tolist()}."
                )
            arr = arr.copy()
            arr.setflags(write=False)
            object.__setattr__(self, key, arr)

    @property
    def n_joints(self) -> int:
        """Number of joints the gains are for."""
        return int(self.kp.shape[0])

    @property
    def is_pd(self) -> bool:
        """True when every integral gain is zero."""
        return not np.any(self.ki)

    def command(
        self,
        e: NDArray[np.float64],
        ed: NDArray[np.float64],
        feedforward: NDArray[np.float64] | float = 0.0,
        xi: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64]:
        """The control law ``Kp e + Kd ė + T_ff (+ Ki ξ)``, motor torques in N·m (unchecked).

        The one place the law is written as arithmetic (:func:`pid_controller` is its
        state-space realisation); rplik's integrators and the simulation's logged commands
        call it.

        Parameters
        ----------
        e, ed : numpy.ndarray, shape (nj,) or (n, nj)
            Position and velocity errors ``q_ref - q``, ``q̇_ref - q̇`` (rad, m; /s).
        feedforward : numpy.ndarray or float, optional
            Feedforward torque ``T_ff`` added to the feedback, N·m.
        xi : numpy.ndarray, optional
            Integrated position error (rad·s, m·s); ``None`` for a PD.

        Examples
        --------
        >>> g = PidGains([1.0, 2.0, 3.0], [0.1, 0.2, 0.3], [10.0, 0.0, 0.0])
        >>> g.command(np.ones(3), np.zeros(3), 0.5, xi=np.ones(3)).tolist()
        [11.5, 2.5, 3.5]
        """
        t = self.kp * e + self.kd * ed + feedforward
        return t + self.ki * xi if xi is not None else t


def design_gains(
    arm: RobotModel,
    drives: JointDrives,
    *,
    bandwidth: float = 2.0 * np.pi * 2.0,
    integral: bool = False,
    q_nominal: ArrayLike | None = None,
) -> PidGains:
    """Pole placement on the decoupled joint inertias.

    Each joint is treated as ``m_j q̈ = r T`` with ``m_j = M_jj(q_nominal) + η r² J``.
    PD places a double pole at ``-w`` (``Kp = m w² / r``, ``Kd = 2 m w / r``); PID a triple
    pole (``Kp = 3 m w² / r``, ``Kd = 3 m w / r``, ``Ki = m w³ / r``).

    Parameters
    ----------
    arm : RobotModel
        The rigid-body model (any number of joints ``nj``).
    drives : JointDrives
        Motors and transmissions, one per joint.
    bandwidth : float, optional
        ``w``, rad/s (default 2π·2).
    integral : bool, optional
        PID instead of PD.
    q_nominal : array_like, shape (nj,), optional
        Configuration for ``M`` (default: the middle of the joint limits, 0 where a limit is
        infinite).

    Returns
    -------
    PidGains

    Examples
    --------
    >>> from rplik.drives import load_motor, default_transmissions
    >>> m = load_motor("Imc112M04", temperature_C=95.0)
    >>> g = design_gains(CylindricalManipulator(), JointDrives((m, m, m), default_transmissions()))
    >>> bool(np.all(g.kp > 0)), g.is_pd
    (True, True)
    """
    w = check_positive(bandwidth, "bandwidth", "design_gains")
    nj = arm.n_joints
    if q_nominal is None:
        mid = np.asarray(arm.joint_limits, dtype=float).mean(axis=1)
        q_nominal = np.where(np.isfinite(mid), mid, 0.0)
    qn = as_finite_array(q_nominal, "q_nominal", (nj,), "design_gains")
    m = np.diag(arm.inertia(qn)) + drives.reflected_inertia()
    r = drives.ratio
    if integral:
        return PidGains(3 * m * w**2 / r, 3 * m * w / r, m * w**3 / r)
    return PidGains(m * w**2 / r, 2 * m * w / r)


def pid_controller(gains: PidGains, *, name: str = "pid") -> control.StateSpace:
    """The PD/PID feedback as a :func:`control.ss`.

    Parameters
    ----------
    gains : PidGains
        Gains (integral states are present only when some ``ki`` is nonzero).
    name : str, optional
        System name.

    Returns
    -------
    control.StateSpace
        Inputs ``q_ref, qd_ref, q, qd`` (``nj`` each, ``nj = gains.n_joints``); outputs
        ``T_fb[0..nj-1]`` (N·m); states ``xi[0..nj-1]`` (integrated position error) for a PID.
        The same law as :meth:`PidGains.command`.

    Examples
    --------
    >>> pd = pid_controller(PidGains([10.0, 20.0, 30.0], [1.0, 2.0, 3.0]))
    >>> pd.nstates, pd.ninputs, pd.noutputs
    (0, 12, 3)
    """
    if not isinstance(gains, PidGains):
        raise ParameterError(
            f"The 'gains' argument of pid_controller must be a PidGains. Got {type(gains).__name__}."
        )
    nj = gains.n_joints
    kp, kd, ki = np.diag(gains.kp), np.diag(gains.kd), np.diag(gains.ki)
    d = np.hstack([kp, kd, -kp, -kd])
    inputs = [sig for n in ("q_ref", "qd_ref", "q", "qd") for sig in vector_signals(n, nj)]
    if gains.is_pd:
        return control.ss(
            np.zeros((0, 0)),
            np.zeros((0, 4 * nj)),
            np.zeros((nj, 0)),
            d,
            inputs=inputs,
            outputs=vector_signals("T_fb", nj),
            name=name,
        )
    eye = np.eye(nj)
    zero = np.zeros((nj, nj))
    b = np.hstack([eye, zero, -eye, zero])
    return control.ss(
        zero,
        b,
        ki,
        d,
        inputs=inputs,
        outputs=vector_signals("T_fb", nj),
        states=vector_signals("xi", nj),
        name=name,
    )
