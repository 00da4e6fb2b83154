"""Adaptive computed torque as sampled-data controllers that see what a real controller sees.

Every controller here is called by :func:`rplik.ctrl.integrate.integrate_sampled` at its rate
and reads only what a drive controller has: encoder positions (quantised to the counts, with
optional noise) and its own past commands. Velocities and accelerations come from a
third-order state-variable filter of the positions (:class:`rplik.ctrl.sensing.DerivativeFilter`); the commands
pass through the same filter, so the efforts and the regressor built from them are delayed
alike. The feedback is the PD of :class:`rplik.ctrl.PidGains` on the measured position and the
filtered velocity.

- :class:`AdaptiveComputedTorque` is the *indirect* law (certainty equivalence): an rplik
  estimator (RLS with forgetting, or any estimator with the protocol) identifies the arm's base
  parameters online from the efforts ``τ̂ = joint_efforts(q̇_f, q̈_f, T_f)`` and the regressor
  ``Y_b(q_f, q̇_f, q̈_f)``, and the feedforward ``Y_b(q_d, q̇_d, q̈_d) β̂`` uses the estimate.
  Innovations feed a change detector (:class:`rplik.ctrl.detect.ThresholdDetector` or one
  with its protocol); an alarm is logged and may reset the covariance or speed up forgetting.
  Without an estimator it is the fixed-model computed torque, same sensors, same filters.
- :class:`SlotineLi` is the *direct* law of Slotine and Li (1987): ``τ = Y(q, q̇, v, a) β̂ - K_D s``
  with ``s = ė + Λ e``, ``v = q̇_d - Λ e``, ``a = q̈_d - Λ ė`` and the gradient adaptation
  ``β̂' = -Γ Yᵀ s``: the parameters move to reduce the tracking error, not to fit the efforts.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._jit import law_kernel
from rplik._validation import as_finite_array, check_choice, check_positive
from rplik.ctrl import _step
from rplik.ctrl.estimator import XP_STATE_TYPES, ArmRegressor
from rplik.ctrl.pid import PidGains
from rplik.ctrl.plant import PlantModel
from rplik.ctrl.sensing import Sensing
from rplik.exceptions import ParameterError
from rplik.manipulator import dynamics as _dyn
from rplik.manipulator.dynamics import BASE_ENTRY_INDEX, friction_entries
from rplik.manipulator.kinematics import Geometry

__all__ = [
    "ALARM_ACTIONS",
    "AdaptiveComputedTorque",
    "AlarmEvent",
    "SlotineLi",
    "slotine_li_regressor",
]

#: What :class:`AdaptiveComputedTorque` does on an alarm: log it only, reset the covariance to
#: its initial value (keeping the estimate), or forget faster for a while.
ALARM_ACTIONS = ("log", "reset", "forget")


def slotine_li_regressor(
    geo: Geometry,
    g: float,
    q: NDArray[np.float64],
    qd: NDArray[np.float64],
    v: NDArray[np.float64],
    a: NDArray[np.float64],
) -> NDArray[np.float64]:
    """``Y (3, 11)`` with ``Y β = M(q) a + C(q, q̇) v + G(q) + F_v v + F_c sign(v)``.

    The RPP arm's ``M``, ``C`` (Christoffel form) and ``G`` in the base parameters ``β``
    (:data:`rplik.manipulator.BASE_PARAMETER_NAMES`); with ``v = q̇`` and ``a = q̈`` it is the
    base regressor. Unchecked, one configuration.

    Parameters
    ----------
    geo : rplik.manipulator.kinematics.Geometry
        The arm's geometry (its ``d3`` offset).
    g : float
        Gravity, m/s².
    q, qd : numpy.ndarray, shape (3,)
        Joint positions and velocities (rad, m; /s).
    v, a : numpy.ndarray, shape (3,)
        Reference velocity and acceleration (/s, /s²).

    Returns
    -------
    numpy.ndarray, shape (3, 11)
    """
    entries = slotine_li_entries(
        q[2] + geo.d3_offset, qd[0], qd[2], v[0], v[2], a[0], a[1], a[2], g
    )
    y = np.zeros((3, 11))
    for (i, j), value in zip(BASE_ENTRY_INDEX, entries, strict=True):
        y[i, j] = value
    for j in range(3):
        y[j, 5 + j], y[j, 8 + j] = friction_entries(v[j])
    return y


def slotine_li_entries(r, th_d, d3_d, v0, v2, a0, a1, a2, g):  # type: ignore[no-untyped-def]
    """The rigid-body entries of :func:`slotine_li_regressor`, on floats (numpy semantics).

    ``r = d3 + b`` (m), ``th_d, d3_d`` the measured ``q̇_1, q̇_3``, ``v0, v2`` and ``a0, a1, a2``
    the reference velocity and acceleration, ``g`` (m/s²); the entries at
    :data:`rplik.manipulator.dynamics.BASE_ENTRY_INDEX`, the one place the law is written
    (:func:`slotine_li_regressor` and the compiled step of :class:`SlotineLi` call it).
    """
    cv = d3_d * v0 + th_d * v2  # (C v)_1 / (m3 r + MZ3)
    return (
        a0,
        a2,
        a0,
        2.0 * r * a0 + cv,
        -th_d * v0,
        a1 + g,
        r * r * a0 + r * cv,
        a1 + g,
        a2 - r * th_d * v0,
    )


@dataclass(frozen=True)
class AlarmEvent:
    """A change-detector alarm raised in the loop.

    Attributes
    ----------
    t : float
        Controller time of the sample that raised it, s.
    k : int
        Controller sample index.
    statistic : float
        The detector's statistic then.
    action : str
        What the loop did (:data:`ALARM_ACTIONS`).
    """

    t: float
    k: int
    statistic: float
    action: str


class _SampledLaw:
    """Shared set-up of the sampled controllers: references, histories, the held command."""

    def __init__(
        self,
        plant: PlantModel,
        gains: PidGains,
        sensing: Sensing,
        refs: tuple[NDArray, NDArray, NDArray],
        rate_hz: float,
        theta0: ArrayLike,
        u0: NDArray[np.float64],
    ) -> None:
        self.plant, self.drives, self.gains, self.sensing = plant, plant.drives, gains, sensing
        self.regressor = ArmRegressor(plant.arm)
        self.q_d, self.qd_d, self.qdd_d = (np.ascontiguousarray(r, dtype=float) for r in refs)
        self._table = plant.drives.law_table()  # the drive-train law's numbers
        self._geo, self._g = self.regressor._geo, float(self.regressor._g)
        n = self.q_d.shape[0]
        self.period = 1.0 / rate_hz
        self.theta = as_finite_array(theta0, "theta0", (11,), type(self).__name__).copy()
        self.u_prev = np.asarray(u0, dtype=float).copy()
        self.sensing.u_filter.reset(self.u_prev)
        self.theta_history = np.full((n, 11), np.nan)
        self.q_meas = np.full((n, 3), np.nan)
        self.n_calls = 0

    def _finish(self, k: int, qm: NDArray, u: NDArray) -> NDArray[np.float64]:
        self.theta_history[k] = self.theta
        self.q_meas[k] = qm
        self.u_prev = u
        self.n_calls = k + 1
        return u


class AdaptiveComputedTorque(_SampledLaw):
    """Indirect adaptive computed torque (or, with ``estimator=None``, the fixed model).

    Parameters
    ----------
    plant : PlantModel
        The controller's model of the drives (``plant.drives``) and geometry (``plant.arm``);
        its inertial parameters are not used (the feedforward uses ``theta``).
    gains : PidGains
        PD gains (motor side; ``ki`` is not used).
    sensing : Sensing
        The sensors.
    refs : tuple of numpy.ndarray, each (n_ctrl, 3)
        ``q_d, q̇_d, q̈_d`` at the controller samples.
    rate_hz : float
        Controller rate, Hz.
    theta0 : array_like, shape (11,)
        Initial base parameters of the feedforward (the estimator's ``x`` is set to them).
    u0 : numpy.ndarray, shape (3,)
        The motor torques held before the first sample (the brake-release torques), N·m.
    estimator : estimator, optional
        Any rplik estimator for 11 parameters and 3 rows per sample (``dim_z=3``), e.g.
        ``RecursiveLeastSquares(11, 3, lam=0.998, P0=...)``; copied. None: fixed model.
    detector : detector, optional
        A change detector with the protocol ``update(innovation, variance) -> bool``,
        ``reset()``; copied.
    on_alarm : {"log", "reset", "forget"}
        Action on an alarm (:data:`ALARM_ACTIONS`).
    adapt_after : float, default 0.2
        Time from the first sample before the estimator starts (the filters settle), s.
    detect_after : float, default 1.0
        Time from the first sample before the detector is armed (the innovation scale is learnt
        meanwhile), s.
    noise_memory : float, default 2.0
        Memory of the running innovation variance, s (frozen while the statistic is above the
        detector's threshold and after an alarm).
    holdoff : float, default 1.0
        After an alarm, time before the detector is re-armed, s.
    forget_lam : float, default 0.99
        With ``on_alarm="forget"``: extra forgetting ``P ← P / forget_lam`` before each update
        during ``holdoff``.

    Notes
    -----
    At each sample from ``adapt_after`` on: the efforts ``τ̂`` and the regressor ``H`` from the
    filtered signals, the innovation ``e = τ̂ - H β̂``, ``estimator.update(τ̂, H)``, then the
    feedforward from the new ``β̂``. The detector gets ``e`` and
    ``S = D^½ (I + H P Hᵀ) D^½`` with ``D`` the running innovation variance per joint, learnt
    (memory ``noise_memory``) from the samples whose statistic stays below the detector's
    threshold (its ``threshold_`` or ``threshold`` attribute; every sample, if it has none)
    and not during a hold-off. An estimator whose state is ``(x, P)``
    (:data:`rplik.ctrl.estimator.XP_STATE_TYPES`) starts from ``theta0``, and
    ``"reset"``/``"forget"`` act on its ``P``; another starts from its own ``x0``.

    The innovations of filtered signals are correlated over the filters' time constants
    (~25 ms here), so a detector tuned on white innovations alarms too often: the default
    :class:`~rplik.ctrl.detect.ThresholdDetector` asks for 40 consecutive samples above its
    level; :class:`rplik.filters.detect.CusumDetector` tuned for a white-noise ARL0 of 10⁶
    samples plugs in but alarms repeatedly without any change
    (``tests/test_simulate_adaptive.py::test_cusum_detector_plugs_in``).

    Attributes
    ----------
    events : list of AlarmEvent
    theta_history : numpy.ndarray, shape (n_ctrl, 11)
        The feedforward's parameters at each sample (after that sample's update).
    innovations : numpy.ndarray, shape (n_ctrl, 3)
        ``τ̂ - Y_b β̂_prior`` (NaN before ``adapt_after``).
    statistic : numpy.ndarray, shape (n_ctrl,)
        The detector's statistic (NaN while it is not armed).

    Examples
    --------
    The loop's controller, called by :func:`rplik.ctrl.integrate.integrate_sampled` (here by
    hand, at rest on the reference: the command is the feedforward's holding torque):

    >>> from rplik.ctrl import default_drives, design_gains
    >>> from rplik.filters import RecursiveLeastSquares
    >>> from rplik.manipulator import CylindricalManipulator
    >>> arm, drives = CylindricalManipulator(), default_drives()
    >>> q0 = np.array([0.0, 0.3, 0.4])
    >>> refs = (np.tile(q0, (10, 1)), np.zeros((10, 3)), np.zeros((10, 3)))
    >>> sensing = Sensing([1e-5, 1e-6, 1e-6], np.zeros((10, 3)), 125.0, 1000.0, q0)
    >>> ctrl = AdaptiveComputedTorque(
    ...     PlantModel(arm, drives), design_gains(arm, drives), sensing, refs, 1000.0,
    ...     arm.base_parameters, np.zeros(3),
    ...     estimator=RecursiveLeastSquares(11, 3, lam=0.999, P0=1e-2))
    >>> ctrl(0, 0.0, q0, np.zeros(3)).round(3).tolist()
    [0.0, 2.839, 0.0]
    """

    def __init__(
        self,
        plant: PlantModel,
        gains: PidGains,
        sensing: Sensing,
        refs: tuple[NDArray, NDArray, NDArray],
        rate_hz: float,
        theta0: ArrayLike,
        u0: NDArray[np.float64],
        *,
        estimator: object | None = None,
        detector: object | None = None,
        on_alarm: str = "log",
        adapt_after: float = 0.2,
        detect_after: float = 1.0,
        noise_memory: float = 2.0,
        holdoff: float = 1.0,
        forget_lam: float = 0.99,
    ) -> None:
        super().__init__(plant, gains, sensing, refs, rate_hz, theta0, u0)
        owner = "AdaptiveComputedTorque"
        check_choice(on_alarm, "on_alarm", ALARM_ACTIONS, owner)
        self.on_alarm = on_alarm
        self.estimator = copy.deepcopy(estimator)
        self.detector = copy.deepcopy(detector)
        if self.estimator is not None:
            if getattr(self.estimator, "dim_x", None) != 11:
                raise ParameterError(
                    f"The 'estimator' of {owner} must estimate the 11 base parameters "
                    f"(dim_x=11, dim_z=3). Got {self.estimator!r}."
                )
            if isinstance(self.estimator, XP_STATE_TYPES):  # others start from their own x0
                self.estimator.x = self.theta.copy()
            self._P_reset = np.array(self.estimator.P, dtype=float, copy=True)
        n = self.q_d.shape[0]
        self._k_adapt = round(check_positive(adapt_after, "adapt_after", owner, False) * rate_hz)
        self._k_detect = round(check_positive(detect_after, "detect_after", owner, False) * rate_hz)
        self._alpha = 1.0 / (check_positive(noise_memory, "noise_memory", owner) * rate_hz)
        self._n_hold = round(check_positive(holdoff, "holdoff", owner, False) * rate_hz)
        self._forget = check_positive(forget_lam, "forget_lam", owner)
        self._hold_until = -1
        self.sigma2 = np.zeros(3)
        self._sigma_count = 0
        self.events: list[AlarmEvent] = []
        self.innovations = np.full((n, 3), np.nan)
        self.statistic = np.full(n, np.nan)
        # the feedforward's regressor along the reference, computed once
        self._y_ref = _dyn.base_regressor(self.q_d, self.qd_d, self.qdd_d, self._geo, self._g)

    def _estimate(self, k: int, t_k: float, qf: NDArray, vf: NDArray, af: NDArray, uf: NDArray):  # type: ignore[no-untyped-def]
        est = self.estimator
        if k < self._hold_until and self.on_alarm == "forget":
            est.P = np.asarray(est.P) / self._forget
        x = np.ascontiguousarray(est.x, dtype=float).reshape(-1)
        P = np.ascontiguousarray(est.P, dtype=float)
        H, vec = np.empty((3, 11)), np.empty((5, 3))  # new at each sample: the estimator keeps H
        _step.observe(
            qf, vf, af, uf, x, P, self.sigma2, self._table, self._geo.d3_offset, self._g, H, vec
        )
        tau_hat, e, S = vec[0], vec[1], vec[2:]
        est.update(tau_hat, H)
        self.theta = np.asarray(est.x, dtype=float).copy()
        self.innovations[k] = e
        det = self.detector
        armed = (
            det is not None
            and k >= self._k_detect
            and k >= self._hold_until
            and self._sigma_count > 0
        )
        alarm, quiet = False, True
        if armed:
            alarm = bool(det.update(e, S))
            self.statistic[k] = det.statistic
            quiet = not det.statistic > _threshold_of(det)
        if quiet and k >= self._hold_until:  # learn the innovation scale from quiet samples
            self._sigma_count += 1
            a = max(self._alpha, 1.0 / self._sigma_count)
            self.sigma2 = (1.0 - a) * self.sigma2 + a * e * e
        if alarm:
            self.events.append(AlarmEvent(t_k, k, float(self.detector.statistic), self.on_alarm))
            if self.on_alarm == "reset":
                est.P = self._P_reset.copy()
            self.detector.reset()
            self._hold_until = k + self._n_hold

    def __call__(self, k: int, t_k: float, q: NDArray, qd: NDArray) -> NDArray[np.float64]:
        qm, qf, vf, af, uf, ed = self.sensing.read(k, q, self.u_prev, self.q_d[k])
        if self.estimator is not None and k >= self._k_adapt:
            self._estimate(k, t_k, qf, vf, af, uf)
        t_ff = np.empty(3)
        _step.feedforward(self._y_ref, k, self.theta, self.qd_d, self.qdd_d, self._table, t_ff)
        u = self.gains.command(self.q_d[k] - qm, ed, t_ff)
        return self._finish(k, qm, u)


class SlotineLi(_SampledLaw):
    """The direct adaptive law of Slotine and Li, sampled, on the measured arm.

    Parameters
    ----------
    plant, gains, sensing, refs, rate_hz, theta0, u0
        As in :class:`AdaptiveComputedTorque`. The PD gains set ``Λ = Kp / Kd`` and
        ``K_D = r Kd`` (joint side), so that with ``Γ = 0`` the feedback equals the PD's.
    gamma : array_like, shape (11,) or float
        Adaptation gains ``Γ`` (diagonal), in (parameter unit)² per (N·m·s or N·s) of
        ``Yᵀ s``: the update is ``β̂ ← β̂ - Γ Yᵀ s / rate``.
    adapt_after : float, default 0.2
        Time before the adaptation starts, s.

    Attributes
    ----------
    theta_history : numpy.ndarray, shape (n_ctrl, 11)
        The parameters at each sample.
    lam, k_d : numpy.ndarray, shape (3,)
        ``Λ`` (1/s) and ``K_D`` (joint side: N·m·s/rad, N·s/m).

    Examples
    --------
    >>> from rplik.ctrl import default_drives, design_gains
    >>> from rplik.manipulator import CylindricalManipulator
    >>> arm, drives = CylindricalManipulator(), default_drives()
    >>> q0 = np.array([0.0, 0.3, 0.4])
    >>> refs = (np.tile(q0, (10, 1)), np.zeros((10, 3)), np.zeros((10, 3)))
    >>> sensing = Sensing([1e-5, 1e-6, 1e-6], np.zeros((10, 3)), 125.0, 1000.0, q0)
    >>> sl = SlotineLi(PlantModel(arm, drives), design_gains(arm, drives), sensing, refs,
    ...                1000.0, arm.base_parameters, np.zeros(3), gamma=0.0)
    >>> sl(0, 0.0, q0, np.zeros(3)).round(3).tolist()
    [0.0, 2.839, 0.0]
    """

    def __init__(
        self,
        plant: PlantModel,
        gains: PidGains,
        sensing: Sensing,
        refs: tuple[NDArray, NDArray, NDArray],
        rate_hz: float,
        theta0: ArrayLike,
        u0: NDArray[np.float64],
        *,
        gamma: ArrayLike,
        adapt_after: float = 0.2,
    ) -> None:
        super().__init__(plant, gains, sensing, refs, rate_hz, theta0, u0)
        g = np.broadcast_to(np.asarray(gamma, dtype=float), (11,))
        self.gamma = as_finite_array(g, "gamma", (11,), "SlotineLi").copy()
        if np.any(self.gamma < 0):
            raise ParameterError(f"The 'gamma' parameter of SlotineLi must be >= 0. Got {g}.")
        self.lam = gains.kp / gains.kd
        self.k_d = gains.kd * self.drives.ratio
        self._k_adapt = round(
            check_positive(adapt_after, "adapt_after", "SlotineLi", False) * rate_hz
        )
        self._Y = np.empty((3, 11))  # scratch of the compiled step

    def __call__(self, k: int, t_k: float, q: NDArray, qd: NDArray) -> NDArray[np.float64]:
        qm, _, _, _, _, ed_f = self.sensing.read(k, q, self.u_prev, self.q_d[k])
        u = np.empty(3)
        _slotine_li_step(
            k, qm, ed_f, self.q_d, self.qd_d, self.qdd_d, self.lam, self.k_d, self.gamma,
            self.period, k >= self._k_adapt, self.theta, self._geo.d3_offset, self._g,
            self._table, self._Y, u,
        )  # fmt: skip
        return self._finish(k, qm, u)


_slotine_li_entries = law_kernel(slotine_li_entries)


@law_kernel
def _slotine_li_step(  # type: ignore[no-untyped-def]
    k, qm, ed_f, q_d, qd_d, qdd_d, lam, k_d, gamma, period, adapt, theta, d3_offset, g, table, Y, u
):
    """:meth:`SlotineLi.__call__` after sensing: ``u`` (3,) and, if ``adapt``, ``theta`` in place.

    ``e = q_m - q_d``, ``ė = -ė_f``, ``s = ė + Λ e``, ``v = q̇_d - Λ e``, ``a = q̈_d - Λ ė``;
    ``τ = Y(q_m, q̇_d + ė, v, a) θ - K_D s``; ``θ ← θ - Γ Yᵀ s / rate``; ``u`` the motor
    torques of ``τ`` at ``(q̇_d + ė, a)``.
    """
    vf, s, v, a = np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    for j in range(3):
        e = qm[j] - q_d[k, j]
        ed = -ed_f[j]
        vf[j] = qd_d[k, j] + ed
        s[j] = ed + lam[j] * e
        v[j] = qd_d[k, j] - lam[j] * e
        a[j] = qdd_d[k, j] - lam[j] * ed
    r = qm[2] + d3_offset
    _step.fill_entries(_slotine_li_entries(r, vf[0], vf[2], v[0], v[2], a[0], a[1], a[2], g), v, Y)
    n = theta.shape[0]
    for j in range(3):
        yt = 0.0
        for i in range(n):
            yt += Y[j, i] * theta[i]
        u[j] = yt - k_d[j] * s[j]  # the joint effort, turned into a motor torque below
    if adapt:
        for i in range(n):
            ys = Y[0, i] * s[0] + Y[1, i] * s[1] + Y[2, i] * s[2]
            theta[i] = theta[i] - gamma[i] * ys * period
    for j in range(3):
        u[j] = _step.motor_torque(u[j], vf[j], a[j], table, j)


def _threshold_of(detector: object) -> float:
    """The detector's threshold in use (``threshold_``, else ``threshold``; inf if neither)."""
    for name in ("threshold_", "threshold"):
        value = getattr(detector, name, None)
        if value is not None:
            return float(value)
    return math.inf
