"""Online rotor time constant (rotor resistance) as a python-control estimator block.

Field orientation needs the rotor time constant ``Tr = Lr / Rr``, and the rotor resistance
rises by about 30 % from 20 to 95 degC. The regression here follows it from what a drive
measures, by a model-reference form linear in ``1/Tr``:

* the **reference**: the drive's reactive power ``Q = 1.5 (v_q i_d - v_d i_q)`` (frame-invariant,
  and free of the stator resistance, which heats too);
* the **model**: in steady state, with ``i_d*`` and ``i_q*`` the stator current's components
  along and across the *true* rotor flux, ``Q = 1.5 ω (Lσ |i|² + LM i_d*²)`` (``Lσ = σ Ls``,
  ``LM = Lm²/Lr``, both temperature-independent), which gives ``i_d*`` and so ``i_q*``;
* the **slip relation** of the rotor circuit, ``ω_sl i_d* = (1/Tr) i_q*`` with
  ``ω_sl = ω - p ω_m`` (the controller's frame speed less the electrical rotor speed):
  ``z = ω_sl i_d*``, ``H = i_q*``, ``x = 1/Tr``.

Any estimator with the rplik protocol can be driven by :class:`RotorTimeConstantRegressor`;
:func:`rotor_time_constant_block` wraps an RLS with forgetting
(:class:`rplik.filters.RecursiveLeastSquares`) into the discrete-time block of
:func:`rplik.ctrl.estimator_system`. The estimate is ``1/Tr``; the controller's rotor
resistance is ``Lr / Tr`` with its own ``Lr`` (what field orientation uses is ``Tr`` alone).
The relation holds in steady state: the block learns while the torque and flux are steady, and
its forgetting sets how fast it follows the heating.
"""

from __future__ import annotations

import math
from typing import ClassVar

import control
import numpy as np
from numpy.typing import NDArray

from rplik._validation import check_positive
from rplik.ctrl.estimator import estimator_system
from rplik.drives import InductionMotorParams
from rplik.exceptions import ParameterError
from rplik.filters import RecursiveLeastSquares

__all__ = ["RotorTimeConstantRegressor", "rotor_time_constant_block"]


class RotorTimeConstantRegressor:
    """``(z, H)`` of ``ω_sl i_d* = (1/Tr) i_q*`` from a drive's voltages, currents and speeds.

    Inputs ``v_sd, v_sq`` (V), ``i_sd, i_sq`` (A) in the controller's frame, ``w_frame``
    (rad/s, the frame's electrical speed) and ``omega_m`` (rad/s).

    Parameters
    ----------
    params : InductionMotorParams
        The drive's model of the machine; only ``Lσ = σ Ls``, ``LM = Lm²/Lr`` and the pole
        pairs are used (what commissioning determines whatever the leakage split).

    Examples
    --------
    >>> from rplik.drives import load_motor
    >>> reg = RotorTimeConstantRegressor(load_motor("Imc112M04"))
    >>> reg.inputs
    ['v_sd', 'v_sq', 'i_sd', 'i_sq', 'w_frame', 'omega_m']
    """

    inputs: ClassVar[list[str]] = ["v_sd", "v_sq", "i_sd", "i_sq", "w_frame", "omega_m"]

    def __init__(self, params: InductionMotorParams) -> None:
        if not isinstance(params, InductionMotorParams):
            raise ParameterError(
                "The 'params' argument of RotorTimeConstantRegressor must be an "
                f"InductionMotorParams. Got {type(params).__name__} instead."
            )
        self.params = params
        self.Lsigma = params.sigma * params.Ls
        self.LM = params.Lm**2 / params.Lr
        self.pole_pairs = params.pole_pairs

    def currents(self, u: NDArray[np.float64]) -> tuple[float, float, float]:
        """``(i_d*, i_q*, ω_sl)``: the current along and across the true rotor flux (A), and
        the slip frequency (rad/s), from one input vector (``i_q*`` has the slip's sign)."""
        v_d, v_q, i_d, i_q, w, w_m = (float(v) for v in u[:6])
        i2 = i_d * i_d + i_q * i_q
        q = 1.5 * (v_q * i_d - v_d * i_q)
        w_safe = w if abs(w) > 1e-9 else math.copysign(1e-9, w if w else 1.0)
        a = (q / (1.5 * w_safe) - self.Lsigma * i2) / self.LM
        a = min(max(a, 0.0), i2)
        w_sl = w - self.pole_pairs * w_m
        i_qt = math.copysign(math.sqrt(i2 - a), w_sl) if w_sl else 0.0
        return math.sqrt(a), i_qt, w_sl

    def __call__(self, u: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        i_dt, i_qt, w_sl = self.currents(u)
        return np.array([w_sl * i_dt]), np.array([[i_qt]])


def rotor_time_constant_block(
    params: InductionMotorParams,
    dt: float,
    *,
    lam: float = 0.98,
    P0: float = 10.0,
    max_trace: float | None = 1e4,
    name: str = "rr_estimator",
) -> control.NonlinearIOSystem:
    """An RLS with forgetting on ``1/Tr`` as a discrete-time python-control block.

    Parameters
    ----------
    params : InductionMotorParams
        The drive's model of the machine at commissioning: ``1 / Tr`` of it is the initial
        estimate, its ``Lσ`` and ``LM`` the regressor's.
    dt : float
        Sampling time of the block, s.
    lam : float, optional
        Forgetting factor (default 0.98: a memory of 50 samples).
    P0 : float, optional
        Initial covariance of ``1/Tr``, (1/s / (rad/s·A))² · A² (default 10).
    max_trace : float, optional
        Anti-windup bound on ``P`` while the regressor is not excited (no torque).
    name : str, optional
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        The block of :func:`rplik.ctrl.estimator_system`: inputs
        :attr:`RotorTimeConstantRegressor.inputs`, output ``theta[0]`` (``1/Tr``, 1/s) and the
        prediction ``z_hat[0]`` and innovation ``e[0]``; initial state ``sys.x0``.

    Examples
    --------
    >>> from rplik.drives import load_motor
    >>> m = load_motor("Imc112M04")
    >>> blk = rotor_time_constant_block(m, 0.01)
    >>> blk.output_labels[0], round(float(blk.x0[0]) * m.Lr, 6) == m.Rr
    ('theta[0]', True)
    """
    dt = check_positive(dt, "dt", "rotor_time_constant_block")
    reg = RotorTimeConstantRegressor(params)
    rls = RecursiveLeastSquares(
        1, 1, lam=lam, P0=P0, x0=[params.Rr / params.Lr], max_trace=max_trace
    )
    return estimator_system(rls, reg, dt, name=name)
