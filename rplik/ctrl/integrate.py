"""Fast integrators of the closed loop with reduced drives, continuous or sampled-data.

:func:`rplik.ctrl.closed_loop` is the loop as python-control blocks; integrating it through
:func:`control.input_output_response` pays python-control's per-block bookkeeping at every
right-hand-side call. :class:`ReducedLoop` is the same loop as one numpy right-hand side
assembled from the same laws, each written once: the plant
(:meth:`rplik.ctrl.PlantModel.accelerations`), the control law
(:meth:`rplik.ctrl.PidGains.command`) and the drive lag
(:func:`rplik.drives.torque_lag_rate`, :func:`rplik.drives.torque_lag_held`).

:func:`integrate_sampled` runs any discrete-time controller ``controller(k, t_k, q, qd) -> u``
(:class:`SampledPid` is the PD/PID with feedforward) against the continuous plant and drives,
its commands held between samples: the place for a block that estimates while it controls.
Each hold interval is one call of a compiled kernel (``rplik.ctrl._sampled``) built from the
compiled twins of the same laws (:func:`rplik._jit.law_kernel`), on the plant's
:attr:`~rplik.ctrl.PlantModel.packed` numbers read after every controller call (so a
controller may swap ``loop.plant``); it agrees with the numpy plant at rounding level.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from rplik.ctrl._hold import hold_interval_numpy
from rplik.ctrl._sampled import hold_interval
from rplik.ctrl.pid import PidGains
from rplik.ctrl.plant import PlantModel
from rplik.ctrl.reference import ReferenceSpline
from rplik.ctrl.sensing import quantise
from rplik.drives.reduced import torque_lag_rate
from rplik.exceptions import ShapeError, SimulationError

__all__ = ["ReducedLoop", "SampledPid", "integrate_continuous", "integrate_sampled"]

#: A discrete-time controller: ``(k, t_k, q, qd) -> u`` (sample index, time in s, joint
#: positions and velocities (nj,), returned motor torque commands (nj,) in N·m, held until the
#: next sample).
SampledController = Callable[[int, float, NDArray[np.float64], NDArray[np.float64]], NDArray]

_SAMPLED_STEP = 0.5
"""Largest Runge-Kutta step of :func:`integrate_sampled`, in units of ``1 / w_c``."""


class ReducedLoop:
    """The closed loop with reduced drives, as one numpy right-hand side.

    States ``q, qd, T_e`` [, ``xi``]; the references and feedforward are interpolated between
    samples with a cubic spline (smooth, so the implicit Radau integrator takes long steps
    across the stiff current-loop lag) that returns the samples themselves at their times
    (:class:`rplik.ctrl.reference.ReferenceSpline`).

    Parameters
    ----------
    plant : PlantModel
        The arm with its drive trains.
    gains : PidGains
        Feedback gains (a PID adds the integral states ``xi``).
    bandwidth : float
        Current-loop bandwidth ``w_c`` of the reduced drives, rad/s.
    t : numpy.ndarray, shape (n,)
        Sample times of the reference, s.
    q_ref, qd_ref, T_ff : numpy.ndarray, shape (n, nj)
        Reference (rad, m; /s) and feedforward torques (N·m) at ``t``.
    """

    def __init__(
        self,
        plant: PlantModel,
        gains: PidGains,
        bandwidth: float,
        t: NDArray[np.float64],
        q_ref: NDArray[np.float64],
        qd_ref: NDArray[np.float64],
        T_ff: NDArray[np.float64],
    ) -> None:
        self.plant, self.gains = plant, gains
        self.pid = not gains.is_pd
        self.wc = bandwidth
        self.nj = int(q_ref.shape[1])
        self.spline = ReferenceSpline(t, np.hstack([q_ref, qd_ref, T_ff]))

    @property
    def state_labels(self) -> list[str]:
        """State names, in the naming of :func:`rplik.ctrl.closed_loop`."""
        joints = range(self.nj)
        names = [f"arm_q[{j}]" for j in joints] + [f"arm_qd[{j}]" for j in joints]
        names += [f"drive{j + 1}_T_e" for j in joints]
        return names + ([f"pid_xi[{j}]" for j in joints] if self.pid else [])

    def from_interconnect_state(self, x: NDArray[np.float64], labels: list[str]) -> NDArray:
        """Reorder a state vector of :func:`rplik.ctrl.closed_loop` into this loop's order."""
        index = {name: k for k, name in enumerate(labels)}
        return np.array([x[index[name]] for name in self.state_labels])

    def refs(self, t: float) -> NDArray[np.float64]:
        """``q_ref, qd_ref, T_ff`` at time ``t`` (3 nj,)."""
        return self.spline(t)

    def accelerations(self, q: NDArray, qd: NDArray, te: NDArray) -> NDArray[np.float64]:
        """Joint accelerations (nj,) of the arm and its transmissions under motor torques ``te``."""
        return self.plant.accelerations(q, qd, te)

    def command(self, q: NDArray, qd: NDArray, ref: NDArray, xi: NDArray | None) -> NDArray:
        """Torque commands of the PD/PID plus feedforward for state ``q, qd``, integral ``xi``."""
        n = self.nj
        return self.gains.command(
            ref[0:n] - q, ref[n : 2 * n] - qd, ref[2 * n : 3 * n], xi if self.pid else None
        )

    def rhs_at(self, x: NDArray[np.float64], ref: NDArray[np.float64]) -> NDArray[np.float64]:
        """The state derivative for state ``x`` and reference values ``ref`` (:meth:`refs`)."""
        n = self.nj
        q, qd, te = x[0:n], x[n : 2 * n], x[2 * n : 3 * n]
        t_ref = self.command(q, qd, ref, x[3 * n : 4 * n] if self.pid else None)
        parts = [qd, self.accelerations(q, qd, te), torque_lag_rate(t_ref, te, self.wc)]
        if self.pid:
            parts.append(ref[0:n] - q)
        return np.concatenate(parts)

    def __call__(self, t: float, x: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.rhs_at(x, self.refs(t))


class SampledPid:
    """The PD/PID plus feedforward of a :class:`ReducedLoop` as a sampled-data controller.

    At sample ``k`` (time ``t_k``) it reads the joints, reads the reference, accumulates the
    integral ``xi += e_k / rate`` (from the second sample on) and returns the command plus the
    input disturbance, which :func:`integrate_sampled` holds until the next sample (no
    computation delay).

    What it reads is the exact joint state, or, with ``resolution``, what an encoder gives: the
    position plus ``position_noise[k]``, quantised to the counts
    (:func:`rplik.ctrl.sensing.quantise`), and the velocity as the backward difference of those
    readings (zero at the first sample). The noise and the quantisation are then *inside* the
    loop: the feedback acts on them.

    Parameters
    ----------
    loop : ReducedLoop
        Supplies the reference, the feedforward and the control law.
    rate_hz : float
        Sample rate, Hz.
    resolution : numpy.ndarray, shape (nj,), optional
        Joint-side size of one encoder count (rad or m). Default: the exact state is fed back.
    position_noise : numpy.ndarray, shape (n_ctrl, nj), optional
        Position noise added before the quantisation at each sample (rad or m), drawn by the
        caller from a seeded generator; needs ``resolution``.
    disturbance : numpy.ndarray, shape (n_ctrl, nj), optional
        Torque added to the command at each sample and held with it (N·m at the motor: an input
        disturbance the feedback must reject).

    Attributes
    ----------
    q_read : list of numpy.ndarray
        The positions the controller fed back, one (nj,) per sample.

    Examples
    --------
    >>> from rplik.ctrl.pid import PidGains
    >>> from rplik.ctrl.plant import PlantModel, default_drives
    >>> from rplik.manipulator import CylindricalManipulator
    >>> plant = PlantModel(CylindricalManipulator(), default_drives())
    >>> t = np.array([0.0, 1.0])
    >>> ref = np.tile([0.1, 0.3, 0.4], (2, 1))
    >>> loop = ReducedLoop(plant, PidGains(1.0, 0.0), 1e3, t, ref, 0 * ref, 0 * ref)
    >>> pid = SampledPid(loop, 1e3, resolution=np.full(3, 0.01))
    >>> pid(0, 0.0, np.array([0.094, 0.3, 0.4]), np.zeros(3)).round(6).tolist()
    [0.01, 0.0, 0.0]
    """

    def __init__(
        self,
        loop: ReducedLoop,
        rate_hz: float,
        *,
        resolution: NDArray[np.float64] | None = None,
        position_noise: NDArray[np.float64] | None = None,
        disturbance: NDArray[np.float64] | None = None,
    ) -> None:
        self.loop = loop
        self.period = 1.0 / rate_hz
        self.xi = np.zeros(loop.nj)  # integral of the sampled error, rad·s or m·s
        if position_noise is not None and resolution is None:
            raise ShapeError("SampledPid: 'position_noise' needs the encoder 'resolution'.")
        self.resolution = resolution
        self.position_noise = position_noise
        self.disturbance = disturbance
        self.q_read: list[NDArray[np.float64]] = []

    def _read(self, k: int, q: NDArray, qd: NDArray) -> tuple[NDArray, NDArray]:
        if self.resolution is None:
            return q, qd
        noise = 0.0 if self.position_noise is None else self.position_noise[k]
        q_m = quantise(q, noise, self.resolution)
        qd_m = (q_m - self.q_read[-1]) / self.period if self.q_read else np.zeros_like(q)
        return q_m, qd_m

    def __call__(self, k: int, t_k: float, q: NDArray, qd: NDArray) -> NDArray[np.float64]:
        q, qd = self._read(k, q, qd)
        self.q_read.append(q)
        ref = self.loop.refs(t_k)
        n = self.loop.nj
        if self.loop.pid and k > 0:
            self.xi = self.xi + (ref[0:n] - q) * self.period
        u = self.loop.command(q, qd, ref, self.xi)
        return u if self.disturbance is None else u + self.disturbance[k]


def integrate_continuous(
    loop: ReducedLoop, t: NDArray[np.float64], x0: NDArray[np.float64], rtol: float, atol: float
) -> NDArray[np.float64]:
    """The continuous closed loop by Radau; the states at ``t``, ``(n, 9)`` or ``(n, 12)``."""
    sol = solve_ivp(loop, (t[0], t[-1]), x0, method="Radau", t_eval=t, rtol=rtol, atol=atol)
    if not sol.success:  # pragma: no cover - solver failure
        raise SimulationError(f"The closed-loop simulation failed: {sol.message}")
    return sol.y.T


def integrate_sampled(
    loop: ReducedLoop,
    controller: SampledController,
    t: NDArray[np.float64],
    x0: NDArray[np.float64],
    rate_hz: float,
    rk_step: float = _SAMPLED_STEP,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The plant and drives of ``loop`` under ``controller`` sampled at ``rate_hz`` and held.

    Between two instants of the union of controller and log times the command ``u`` is
    constant, so each drive's lag is solved exactly (:func:`rplik.drives.torque_lag_held`)
    and only the arm, which is not stiff, is integrated: classical Runge-Kutta with steps of
    at most ``rk_step / w_c`` (0.27 ms for the default drives and ``rk_step = 0.5``). Against
    scipy at rtol 1e-11 the positions then agree to better than 1e-7 (2e-7 with ``1 / w_c``
    steps, 1e-10 with ``0.1 / w_c``), while holding the commands for 2 ms moves them by about
    2e-4. A coarser ``rk_step`` trades accuracy for speed: on the reproduction's 10 s helix at
    1 kHz ``rk_step = 2`` (one step per 1 ms hold, a fourth of the default's plant evaluations)
    moves the positions by about 1.0e-7 rad or m from the default, about 1 % of an encoder count
    (``tests/test_integrate_step.py``).

    Parameters
    ----------
    loop : ReducedLoop
        The plant and drives (its own controller is not used here).
    controller : callable
        ``controller(k, t_k, q, qd) -> u``, called at ``t_k = t[0] + k / rate_hz``.
    t : numpy.ndarray, shape (n,)
        Log times, s.
    x0 : numpy.ndarray, shape (3 nj,) or more
        Initial ``q, qd, T_e``. The RPP arm runs the compiled plant (``rplik.ctrl._sampled``),
        any other model its numpy twin (``rplik.ctrl._hold``).
    rate_hz : float
        Controller rate, Hz.
    rk_step : float, optional
        Largest Runge-Kutta step in units of ``1 / w_c`` (default 0.5); a hold interval shorter
        than it is one step.

    Returns
    -------
    states : numpy.ndarray, shape (n, 3 nj)
        ``q, qd, T_e`` at ``t``.
    held : numpy.ndarray, shape (n, nj)
        The command held at each log time, N·m.
    """
    nj = loop.nj
    x = np.array(x0[0 : 3 * nj], dtype=np.float64)  # q, qd, T_e, advanced in place
    t = np.array(t, dtype=np.float64)  # a writable copy: one compiled signature for every caller
    period = 1.0 / rate_hz
    snap = 1e-9 * period
    n_ctrl = int(np.floor((t[-1] - t[0]) / period * (1.0 + 1e-12))) + 1
    t_ctrl = t[0] + period * np.arange(n_ctrl)
    out = np.empty((t.size, 3 * nj))
    held = np.empty((t.size, nj))
    i_log = 0
    wc, step = float(loop.wc), float(rk_step)  # one compiled signature: floats
    for k in range(n_ctrl):
        t_k = float(t_ctrl[k])
        u = np.array(controller(k, t_k, x[0:nj].copy(), x[nj : 2 * nj].copy()), dtype=np.float64)
        if u.shape != (nj,):  # the compiled hold reads u[0..nj-1] unchecked
            raise ShapeError(
                f"The controller of integrate_sampled must return {nj} motor torques. "
                f"Got shape {u.shape} at sample {k} (t = {t_k:g} s) instead."
            )
        last = k + 1 == n_ctrl
        t_end = float(t[-1] if last else t_ctrl[k + 1])
        plant = loop.plant  # read after the controller ran: it may swap loop.plant
        if plant.packed is None:  # any model: the numpy twin of the compiled hold
            i_log = hold_interval_numpy(
                plant, x, u, wc, step, t_k, t_end, last, snap, t, i_log, out, held
            )
        else:
            i_log = hold_interval(
                plant.packed, x, u, wc, step, t_k, t_end, last, snap, t, i_log, out, held
            )
    return out, held
