"""A smooth joint reference for any robot model: a fixed Fourier series inside its joint ranges.

The RPP arm has its own references (:func:`rplik.trajectory.helix`, the optimised excitation of
:func:`rplik.identification.design_excitation`); for any other
:class:`rplik.model_protocol.RobotModel` :func:`fourier_reference` gives a seeded,
band-limited motion about the middle of each joint's range that a closed loop can follow and
whose log excites the dynamics (not optimised for it: see
:func:`rplik.identification.excitation_serial.design_serial_excitation` for that).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array, check_int, check_positive
from rplik.exceptions import ParameterError
from rplik.model_protocol import RobotModel

__all__ = ["fourier_reference"]


def fourier_reference(
    model: RobotModel,
    t: ArrayLike,
    *,
    harmonics: int = 4,
    base_frequency: float = 0.5,
    amplitude: float = 0.15,
    seed: int = 0,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Joint positions, velocities and accelerations of a seeded Fourier series, time-first.

    ``q_j(t) = c_j + Σ_k (a_kj sin(2π k f t) + b_kj cos(2π k f t))`` with ``c_j`` the middle of
    joint ``j``'s range (0 where a limit is infinite) and the coefficients drawn uniformly so
    that ``|q_j - c_j| <= amplitude × range_j`` (at most ``amplitude`` rad or m for an unlimited
    joint). Exact derivatives.

    Parameters
    ----------
    model : RobotModel
        The robot (its joint count and limits).
    t : array_like, shape (n,)
        Times, s.
    harmonics : int, default 4
        Harmonics per joint.
    base_frequency : float, default 0.5
        ``f``, Hz.
    amplitude : float, default 0.15
        Largest excursion as a fraction of each joint's range, in (0, 0.5).
    seed : int, default 0
        Seed of the coefficients.

    Returns
    -------
    q, qd, qdd : numpy.ndarray, shape (n, nj)
        rad or m per joint, and their first and second time derivatives.

    Examples
    --------
    >>> from rplik import CylindricalManipulator
    >>> arm = CylindricalManipulator()
    >>> q, qd, qdd = fourier_reference(arm, np.linspace(0.0, 2.0, 201))
    >>> bool(np.all((q >= arm.joint_limits[:, 0]) & (q <= arm.joint_limits[:, 1])))
    True
    """
    owner = "fourier_reference"
    tt = as_finite_array(t, "t", (None,), owner)
    h = check_int(harmonics, "harmonics", owner, minimum=1)
    f = check_positive(base_frequency, "base_frequency", owner)
    amp = check_positive(amplitude, "amplitude", owner)
    if amp >= 0.5:
        raise ParameterError(
            f"The 'amplitude' argument of {owner} must be below 0.5. Got {amp!r} instead."
        )
    limits = np.asarray(model.joint_limits, dtype=float)
    finite = np.all(np.isfinite(limits), axis=1)
    centre = np.where(finite, limits.mean(axis=1), 0.0)
    reach = np.where(finite, amp * (limits[:, 1] - limits[:, 0]), amp)
    rng = np.random.default_rng(seed)
    k = np.arange(1, h + 1)
    a = rng.uniform(-1.0, 1.0, size=(h, model.n_joints)) / k[:, None]
    b = rng.uniform(-1.0, 1.0, size=(h, model.n_joints)) / k[:, None]
    scale = reach / (np.abs(a) + np.abs(b)).sum(axis=0)  # |q - c| <= reach
    a, b = a * scale, b * scale
    w = 2.0 * np.pi * f * k
    ph = np.outer(tt, w)
    q = centre + np.sin(ph) @ a + np.cos(ph) @ b
    qd = (np.cos(ph) * w) @ a - (np.sin(ph) * w) @ b
    qdd = -(np.sin(ph) * w**2) @ a - (np.cos(ph) * w**2) @ b
    return q, qd, qdd
