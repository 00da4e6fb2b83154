"""The electrical parameters from the standstill and no-load logs.

**Rs (``dc_injection``).** With the current held at ``I`` in phase a the stator voltage relaxes
as the rotor flux builds, ``v_α = Rs i_α + R'r ΔI e^{-(t - t_j)/Tr}`` on level ``j``; fitted
with one time constant for all levels (:func:`~rplik.commissioning.fits.exponential_fit`),
``Rs`` is the linear coefficient of ``i_α``. The current loop's own settling (20 ms after each
ramp) is left out.

**The impedance (``standstill_ac``, ``no_load``).** Each steady window gives the phasor of the
voltage and of the current (:func:`~rplik.commissioning.fits.phasor` for the single-phase test,
the positive sequence of :func:`~rplik.commissioning.fits.sequence_phasor` for the three-phase
one) and so the impedance ``Z = V / I`` with its covariance, at the window's frequency ``ω``
and slip ``s`` (1 at standstill; ``1 - p ω_m / ω`` at no load, the speed the slope of the
encoder angle: the slip of an unloaded machine is 1e-4, and the no-load resistance is mostly
``s (ω LM)² / R'r``, so one count of the encoder over the window would move it by percents). The
inverse-Γ circuit gives

``Z(ω, s) = Rs + jω Lσ + jω LM R'r / (R'r + jω LM s)``, ``LM = Ls - Lσ``,

nonlinear in ``(Ls, Lσ, R'r)``: fitted by weighted nonlinear least squares
(:func:`scipy.optimize.least_squares`, each impedance whitened by its covariance), with ``Rs``
from the DC test; the covariance is the Gauss-Newton ``(JᵀWJ)⁻¹`` plus the propagated variance
of ``Rs``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

from rplik.commissioning.fits import exponential_fit, phasor, sequence_phasor, slope
from rplik.commissioning.logs import TestLog
from rplik.exceptions import CommissioningError

__all__ = [
    "ImpedanceFit",
    "ImpedanceSample",
    "StatorResistance",
    "fit_impedance",
    "impedance_model",
    "impedance_samples",
    "stator_resistance",
]

#: Time left out after each current ramp of the DC test, s (the current loop settles).
DC_SETTLE_S = 0.02


@dataclass(frozen=True)
class StatorResistance:
    """``Rs`` from the DC test, with the relaxation that came with it.

    Attributes
    ----------
    Rs, Rs_std : float
        Stator resistance and its standard deviation, ohm.
    tau, tau_std : float
        Time constant of the voltage's relaxation (the rotor time constant), s.
    levels_A : list of float
        The held currents, A.

    Examples
    --------
    >>> StatorResistance(1.45, 1e-4, 0.12, 1e-3, [6.0, 12.0]).Rs
    1.45
    """

    Rs: float
    Rs_std: float
    tau: float
    tau_std: float
    levels_A: list[float]


def _too_short(log: TestLog, signal: str, parameter: str, rel: float, limit: float, hint: str):  # type: ignore[no-untyped-def]
    return CommissioningError(
        f"test {log.test!r} ({log.source}) is too short to excite {parameter}: its relative "
        f"standard deviation from {signal!r} is {rel:.3g} (limit {limit:g}); {hint}",
        test=log.test,
        signal=signal,
    )


def stator_resistance(log: TestLog, max_relative_std: float = 0.05) -> StatorResistance:
    """``Rs`` from a ``dc_injection`` log.

    Parameters
    ----------
    log : TestLog
        The checked log.
    max_relative_std : float, optional
        Largest relative standard deviation of ``Rs`` accepted (default 5 %).

    Returns
    -------
    StatorResistance

    Raises
    ------
    CommissioningError
        If a level is shorter than its window, or ``Rs`` is not determined to
        ``max_relative_std`` (levels held too briefly for the relaxation to be told apart).

    Examples
    --------
    >>> from rplik.commissioning import DcInjection, check_log, motor_under_test, run_test
    >>> m = motor_under_test("Imc112M04")
    >>> rs = stator_resistance(check_log(run_test(DcInjection(hold_s=1.0), m, seed=0)))
    >>> abs(rs.Rs / m.Rs - 1.0) < 1e-3
    True
    """
    v_a, _ = log.alpha_beta("u")
    i_a, _ = log.alpha_beta("i")
    masks, windows = [], []
    for k, seg in enumerate(log.segments):
        lo = seg["start_s"] + DC_SETTLE_S
        masks.append(log.window(lo, seg["end_s"], "ia1_A", f"of DC level {k + 1}"))
        windows.append((lo, seg["end_s"]))
    sel = np.any(masks, axis=0)
    fit = exponential_fit(log.t[sel], v_a[sel], i_a[sel, None], windows, (1e-3, 30.0))
    rs, rs_std = float(fit.theta[0]), float(fit.std[0])
    rel = rs_std / abs(rs) if rs != 0.0 else math.inf
    if not rs > 0.0 or rel > max_relative_std:
        raise _too_short(
            log,
            "ia1_A",
            "Rs_ohm",
            rel,
            max_relative_std,
            "hold each DC level longer than a few rotor time constants (DcInjection(hold_s=...))",
        )
    return StatorResistance(
        Rs=rs,
        Rs_std=rs_std,
        tau=fit.tau,
        tau_std=float(fit.std[-1]),
        levels_A=[float(s["current_A"]) for s in log.segments],
    )


@dataclass(frozen=True)
class ImpedanceSample:
    """One measured impedance of the machine.

    Attributes
    ----------
    test : str
        The test it comes from.
    omega : float
        Electrical angular frequency, rad/s.
    slip : float
        Slip (1 at standstill).
    Z : complex
        Impedance, ohm.
    cov : numpy.ndarray, shape (2, 2)
        Covariance of ``(Re Z, Im Z)``, ohm².
    current_A : float
        Current amplitude of the window, A (peak).

    Examples
    --------
    >>> ImpedanceSample("no_load", 314.16, 1e-4, 1.4 + 55j, np.eye(2) * 1e-6, 4.1).slip
    0.0001
    """

    test: str
    omega: float
    slip: float
    Z: complex
    cov: NDArray[np.float64]
    current_A: float


def _ratio_cov(V: complex, cV: NDArray, cur: complex, cI: NDArray) -> tuple[complex, NDArray]:
    """``Z = V / I`` and its covariance from independent ``(Re, Im)`` covariances."""
    Z = V / cur

    def real_matrix(c: complex) -> NDArray[np.float64]:  # multiplication by c on (re, im)
        return np.array([[c.real, -c.imag], [c.imag, c.real]])

    a = real_matrix(1.0 / cur)
    b = real_matrix(-Z / cur)
    return Z, a @ cV @ a.T + b @ cI @ b.T


def impedance_samples(logs: dict[str, TestLog]) -> list[ImpedanceSample]:
    """The impedances of the ``standstill_ac`` windows and the ``no_load`` window.

    Parameters
    ----------
    logs : dict of str to TestLog
        Checked logs by test name (those present are used).

    Returns
    -------
    list of ImpedanceSample

    Examples
    --------
    >>> from rplik.commissioning import NoLoad, check_log, motor_under_test, run_test
    >>> m = motor_under_test("Imc112M04")
    >>> (z,) = impedance_samples({"no_load": check_log(run_test(NoLoad(), m, seed=0))})
    >>> z.test, round(z.Z.imag / (z.omega * m.Ls), 2)
    ('no_load', 1.0)
    """
    out = []
    if "standstill_ac" in logs:
        log = logs["standstill_ac"]
        v_a, _ = log.alpha_beta("u")
        i_a, _ = log.alpha_beta("i")
        for seg in log.segments:
            w = 2.0 * math.pi * seg["frequency_Hz"]
            sel = log.window(seg["start_s"], seg["end_s"], "ia1_A", f"at {seg['frequency_Hz']} Hz")
            V, cV, _ = phasor(log.t[sel], v_a[sel], w)
            current, cI, _ = phasor(log.t[sel], i_a[sel], w)
            Z, cZ = _ratio_cov(V, cV, current, cI)
            out.append(ImpedanceSample("standstill_ac", w, 1.0, Z, cZ, abs(current)))
    if "no_load" in logs:
        log = logs["no_load"]
        v_a, v_b = log.alpha_beta("u")
        i_a, i_b = log.alpha_beta("i")
        (seg,) = log.segments[:1]
        w = 2.0 * math.pi * seg["frequency_Hz"]
        sel = log.window(seg["start_s"], seg["end_s"], "ia1_A", "of the no-load run")
        V, _, cVf, _ = sequence_phasor(log.t[sel], v_a[sel], v_b[sel], w)
        current, _, cIf, _ = sequence_phasor(log.t[sel], i_a[sel], i_b[sel], w)
        Z, cZ = _ratio_cov(V, cVf[:2, :2], current, cIf[:2, :2])
        omega_m, _ = slope(log.t[sel], log.signals["qm1_rad"][sel])
        slip = 1.0 - log.nameplate.pole_pairs * omega_m / w
        out.append(ImpedanceSample("no_load", w, slip, Z, cZ, abs(current)))
    return out


def impedance_model(
    omega: NDArray | float,
    slip: NDArray | float,
    Rs: float,
    Ls: float,
    Lsigma: float,
    Rr_referred: float,
) -> NDArray[np.complex128]:
    """Impedance of the inverse-Γ circuit, ``Rs + jωLσ + jωLM R'r / (R'r + jωLM s)``, ohm.

    Parameters
    ----------
    omega : float or array_like
        Electrical angular frequency, rad/s.
    slip : float or array_like
        Slip.
    Rs, Rr_referred : float
        Stator and referred rotor resistance, ohm.
    Ls, Lsigma : float
        Stator self and transient inductance, H.

    Returns
    -------
    numpy.ndarray of complex
        Impedance, ohm.

    Examples
    --------
    >>> z = impedance_model(314.16, 1.0, 1.45, 0.165, 0.0155, 0.97)
    >>> bool(z.real > 1.45 + 0.9)
    True
    """
    omega, slip = np.asarray(omega, dtype=float), np.asarray(slip, dtype=float)
    jwlm = 1j * omega * (Ls - Lsigma)
    return Rs + 1j * omega * Lsigma + jwlm * Rr_referred / (Rr_referred + jwlm * slip)


@dataclass(frozen=True)
class ImpedanceFit:
    """The inverse-Γ parameters fitted to the impedances.

    Attributes
    ----------
    Rs : float
        Stator resistance, ohm (the DC test's, refined by the impedances when its standard
        deviation was given).
    Ls, Lsigma : float
        Stator self and transient inductance, H.
    Rr_referred : float
        Referred rotor resistance, ohm.
    cov : numpy.ndarray, shape (4, 4)
        Covariance of ``(Rs, Ls, Lsigma, Rr_referred)``.
    samples : list of ImpedanceSample
        The data.
    chi2 : float
        Weighted residual sum of squares, the DC test's ``Rs`` included (about its degrees of
        freedom, ``2 n - 3``, when the model and the covariances hold).

    Examples
    --------
    >>> ImpedanceFit(1.45, 0.165, 0.0155, 0.97, np.eye(4), [], 0.0).std.tolist()
    [1.0, 1.0, 1.0, 1.0]
    """

    Rs: float
    Ls: float
    Lsigma: float
    Rr_referred: float
    cov: NDArray[np.float64]
    samples: list[ImpedanceSample]
    chi2: float

    @property
    def std(self) -> NDArray[np.float64]:
        """Standard deviations of ``(Rs, Ls, Lsigma, Rr_referred)``."""
        return np.sqrt(np.clip(np.diag(self.cov), 0.0, None))


def _whitener(cov: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.linalg.inv(np.linalg.cholesky(cov))


def fit_impedance(samples: list[ImpedanceSample], Rs: float, Rs_std: float = 0.0) -> ImpedanceFit:
    """Fit ``(Rs, Ls, Lσ, R'r)`` of the inverse-Γ circuit to measured impedances.

    ``Rs`` enters as a measurement of its own (the DC test's value and standard deviation, a
    row ``(Rs - Rs_dc) / σ``), so the covariance holds the four together; with ``Rs_std = 0``
    it is held at ``Rs``.

    Parameters
    ----------
    samples : list of ImpedanceSample
        At least one at standstill and one at small slip (two equations each).
    Rs : float
        Stator resistance, ohm (from the DC test).
    Rs_std : float, optional
        Its standard deviation, ohm.

    Returns
    -------
    ImpedanceFit

    Raises
    ------
    CommissioningError
        If the samples do not include both a standstill and a no-load impedance.

    Examples
    --------
    >>> w = np.array([78.5, 157.1, 314.2]); s = np.array([1.0, 1.0, 1e-4])
    >>> z = impedance_model(w, s, 1.45, 0.165, 0.0155, 0.97)
    >>> kinds = ["standstill_ac", "standstill_ac", "no_load"]
    >>> data = [ImpedanceSample(k, wi, si, zi, np.eye(2) * 1e-8, 1.0)
    ...         for k, wi, si, zi in zip(kinds, w, s, z)]
    >>> fit = fit_impedance(data, 1.45)
    >>> round(fit.Ls, 9), round(fit.Lsigma, 9), round(fit.Rr_referred, 9)
    (0.165, 0.0155, 0.97)
    """
    kinds = {smp.test for smp in samples}
    for need in ("standstill_ac", "no_load"):
        if need not in kinds:
            raise CommissioningError(
                f"the impedance fit needs the {need!r} test (its 'ia1_A' and the voltages): "
                "Lsigma and R'r come from the standstill test, Ls from the no-load one.",
                test=need,
                signal="ia1_A",
            )
    w = np.array([smp.omega for smp in samples])
    s = np.array([smp.slip for smp in samples])
    z = np.array([smp.Z for smp in samples])
    white = [_whitener(smp.cov) for smp in samples]
    joint = Rs_std > 0.0

    def residual(log_p: NDArray[np.float64]) -> NDArray[np.float64]:
        p = np.exp(log_p)
        rs, (ls, lsig, rr) = (p[0], p[1:]) if joint else (Rs, p)
        d = impedance_model(w, s, rs, ls, lsig, rr) - z
        rows = [wk @ np.array([dk.real, dk.imag]) for wk, dk in zip(white, d, strict=True)]
        if joint:
            rows.append(np.array([(rs - Rs) / Rs_std]))
        return np.concatenate(rows)

    # a start from the data: Ls from the no-load reactance, Lσ and R'r from standstill
    nl = int(np.argmin(np.abs(s)))
    ss = int(np.argmax(w * (s == 1.0)))
    ls0 = z[nl].imag / w[nl]
    lsig0 = min(z[ss].imag / w[ss], 0.5 * ls0)
    rr0 = max(z[ss].real - Rs, 1e-3 * Rs)
    start = [ls0, max(lsig0, 1e-3 * ls0), rr0]
    p0 = np.log([Rs, *start] if joint else start)
    sol = least_squares(residual, p0, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15)
    p = np.exp(sol.x)
    J = sol.jac / p[None, :]  # with respect to the parameters, not their logs
    _, r = np.linalg.qr(J)
    r_inv = np.linalg.inv(r)
    cov = r_inv @ r_inv.T
    if not joint:
        cov = np.pad(cov, ((1, 0), (1, 0)))
        p = np.r_[Rs, p]
    return ImpedanceFit(
        Rs=float(p[0]),
        Ls=float(p[1]),
        Lsigma=float(p[2]),
        Rr_referred=float(p[3]),
        cov=cov,
        samples=list(samples),
        chi2=float(2.0 * sol.cost),
    )
