"""The plant's own laws as plain functions of floats or arrays, for both engines.

:class:`rplik.ctrl.PlantModel` runs them on ``(n, 3)`` arrays (numpy); the compiled plant of
:func:`rplik.ctrl.integrate.integrate_sampled` (``rplik.ctrl._sampled``) runs their
:func:`rplik._jit.law_kernel` twins on scalars, joint by joint. Each is written once, here.
"""

from __future__ import annotations

import numpy as np

__all__ = ["COULOMB_SMOOTHING", "coulomb_smoothing", "drive_terms"]

#: Velocity scale (rad/s, m/s) of the Coulomb friction the *simulated* arm feels:
#: ``Fc tanh(qd / COULOMB_SMOOTHING)`` instead of ``Fc sign(qd)``. A discontinuous right-hand
#: side makes implicit integrators chatter or stall at every velocity reversal; 1 mm/s
#: (1 mrad/s) is below the encoders' velocity resolution at 1 kHz, so the logs cannot tell.
COULOMB_SMOOTHING = 1e-3


def coulomb_smoothing(qd, fc):  # type: ignore[no-untyped-def]
    """``Fc (tanh(qd / COULOMB_SMOOTHING) - sign(qd))``, the law of floats or arrays.

    The one place the smoothing is written: :func:`rplik.ctrl.plant.coulomb_smoothing_correction` runs it on
    arrays, the compiled plant of :func:`rplik.ctrl.integrate.integrate_sampled` on scalars
    (:func:`rplik._jit.law_kernel`).

    Parameters
    ----------
    qd : float or numpy.ndarray
        Joint velocity (rad/s or m/s).
    fc : float or numpy.ndarray
        Coulomb friction level (N·m or N), broadcasting against ``qd``.

    Returns
    -------
    float or numpy.ndarray
        N·m or N.

    Examples
    --------
    >>> round(float(coulomb_smoothing(1e-3, 5.0)), 3)
    -1.192
    """
    return fc * (np.tanh(qd / COULOMB_SMOOTHING) - np.sign(qd))


def drive_terms(eta, te, qd, r, jm, bm, bt):  # type: ignore[no-untyped-def]
    """The drive train's share of the plant law (module docstring), of floats or arrays.

    With ``η = η_eff`` at the motor power ``T_e r q̇`` (:func:`rplik.drives.transmission.smooth_efficiency`), the
    reflected inertia ``η r² J`` added to the diagonal of ``M`` and the generalised force
    ``η r T_e - (η r² B + b) q̇`` on the right-hand side. :class:`PlantModel` runs it on
    ``(n, 3)`` arrays, the compiled plant joint by joint on scalars.

    Parameters
    ----------
    eta : float or numpy.ndarray
        Effective efficiency of the transmission.
    te : float or numpy.ndarray
        Motor torque, N·m.
    qd : float or numpy.ndarray
        Joint velocity (rad/s or m/s).
    r, jm, bm, bt : float or numpy.ndarray
        Ratio (rad/rad or rad/m), rotor inertia (kg·m²), rotor viscous friction
        (N·m·s/rad) and joint-side viscous friction (N·m·s/rad or N·s/m).

    Returns
    -------
    reflected : float or numpy.ndarray
        ``η r² J`` (kg·m² or kg).
    force : float or numpy.ndarray
        ``η r T_e - (η r² B + b) q̇`` (N·m or N).

    Examples
    --------
    >>> drive_terms(1.0, 2.0, 0.0, 10.0, 0.01, 0.0, 0.0)
    (1.0, 20.0)
    """
    return eta * r**2 * jm, eta * r * te - (eta * r**2 * bm + bt) * qd
