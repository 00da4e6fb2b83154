"""The measurement chain of a drive: phase currents, reconstructed voltages, the encoder.

What a drive logs during commissioning, and with which errors (all seeded):

* **phase currents** ``ia, ib, ic``: one sensor per phase, Gaussian noise of
  ``current_noise_lsb`` LSB, then an ``adc_bits`` ADC over ``±current_range × I_peak``
  (the noise dithers the quantiser, so a mean over many samples is not biased by it);
* **phase voltages** ``ua, ub, uc`` (to the star point): a drive does not measure them, it logs
  what it commands, the duty cycles times its reading of the DC link. The reading has a
  relative Gaussian error ``dc_link_noise`` (common to the three phases) and each phase the
  PWM's resolution of ``V_dc / 2**pwm_bits``, dithered by the modulator (a uniform error of
  half a step). ``V_dc = √2 V_line`` (a diode rectifier at no load);
* **encoder**: the shaft angle quantised to ``counts_per_rev`` counts (``qm``), and the
  drive's speed, the difference of two quantised angles over one sample (``w``).

Not modelled (a calibrated, dead-time-compensated drive): sensor gain and offset errors, the
inverter's dead time and its threshold voltages, PWM ripple (the inverter is an average-value
model: the machine sees the commanded voltage).

The three-phase quantities and the dq/αβ vector of the models are related by the
amplitude-invariant Clarke transform (:func:`clarke`, :func:`phases`): a balanced set of phase
peak ``X`` is a vector of length ``X``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import check_int, check_positive

__all__ = ["DriveSensors", "clarke", "phases"]

_SQRT3 = math.sqrt(3.0)


def clarke(
    a: ArrayLike, b: ArrayLike, c: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Amplitude-invariant Clarke transform: three phase values to ``(α, β)``.

    ``α = (2a - b - c) / 3``, ``β = (b - c) / √3`` (the zero-sequence part is dropped).

    Parameters
    ----------
    a, b, c : array_like
        Phase values (any unit), same shape.

    Returns
    -------
    alpha, beta : numpy.ndarray
        The stationary-frame components, same unit.

    Examples
    --------
    >>> alpha, beta = clarke(1.0, -0.5, -0.5)
    >>> float(alpha), float(beta)
    (1.0, 0.0)
    """
    a, b, c = (np.asarray(v, dtype=float) for v in (a, b, c))
    return (2.0 * a - b - c) / 3.0, (b - c) / _SQRT3


def phases(
    alpha: ArrayLike, beta: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Inverse of :func:`clarke` for a set without zero sequence: ``(α, β)`` to ``(a, b, c)``.

    Parameters
    ----------
    alpha, beta : array_like
        Stationary-frame components, same shape.

    Returns
    -------
    a, b, c : numpy.ndarray
        Phase values.

    Examples
    --------
    >>> a, b, c = phases(1.0, 0.0)
    >>> float(a), float(b), float(c)
    (1.0, -0.5, -0.5)
    """
    alpha, beta = np.asarray(alpha, dtype=float), np.asarray(beta, dtype=float)
    return alpha, -0.5 * alpha + 0.5 * _SQRT3 * beta, -0.5 * alpha - 0.5 * _SQRT3 * beta


@dataclass(frozen=True)
class DriveSensors:
    """Sample rate, ranges, resolutions and noise of a drive's measurements.

    Parameters
    ----------
    sample_rate_Hz : float
        Log sample rate, Hz (default 5 kHz).
    current_range : float
        Current sensor full scale, a multiple of the rated peak current (default 3).
    adc_bits : int
        Current ADC resolution, bits (default 12).
    current_noise_lsb : float
        Current sensor noise, standard deviation in ADC steps (default 1.5).
    pwm_bits : int
        Resolution of the duty cycle, bits (default 12).
    dc_link_noise : float
        Relative standard deviation of the DC-link reading (default 1e-3).
    counts_per_rev : int
        Encoder counts per revolution after quadrature (default 8192).

    Examples
    --------
    >>> s = DriveSensors()
    >>> s.sample_rate_Hz, round(s.current_lsb(10.0), 5)
    (5000.0, 0.01465)
    """

    sample_rate_Hz: float = 5000.0
    current_range: float = 3.0
    adc_bits: int = 12
    current_noise_lsb: float = 1.5
    pwm_bits: int = 12
    dc_link_noise: float = 1e-3
    counts_per_rev: int = 8192

    def __post_init__(self) -> None:
        for key in ("sample_rate_Hz", "current_range"):
            object.__setattr__(self, key, check_positive(getattr(self, key), key, "DriveSensors"))
        for key in ("current_noise_lsb", "dc_link_noise"):
            value = check_positive(getattr(self, key), key, "DriveSensors", strict=False)
            object.__setattr__(self, key, value)
        for key in ("adc_bits", "pwm_bits", "counts_per_rev"):
            check_int(getattr(self, key), key, "DriveSensors", minimum=1)

    @property
    def dt(self) -> float:
        """Sample period, s."""
        return 1.0 / self.sample_rate_Hz

    def current_lsb(self, I_peak_A: float) -> float:
        """One step of the current ADC for a motor of rated peak current ``I_peak_A``, A."""
        return 2.0 * self.current_range * I_peak_A / 2**self.adc_bits

    def pwm_step(self, V_line_rms: float) -> float:
        """One step of the phase voltage the PWM can set, ``V_dc / 2**pwm_bits``, V."""
        return math.sqrt(2.0) * V_line_rms / 2**self.pwm_bits

    def currents(
        self, i_abc: NDArray[np.float64], I_peak_A: float, rng: np.random.Generator
    ) -> NDArray[np.float64]:
        """Measured phase currents, shape ``(n, 3)``, A: noise, then the ADC's steps."""
        lsb = self.current_lsb(I_peak_A)
        noisy = i_abc + rng.normal(0.0, self.current_noise_lsb * lsb, i_abc.shape)
        full = self.current_range * I_peak_A
        return np.clip(np.round(noisy / lsb) * lsb, -full, full)

    def voltages(
        self, v_abc: NDArray[np.float64], V_line_rms: float, rng: np.random.Generator
    ) -> NDArray[np.float64]:
        """Logged phase voltages, shape ``(n, 3)``, V: DC-link reading and PWM resolution."""
        gain = 1.0 + rng.normal(0.0, self.dc_link_noise, (v_abc.shape[0], 1))
        step = self.pwm_step(V_line_rms)
        return v_abc * gain + rng.uniform(-0.5 * step, 0.5 * step, v_abc.shape)

    def encoder(
        self, theta: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Quantised shaft angle (rad) and the drive's speed from it (rad/s), both ``(n,)``.

        The speed at sample ``k`` is ``(θ_q[k] - θ_q[k-1]) / dt`` (the first sample repeats the
        second's).
        """
        step = 2.0 * math.pi / self.counts_per_rev
        q = np.floor(theta / step) * step
        w = np.empty_like(q)
        w[1:] = np.diff(q) / self.dt
        w[0] = w[1] if q.size > 1 else 0.0
        return q, w
