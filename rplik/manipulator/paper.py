"""The paper's published torque equations (Eq. 17-19) — kept only to show how wrong they are.

.. warning::
   These equations cannot come from any Lagrangian of this arm (see
   ``docs/paper-errata.md``): they depend on ``theta1``, mix units, and give a mass
   matrix that is neither symmetric nor positive definite. Never use them for
   control or identification. Use :meth:`rplik.CylindricalManipulator.inverse_dynamics`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["paper_torques_eq17_19"]


def paper_torques_eq17_19(
    q: NDArray[np.float64],
    qd: NDArray[np.float64],
    qdd: NDArray[np.float64],
    masses: tuple[float, float, float],
    i3: float,
    g: float,
) -> NDArray[np.float64]:
    """Eq. 17, 18 and 19 of the paper, term by term as printed, ``(n, 3)``.

    Parameters
    ----------
    q, qd, qdd : numpy.ndarray, shape (n, 3)
        Joint positions, velocities and accelerations (rad, m; /s; /s²).
    masses : tuple of float
        ``(m1, m2, m3)``, kg, as the paper uses them.
    i3 : float
        The paper's ``I3``, kg·m² (never defined there).
    g : float
        Gravitational acceleration, m/s².
    """
    m1, m2, m3 = masses
    s, c = np.sin(q[:, 0]), np.cos(q[:, 0])
    d3 = q[:, 2]
    th_d, d3_d = qd[:, 0], qd[:, 2]
    th_dd, d2_dd, d3_dd = qdd[:, 0], qdd[:, 1], qdd[:, 2]
    tau1 = (
        -((4 * m1 * s - 4 * m2 * c) * d3 + i3) * th_dd
        + ((m1 + m2) * s * c * d3) * d3_dd
        + ((m1 * s - m2 * c) * d3) * th_d**2
        - (m1 * c + m2 * s) * d3_d**2
        - ((m1 + m2) * s * c * d3) * th_d * d3_d
    )
    tau2 = m3 * d2_dd + g * (m2 + m3)
    tau3 = (
        (m1 * s * c) * th_dd
        - (2 * (m1 * s + m2 * c)) * d3_dd
        + (2 * d3 * (m1 * s - m2 * c)) * th_d**2
        - ((m1 + m2) * s * c) * th_d * d3_d
    )
    return np.column_stack([tau1, tau2, tau3])
