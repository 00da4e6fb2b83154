"""Reference trajectories with exact derivatives: the paper's Cartesian helix (Fig. 5).

The paper shows a helix but gives no centre, radius, pitch, duration or sample
rate. rplik's defaults put a 3-turn helix of radius 0.2 m about a vertical axis
0.7 m from the base axis (so that all three joints move, and inside the
workspace of both geometries), climbing 0.3 m in 20 s, sampled at 1 kHz
(20,001 samples): the tip cruises at 0.20 m/s and joint 1 turns at up to
23 deg/s, inside the paper's ranges of 0.1-1 m/s and 5-50 deg/s (Section 6).
The phase accelerates from rest and decelerates to rest with quintic
smoothstep ramps, so velocities and accelerations are continuous and exact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array, check_positive
from rplik.exceptions import ParameterError
from rplik.manipulator import CylindricalManipulator

__all__ = ["HelixSpec", "Trajectory", "demo_helix", "helix"]

_P_COLUMNS = ("px_m", "py_m", "pz_m")
_Q_COLUMNS = ("q1_rad", "q2_m", "q3_m")
_QD_COLUMNS = ("qd1_rad_s", "qd2_m_s", "qd3_m_s")
_QDD_COLUMNS = ("qdd1_rad_s2", "qdd2_m_s2", "qdd3_m_s2")


@dataclass(frozen=True)
class HelixSpec:
    """Parameters of a Cartesian helix about a vertical axis.

    Parameters
    ----------
    centre : tuple of float
        ``(x, y, z)`` of the helix axis at the start height, m.
    radius : float
        Helix radius, m.
    pitch : float
        Rise per turn, m (negative descends).
    turns : float
        Number of turns.
    duration : float
        Total time, s, including the ramps.
    rate_hz : float
        Sample rate, Hz.
    ramp : float
        Duration of each of the start and stop ramps of the phase rate, s
        (0 starts and stops abruptly).

    Examples
    --------
    >>> spec = HelixSpec(duration=10.0, rate_hz=100.0)
    >>> spec.n_samples, spec.radius, spec.centre
    (1001, 0.2, (0.0, 0.7, 0.4))
    """

    centre: tuple[float, float, float] = (0.0, 0.7, 0.4)
    radius: float = 0.2
    pitch: float = 0.1
    turns: float = 3.0
    duration: float = 20.0
    rate_hz: float = 1000.0
    ramp: float = 1.0

    def __post_init__(self) -> None:
        owner = "HelixSpec"
        centre = as_finite_array(self.centre, "centre", (3,), owner)
        object.__setattr__(self, "centre", tuple(float(c) for c in centre))
        for name in ("radius", "turns", "duration", "rate_hz"):
            object.__setattr__(self, name, check_positive(getattr(self, name), name, owner))
        pitch = as_finite_array(self.pitch, "pitch", (), owner)
        object.__setattr__(self, "pitch", float(pitch))
        ramp = check_positive(self.ramp, "ramp", owner, strict=False)
        if 2 * ramp >= self.duration:
            raise ParameterError(
                f"The 'ramp' parameter of {owner} must be shorter than half the duration "
                f"({self.duration / 2:g} s). Got {ramp!r} instead."
            )
        object.__setattr__(self, "ramp", ramp)
        if self.n_samples < 10:
            raise ParameterError(
                f"The helix of {owner} must have at least 10 samples; duration * rate_hz = "
                f"{self.duration * self.rate_hz:g}."
            )

    @property
    def n_samples(self) -> int:
        """Number of samples, ``round(duration * rate_hz) + 1``."""
        return round(self.duration * self.rate_hz) + 1


@dataclass(frozen=True)
class Trajectory:
    """A sampled motion, time first, in Cartesian and joint space.

    Attributes
    ----------
    t : numpy.ndarray, shape (n,)
        Time, s.
    p, pd, pdd : numpy.ndarray, shape (n, 3)
        Tip position (m), velocity (m/s), acceleration (m/s²).
    q, qd, qdd : numpy.ndarray, shape (n, 3)
        Joint values ``[theta1, d2, d3]`` (rad, m, m) and derivatives.

    Examples
    --------
    >>> traj = helix(duration=4.0, rate_hz=50.0, ramp=0.5)
    >>> len(traj), traj.q.shape
    (201, (201, 3))
    >>> list(traj.to_frame().columns[:6])
    ['px_m', 'py_m', 'pz_m', 'q1_rad', 'q2_m', 'q3_m']
    """

    t: NDArray[np.float64]
    p: NDArray[np.float64]
    pd: NDArray[np.float64]
    pdd: NDArray[np.float64]
    q: NDArray[np.float64]
    qd: NDArray[np.float64]
    qdd: NDArray[np.float64]

    def __len__(self) -> int:
        return len(self.t)

    @classmethod
    def from_frame(cls, frame, arm: CylindricalManipulator | None = None) -> Trajectory:  # type: ignore[no-untyped-def]
        """Rebuild a trajectory from a log with ``px_m..pz_m``, ``q``, ``qd`` and ``qdd`` columns.

        Tip velocities and accelerations follow from the joint ones through the
        arm's Jacobian (``pd = J qd``, ``pdd = J qdd + dJ/dt qd``).

        Raises
        ------
        DataFormatError
            If a needed column is missing.
        """
        from rplik.exceptions import DataFormatError

        arm = arm if arm is not None else CylindricalManipulator()
        needed = [*_P_COLUMNS, *_Q_COLUMNS, *_QD_COLUMNS, *_QDD_COLUMNS]
        missing = [c for c in needed if c not in frame.columns]
        if missing:
            raise DataFormatError(
                "The log lacks columns a trajectory needs: " + ", ".join(missing) + "."
            )
        t = frame.index.to_numpy(dtype=float)
        p, q, qd, qdd = (
            frame[list(cols)].to_numpy(dtype=float)
            for cols in (_P_COLUMNS, _Q_COLUMNS, _QD_COLUMNS, _QDD_COLUMNS)
        )
        jac = arm.jacobian(q)
        pd = np.einsum("nij,nj->ni", jac, qd)
        pdd = np.einsum("nij,nj->ni", jac, qdd) + arm.jacobian_dot_qd(q, qd)
        return cls(t, p, pd, pdd, q, qd, qdd)

    def to_frame(self):  # type: ignore[no-untyped-def]
        """The trajectory as a :class:`pandas.DataFrame` in the encoder-log schema.

        Columns ``px_m, py_m, pz_m``, ``q1_rad, q2_m, q3_m``,
        ``qd1_rad_s, qd2_m_s, qd3_m_s``, ``qdd1_rad_s2, qdd2_m_s2, qdd3_m_s2``;
        index ``t_s``.
        """
        import pandas as pd

        columns = {
            "px_m": self.p[:, 0],
            "py_m": self.p[:, 1],
            "pz_m": self.p[:, 2],
            "q1_rad": self.q[:, 0],
            "q2_m": self.q[:, 1],
            "q3_m": self.q[:, 2],
            "qd1_rad_s": self.qd[:, 0],
            "qd2_m_s": self.qd[:, 1],
            "qd3_m_s": self.qd[:, 2],
            "qdd1_rad_s2": self.qdd[:, 0],
            "qdd2_m_s2": self.qdd[:, 1],
            "qdd3_m_s2": self.qdd[:, 2],
        }
        return pd.DataFrame(columns, index=pd.Index(self.t, name="t_s"))


def _phase(t: NDArray[np.float64], spec: HelixSpec) -> tuple[NDArray, NDArray, NDArray]:
    """Phase angle and its two derivatives: a rate that ramps 0 -> w -> 0 by smoothsteps."""
    ramp, total = spec.ramp, spec.duration
    angle = 2 * np.pi * spec.turns
    if ramp == 0:
        rate = angle / total
        return rate * t, np.full_like(t, rate), np.zeros_like(t)
    # The rate is w * S(u) on each ramp (S the quintic smoothstep), w in between.
    # Integral of S over a ramp is ramp / 2, so the total angle is w * (total - ramp).
    w = angle / (total - ramp)

    def s(u):  # type: ignore[no-untyped-def]
        return ((6 * u - 15) * u + 10) * u**3

    def s_int(u):  # type: ignore[no-untyped-def]
        return ((u - 3) * u + 2.5) * u**4

    def s_dot(u):  # type: ignore[no-untyped-def]
        return 30 * u**2 * (u - 1) ** 2

    phase = np.empty_like(t)
    rate = np.empty_like(t)
    accel = np.empty_like(t)
    up = t < ramp
    down = t > total - ramp
    mid = ~(up | down)
    u = t[up] / ramp
    phase[up] = w * ramp * s_int(u)
    rate[up] = w * s(u)
    accel[up] = w * s_dot(u) / ramp
    phase[mid] = w * (ramp / 2 + (t[mid] - ramp))
    rate[mid] = w
    accel[mid] = 0.0
    v = (total - t[down]) / ramp
    phase[down] = angle - w * ramp * s_int(v)
    rate[down] = w * s(v)
    accel[down] = -w * s_dot(v) / ramp
    return phase, rate, accel


def helix(
    arm: CylindricalManipulator | None = None,
    spec: HelixSpec | None = None,
    **overrides: ArrayLike,
) -> Trajectory:
    """The paper's helical reference trajectory, in Cartesian and joint space.

    Parameters
    ----------
    arm : CylindricalManipulator, optional
        The arm whose inverse kinematics give the joint trajectory. Default: the
        paper-geometry arm.
    spec : HelixSpec, optional
        The helix; keyword ``overrides`` change single fields of the default.

    Returns
    -------
    Trajectory
        Exact positions, velocities and accelerations.

    Raises
    ------
    WorkspaceError
        If any point of the helix is outside the arm's workspace.

    Examples
    --------
    >>> traj = helix(duration=10.0, rate_hz=100.0)
    >>> len(traj), traj.p.shape
    (1001, (1001, 3))
    >>> bool(abs(traj.qd[0]).max() == 0.0)  # starts at rest
    True
    """
    arm = arm if arm is not None else CylindricalManipulator()
    if spec is None:
        spec = HelixSpec(**overrides)  # type: ignore[arg-type]
    elif overrides:
        raise ParameterError("helix() takes either 'spec' or keyword overrides, not both.")
    t = np.linspace(0.0, spec.duration, spec.n_samples)
    phase, rate, accel = _phase(t, spec)
    cx, cy, cz = spec.centre
    r, rise = spec.radius, spec.pitch / (2 * np.pi)
    c, s = np.cos(phase), np.sin(phase)
    p = np.column_stack([cx + r * c, cy + r * s, cz + rise * phase])
    pd = np.column_stack([-r * s * rate, r * c * rate, rise * rate])
    pdd = np.column_stack(
        [
            -r * c * rate**2 - r * s * accel,
            -r * s * rate**2 + r * c * accel,
            rise * accel,
        ]
    )
    q, qd, qdd = arm.ikine_motion(p, pd, pdd)
    return Trajectory(t, p, pd, pdd, q, qd, qdd)


def demo_helix(
    duration: float = 15.0,
    rate_hz: float = 1000.0,
    *,
    turns: float = 1.0,
    rise: float = 0.5,
    d2_start: float = 0.1,
    d3: float = 0.45,
) -> tuple[NDArray[np.float64], ...]:
    """A helix in joint space, with a quintic time scaling (rest to rest).

    The cylindrical arm draws a helix about its own base axis when ``theta1`` turns, ``d2``
    rises and ``d3`` is constant: a quick joint-space reference for the drives. The
    reproduction's Cartesian helix (off the base axis, inside the joint limits) is
    :func:`rplik.trajectory.helix`. With ``turns = 1`` ``theta1`` runs from 0 to 2 pi,
    beyond the default joint-1 limits of ``ikine``; the dynamics do not depend on ``theta1``.

    Parameters
    ----------
    duration : float
        s.
    rate_hz : float
        Sample rate, Hz.
    turns : float
        Revolutions of joint 1.
    rise : float
        Rise of joint 2, m.
    d2_start, d3 : float
        Start height (m) and constant radial extension (m).

    Returns
    -------
    t, q, qd, qdd : numpy.ndarray
        ``(n,)`` and ``(n, 3)`` arrays (rad, m; /s; /s²).

    Examples
    --------
    >>> t, q, qd, qdd = demo_helix(10.0, 100.0)
    >>> q.shape, round(float(q[-1, 0]), 6)
    ((1001, 3), 6.283185)
    """
    dur = check_positive(duration, "duration", "demo_helix")
    rate = check_positive(rate_hz, "rate_hz", "demo_helix")
    t = np.arange(round(dur * rate) + 1) / rate
    tau = t / dur
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    sd = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / dur
    sdd = (60 * tau - 180 * tau**2 + 120 * tau**3) / dur**2
    span = np.array([2.0 * math.pi * turns, rise, 0.0])
    start = np.array([0.0, d2_start, d3])
    q = start + s[:, None] * span
    return t, q, sd[:, None] * span, sdd[:, None] * span
