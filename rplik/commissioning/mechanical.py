"""The mechanical parameters: friction from the constant-speed steps, inertia from the coast.

**B (``speed_steps``).** At a constant speed the machine's torque is its friction,
``T_e = B ω_m``. The torque comes from the power balance, which needs no flux model: the
air-gap power is the input power less the stator copper loss,
``P_ag = 1.5 (v_α i_α + v_β i_β) - 1.5 Rs (i_α² + i_β²)``, and ``T_e = P_ag p / ω`` with ``ω``
the stator frequency (:func:`~rplik.commissioning.fits.rotation_frequency` of the current
vector). Every sample of every window is a row of the linear form ``T_e,k = B ω̄_m``
(``ω̄_m`` the window's mean speed from the encoder angle), solved by least squares.

**J (``coast_down``).** With the torque removed, ``J dω/dt = -B ω``: the angle follows
``θ(t) = θ0 + ω0 τ (1 - e^{-(t - t0)/τ})`` with ``τ = J / B``, fitted to the encoder angle
(:func:`~rplik.commissioning.fits.exponential_fit`). This is the retardation method of
IEEE Std 112: ``J = B τ``, ``B`` from the steps (its variance carried into ``J``'s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rplik.commissioning.fits import exponential_fit, linear_fit, rotation_frequency, slope
from rplik.commissioning.logs import TestLog
from rplik.exceptions import CommissioningError

__all__ = ["COAST_SETTLE_S", "Friction", "Inertia", "friction", "inertia"]

#: Time left out after the torque is removed, s (the current loop brings ``i_sq`` to zero).
COAST_SETTLE_S = 0.02


@dataclass(frozen=True)
class Friction:
    """``B`` from the constant-speed steps.

    Attributes
    ----------
    B, B_std : float
        Viscous friction and its standard deviation, N·m·s/rad.
    speeds : list of float
        Mean speed of each window, rad/s.
    torques : list of float
        Mean air-gap torque of each window, N·m.

    Examples
    --------
    >>> Friction(2.67e-3, 1e-6, [78.5], [0.21]).B
    0.00267
    """

    B: float
    B_std: float
    speeds: list[float]
    torques: list[float]


def friction(log: TestLog, Rs: float, max_relative_std: float = 0.05) -> Friction:
    """``B`` from a ``speed_steps`` log and the stator resistance.

    Parameters
    ----------
    log : TestLog
        The checked log.
    Rs : float
        Stator resistance, ohm (from the DC test).
    max_relative_std : float, optional
        Largest relative standard deviation of ``B`` accepted (default 5 %).

    Returns
    -------
    Friction

    Raises
    ------
    CommissioningError
        If a window lies outside the log, or ``B`` is not determined to ``max_relative_std``.

    Examples
    --------
    >>> from rplik.commissioning import SpeedSteps, check_log, motor_under_test, run_test
    >>> m = motor_under_test("Imc112M04")
    >>> log = check_log(run_test(SpeedSteps(speeds=(0.8, 1.0), settle_s=0.4), m, seed=0))
    >>> abs(friction(log, m.Rs).B / m.B - 1.0) < 0.02
    True
    """
    v_a, v_b = log.alpha_beta("u")
    i_a, i_b = log.alpha_beta("i")
    qm = log.signals["qm1_rad"]
    p = log.nameplate.pole_pairs
    z, h, speeds, torques = [], [], [], []
    for seg in log.segments:
        what = f"at {seg['speed_rad_s']:.4g} rad/s"
        sel = log.window(seg["start_s"], seg["end_s"], "qm1_rad", what)
        t = log.t[sel]
        omega_e, _ = rotation_frequency(t, i_a[sel], i_b[sel])
        w_m, _ = slope(t, qm[sel])
        p_in = 1.5 * (v_a[sel] * i_a[sel] + v_b[sel] * i_b[sel])
        p_cu = 1.5 * Rs * (i_a[sel] ** 2 + i_b[sel] ** 2)
        torque = (p_in - p_cu) * p / omega_e
        z.append(torque)
        h.append(np.full(t.size, w_m))
        speeds.append(float(w_m))
        torques.append(float(np.mean(torque)))
    fit = linear_fit(np.concatenate(z), np.concatenate(h)[:, None])
    b, b_std = float(fit.x[0]), float(fit.std[0])
    rel = b_std / abs(b) if b != 0.0 else math.inf
    if not b > 0.0 or rel > max_relative_std:
        raise CommissioningError(
            f"test {log.test!r} ({log.source}) is too short to excite B_N_m_s: the friction "
            f"torque from 'ia1_A' and 'ua1_V' has a relative standard deviation of {rel:.3g} "
            f"(limit {max_relative_std:g}); measure longer at each speed "
            "(SpeedSteps(measure_s=...)) or at higher speeds",
            test=log.test,
            signal="ia1_A",
        )
    return Friction(B=b, B_std=b_std, speeds=speeds, torques=torques)


@dataclass(frozen=True)
class Inertia:
    """``J`` from the coast-down and ``B``.

    Attributes
    ----------
    J, J_std : float
        Rotor inertia and its standard deviation, kg·m².
    tau, tau_std : float
        Mechanical time constant ``J / B`` and its standard deviation, s.
    speed_drop : float
        Relative fall of the speed over the fitted coast.

    Examples
    --------
    >>> Inertia(0.008, 1e-5, 3.0, 1e-4, 0.49).J
    0.008
    """

    J: float
    J_std: float
    tau: float
    tau_std: float
    speed_drop: float


def inertia(log: TestLog, B: float, B_std: float = 0.0, max_relative_std: float = 0.05) -> Inertia:
    """``J`` from a ``coast_down`` log and the friction ``B``.

    Parameters
    ----------
    log : TestLog
        The checked log.
    B, B_std : float
        Viscous friction and its standard deviation, N·m·s/rad (from the speed steps).
    max_relative_std : float, optional
        Largest relative standard deviation of ``τ`` accepted (default 5 %).

    Returns
    -------
    Inertia

    Raises
    ------
    CommissioningError
        If the coast is too short for its curvature to give ``τ``.

    Examples
    --------
    >>> from rplik.commissioning import CoastDown, check_log, motor_under_test, run_test
    >>> m = motor_under_test("Imc112M04")
    >>> log = check_log(run_test(CoastDown(duration_s=1.0), m, seed=0))
    >>> abs(inertia(log, m.B).J / m.J - 1.0) < 1e-3
    True
    """
    (seg,) = log.segments[:1]
    lo = seg["start_s"] + COAST_SETTLE_S
    sel = log.window(lo, seg["end_s"], "qm1_rad", "of the coast")
    t, qm = log.t[sel], log.signals["qm1_rad"][sel]
    fit = exponential_fit(t, qm, np.ones((t.size, 1)), [(lo, seg["end_s"])], (1e-2, 1e5))
    tau, tau_std = fit.tau, float(fit.std[-1])
    rel = tau_std / tau
    if rel > max_relative_std:
        raise CommissioningError(
            f"test {log.test!r} ({log.source}) is too short to excite J_kg_m2: over "
            f"{t[-1] - t[0]:.3g} s the coast of 'qm1_rad' gives the time constant J/B with a "
            f"relative standard deviation of {rel:.3g} (limit {max_relative_std:g}); let it "
            "coast longer (CoastDown(duration_s=...))",
            test=log.test,
            signal="qm1_rad",
        )
    j = B * tau
    j_std = math.hypot(tau * B_std, B * tau_std)
    drop = 1.0 - math.exp(-(t[-1] - t[0]) / tau)
    return Inertia(J=j, J_std=j_std, tau=tau, tau_std=tau_std, speed_drop=drop)
