"""What recorded phase currents alone support: frequency, magnitude, balance, and the no-load
current an equivalent circuit predicts from a nameplate.

Currents without voltages or speed identify no circuit parameter. What they do give:

* the **phasor of each phase**, tracked recursively against a reference turning at the
  nominal frequency, ``φ_k = ω0 t_k``: ``i_p = a_p cos φ + b_p sin φ + c_p``, one RLS with
  forgetting (:class:`rplik.filters.RecursiveLeastSquares`) whose three outputs share the
  regressor row; magnitudes (rms), phase differences (ideally 120°) and the negative-sequence
  share ``|I₂| / |I₁|`` (the current unbalance) follow from them;
* the **fundamental frequency**: the positive-sequence phasor drifts against the reference at
  ``ω - ω0``; a second RLS follows its angle, ``θ_k = θ0 + Δω t_k``. The phasor RLS lags a
  phasor that turns, so the reference then moves to the mean estimate of the record's second
  half and the pass is repeated until it stays (the error shrinks about fivefold per pass):
  the last pass's reference is the record's fundamental, and its recursive estimates follow
  the variations around it. (The one-step rotation
  ``s_k = e^{jωT} s_{k-1}`` of the current vector, linear too, is biased by the unbalance: a
  negative sequence of 3 % pulls it 0.1 Hz low on the recorded motor.)
* beside it, the **no-load current of an equivalent circuit** made from the nameplate
  (:func:`no_load_current_prediction`): a shipped record scaled to the nameplate's power,
  voltage and frequency in per unit, its rotor resistance set to give the rated slip.
"""

from __future__ import annotations

import cmath
import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

from rplik._validation import as_finite_array, check_in_interval, check_int, check_positive
from rplik.drives import list_motors, load_motor
from rplik.exceptions import ParameterError, ShapeError
from rplik.filters import RecursiveLeastSquares

__all__ = ["FundamentalTrack", "no_load_current_prediction", "track_fundamental"]

_A = cmath.exp(2j * math.pi / 3.0)

#: Most passes of :func:`track_fundamental` (each moves the reference to the last estimate;
#: the error shrinks about fivefold per pass).
MAX_PASSES = 16


@dataclass(frozen=True)
class FundamentalTrack:
    """The recursive estimates of :func:`track_fundamental`, one row per sample.

    Attributes
    ----------
    t : numpy.ndarray, shape (n,)
        Sample times, s.
    frequency_Hz : numpy.ndarray, shape (n,)
        Fundamental frequency, Hz.
    phasors : numpy.ndarray of complex, shape (n, 3)
        Phasor of each phase (peak, A) against the reference ``ω0 t``.

    Examples
    --------
    >>> t = np.arange(2000) / 1000.0
    >>> i = np.stack([np.cos(2 * np.pi * 60 * t - k * 2 * np.pi / 3) for k in range(3)], 1)
    >>> tr = track_fundamental(t, i, f0_Hz=60.0)
    >>> round(float(tr.frequency_Hz[-1]), 6), round(float(tr.rms_A[-1, 0]), 6)
    (60.0, 0.707107)
    """

    t: NDArray[np.float64]
    frequency_Hz: NDArray[np.float64]
    phasors: NDArray[np.complex128]

    @property
    def rms_A(self) -> NDArray[np.float64]:
        """Rms magnitude of each phase, (n, 3), A."""
        return np.abs(self.phasors) / math.sqrt(2.0)

    @property
    def phase_shift_deg(self) -> NDArray[np.float64]:
        """Phase of b behind a and of c behind b, (n, 2), degrees (120 when balanced)."""
        p = self.phasors
        ab = np.angle(p[:, 0] / p[:, 1], deg=True) % 360.0
        bc = np.angle(p[:, 1] / p[:, 2], deg=True) % 360.0
        return np.column_stack([ab, bc])

    @property
    def unbalance(self) -> NDArray[np.float64]:
        """Negative- over positive-sequence magnitude ``|I₂| / |I₁|``, (n,)."""
        a, b, c = self.phasors.T
        pos = (a + _A * b + _A * _A * c) / 3.0
        neg = (a + _A * _A * b + _A * c) / 3.0
        return np.abs(neg) / np.abs(pos)

    def summary(self, settle_s: float = 0.2) -> dict[str, float]:
        """Means over the samples after ``settle_s`` (the estimators' start-up)."""
        sel = self.t >= self.t[0] + settle_s
        return {
            "frequency_Hz": float(np.mean(self.frequency_Hz[sel])),
            "rms_a_A": float(np.mean(self.rms_A[sel, 0])),
            "rms_b_A": float(np.mean(self.rms_A[sel, 1])),
            "rms_c_A": float(np.mean(self.rms_A[sel, 2])),
            "shift_ab_deg": float(np.mean(self.phase_shift_deg[sel, 0])),
            "shift_bc_deg": float(np.mean(self.phase_shift_deg[sel, 1])),
            "unbalance": float(np.mean(self.unbalance[sel])),
        }


def track_fundamental(
    t: ArrayLike,
    i_abc: ArrayLike,
    *,
    lam_frequency: float = 0.995,
    lam_phasor: float = 0.995,
    f0_Hz: float = 50.0,
) -> FundamentalTrack:
    """Track the fundamental frequency and the three phasors of recorded phase currents.

    Parameters
    ----------
    t : array_like, shape (n,)
        Uniform sample times, s.
    i_abc : array_like, shape (n, 3)
        Phase currents, A.
    lam_frequency, lam_phasor : float, optional
        Forgetting factors of the frequency and the phasor RLS (memory ``1 / (1 - λ)``
        samples; default 200).
    f0_Hz : float, optional
        Nominal frequency of the reference, Hz (the nameplate's).

    Returns
    -------
    FundamentalTrack

    Raises
    ------
    ShapeError
        If ``i_abc`` is not ``(n, 3)`` with ``n`` matching ``t``.
    ParameterError
        If the samples are not uniform.

    Examples
    --------
    >>> t = np.arange(1000) / 1000.0
    >>> w = 2 * np.pi * 59.5
    >>> i = np.stack([2.8 * np.cos(w * t - k * 2 * np.pi / 3) for k in range(3)], 1)
    >>> s = track_fundamental(t, i, f0_Hz=60.0).summary()
    >>> round(s["frequency_Hz"], 4), round(s["shift_ab_deg"], 4), s["unbalance"] < 1e-4
    (59.5, 120.0, True)
    """
    t = as_finite_array(t, "t", (None,), "track_fundamental")
    i_abc = as_finite_array(i_abc, "i_abc", (t.size, 3), "track_fundamental")
    if t.size < 10:
        raise ShapeError(f"track_fundamental needs at least 10 samples, got {t.size}.")
    dt = (t[-1] - t[0]) / (t.size - 1)
    if not np.allclose(np.diff(t), dt, rtol=1e-6, atol=0.0):
        raise ParameterError("The 't' argument of track_fundamental must be uniformly sampled.")
    check_positive(f0_Hz, "f0_Hz", "track_fundamental")
    f_ref = f0_Hz
    for _ in range(MAX_PASSES):  # the reference follows the estimate: each pass starts nearer
        omega, phasors = _track(t, i_abc, 2.0 * math.pi * f_ref, lam_frequency, lam_phasor)
        f_new = float(np.mean(omega[t.size // 2 :])) / (2.0 * math.pi)
        done = abs(f_new - f_ref) < 1e-8 * f_ref
        f_ref = f_new
        if done:
            break
    return FundamentalTrack(t=t, frequency_Hz=omega / (2.0 * math.pi), phasors=phasors)


def _track(
    t: NDArray[np.float64],
    i_abc: NDArray[np.float64],
    w0: float,
    lam_frequency: float,
    lam_phasor: float,
) -> tuple[NDArray[np.float64], NDArray[np.complex128]]:
    """One pass: the phasors against ``w0 t`` and the frequency from their drift."""
    # the phasors: one RLS, its three outputs (the phases) sharing the row [cos φ, sin φ, 1]
    phase = w0 * (t - t[0])
    rows = np.column_stack([np.cos(phase), np.sin(phase), np.ones_like(phase)])
    scale = float(np.max(np.abs(i_abc))) or 1.0
    ph = RecursiveLeastSquares(3, 3, lam=lam_phasor, P0=1e3, shared_regressor=True)
    x = ph.batch_filter(i_abc / scale, rows).x * scale  # (n, 3 params, 3 phases)
    phasors = x[:, 0, :] - 1j * x[:, 1, :]
    # the positive sequence drifts against the reference at ω - ω0: an RLS on its angle,
    # θ_k = θ0 + Δω (t_k - t_0), linear in (θ0, Δω)
    a, b, c = phasors.T
    angle = np.unwrap(np.angle(a + _A * b + _A * _A * c))
    drift = RecursiveLeastSquares(2, 1, lam=lam_frequency, P0=1e6)
    h = np.column_stack([np.ones_like(t), t - t[0]])
    return w0 + drift.batch_filter(angle, h).x[:, 1], phasors


def _scaled_template(
    name: str, rated_power_W: float, V_line_rms: float, f_Hz: float, pole_pairs: int
):  # type: ignore[no-untyped-def]
    """A shipped record in per unit of the new nameplate (reactances kept in per unit)."""
    m = load_motor(name)
    if m.rated is not None:  # the rated data hold at the operating temperature
        m = m.at_temperature(m.rated.operating_temperature_C)
    kz = (V_line_rms**2 / rated_power_W) / (m.V_line_rms**2 / m.rated_power_W)
    kl = kz * m.f_Hz / f_Hz
    return dataclasses.replace(
        m,
        Rs=m.Rs * kz,
        Rr=m.Rr * kz,
        Lls=m.Lls * kl,
        Llr=m.Llr * kl,
        Lm=m.Lm * kl,
        V_line_rms=V_line_rms,
        f_Hz=f_Hz,
        pole_pairs=pole_pairs,
        rated_power_W=rated_power_W,
        rated=None,
        name=f"{name} scaled",
    )


def no_load_current_prediction(
    rated_power_W: float,
    V_line_rms: float,
    f_Hz: float,
    n_rated_rpm: float,
    pole_pairs: int,
    templates: list[str] | None = None,
) -> pd.DataFrame:
    """No-load and rated current of equivalent circuits made from a nameplate.

    Each shipped record is taken in per unit of its own rating (impedances over
    ``V_line² / P``, reactances at its frequency) and set in the new nameplate's base; its
    rotor resistance is then scaled so that its slip at the rated output is the nameplate's.
    The no-load current is the circuit's at synchronous speed.

    Parameters
    ----------
    rated_power_W : float
        Rated output, W.
    V_line_rms : float
        Line voltage the motor runs at, V rms.
    f_Hz : float
        Supply frequency, Hz.
    n_rated_rpm : float
        Rated speed, rev/min (below synchronous).
    pole_pairs : int
        Pole pairs.
    templates : list of str, optional
        Records to scale (default every shipped one).

    Returns
    -------
    pandas.DataFrame
        One row per template: ``I_no_load_A`` and ``I_rated_A`` (rms), their ratio and the
        power factor at rated output.

    Examples
    --------
    >>> df = no_load_current_prediction(559.3, 230.0, 60.0, 1725.0, 2, ["IM_5HP_460V_60Hz"])
    >>> round(float(df["I_no_load_A"].iloc[0]), 3) > 0.0
    True
    """
    from rplik.drives.motor import equivalent_circuit

    check_positive(rated_power_W, "rated_power_W", "no_load_current_prediction")
    check_positive(V_line_rms, "V_line_rms", "no_load_current_prediction")
    check_positive(f_Hz, "f_Hz", "no_load_current_prediction")
    check_int(pole_pairs, "pole_pairs", "no_load_current_prediction", minimum=1)
    n_sync = 60.0 * f_Hz / pole_pairs
    check_in_interval(
        n_rated_rpm, "n_rated_rpm", 0.5 * n_sync, n_sync, "no_load_current_prediction"
    )
    slip = 1.0 - n_rated_rpm / n_sync
    rows = []
    for name in templates or list_motors():
        base = _scaled_template(name, rated_power_W, V_line_rms, f_Hz, pole_pairs)

        def output_at_slip(k: float, base=base) -> float:
            m = dataclasses.replace(base, Rr=base.Rr * k)
            ec = equivalent_circuit(m, slip)
            return ec["T_e"] * ec["omega_m"] - rated_power_W

        # the output at the rated slip rises, then falls with the rotor resistance; the
        # physical root is on the falling side (the rotor current limited by Rr / s, the
        # operating point below pull-out)
        ks = np.geomspace(1e-3, 1e3, 121)
        values = np.array([output_at_slip(k) for k in ks])
        falls = np.flatnonzero((values[:-1] > 0.0) & (values[1:] <= 0.0))
        if falls.size == 0:
            continue  # no rotor resistance gives the rated output at the rated slip
        j = int(falls[-1])
        k = brentq(output_at_slip, ks[j], ks[j + 1], xtol=1e-14, rtol=1e-12)
        m = dataclasses.replace(base, Rr=base.Rr * k)
        rated = equivalent_circuit(m, slip)
        no_load = equivalent_circuit(m, 1e-9)
        rows.append(
            {
                "template": name,
                "I_no_load_A": no_load["I_s_rms"],
                "I_rated_A": rated["I_s_rms"],
                "no_load_over_rated": no_load["I_s_rms"] / rated["I_s_rms"],
                "power_factor_rated": rated["power_factor"],
            }
        )
    return pd.DataFrame(rows).set_index("template")
