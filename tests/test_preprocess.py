"""Preprocessing against closed forms: derivatives of known trajectories, resampling, decimation,
and the regressor rows (parameters recovered by least squares)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rplik.datasets import load_dataset
from rplik.exceptions import ParameterError
from rplik.preprocess import (
    butterworth_derivatives,
    central_difference,
    decimate,
    decimate_array,
    dynamic_regressors,
    joint_derivatives,
    kinematic_regressors,
    lowpass,
    resample,
    savgol_derivatives,
)

DT = 1e-3
T = np.arange(4001) * DT
W1, W2 = 2 * np.pi * 0.5, 2 * np.pi * 1.5
Q = 0.8 * np.sin(W1 * T) + 0.3 * np.sin(W2 * T)
QD = 0.8 * W1 * np.cos(W1 * T) + 0.3 * W2 * np.cos(W2 * T)
QDD = -0.8 * W1**2 * np.sin(W1 * T) - 0.3 * W2**2 * np.sin(W2 * T)
INNER = slice(300, -300)  # away from the filters' edge transients


def rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


def test_central_difference_exact_on_quadratics():
    t = np.arange(50) * 0.01
    x = 3 * t**2 - t + 2
    np.testing.assert_allclose(central_difference(x, 0.01), 6 * t - 1, atol=1e-10)


@pytest.mark.parametrize(
    "method", ["butterworth", "savgol"], ids=["butter+central", "savitzky-golay"]
)
def test_noise_free_derivatives_match_analytic(method):
    if method == "butterworth":
        q_f, qd, qdd = butterworth_derivatives(Q, DT, cutoff_hz=20.0)
    else:
        q_f, qd, qdd = savgol_derivatives(Q, DT, window=51, polyorder=4)
    assert np.max(np.abs(q_f - Q)[INNER]) < 1e-6
    assert np.max(np.abs(qd - QD)[INNER]) < 1e-4 * np.max(np.abs(QD))
    assert np.max(np.abs(qdd - QDD)[INNER]) < 1e-3 * np.max(np.abs(QDD))


@pytest.mark.parametrize(
    "method", ["butterworth", "savgol"], ids=["butter+central", "savitzky-golay"]
)
def test_noisy_derivatives_beat_raw_differences(method, rng):
    sigma = 1e-4  # rad, an encoder of ~ 2^16 counts per joint turn
    noisy = Q + sigma * rng.standard_normal(Q.shape)
    if method == "butterworth":
        _, qd, qdd = butterworth_derivatives(noisy, DT, cutoff_hz=10.0)
    else:
        _, qd, qdd = savgol_derivatives(noisy, DT, window=201, polyorder=4)
    raw_qd = central_difference(noisy, DT)
    raw_qdd = central_difference(raw_qd, DT)
    # Raw differences amplify noise ~ sigma / dt and sigma / dt^2; filtered ones stay close.
    assert rms((raw_qd - QD)[INNER]) > 0.05
    assert rms((qd - QD)[INNER]) < 0.005 * rms(QD)
    assert rms((qdd - QDD)[INNER]) < 0.01 * rms(QDD)
    assert rms((raw_qdd - QDD)[INNER]) > 10 * rms((qdd - QDD)[INNER])


def test_lowpass_is_zero_phase():
    t = np.arange(3000) * DT
    x = np.sin(2 * np.pi * 2 * t)
    y = lowpass(x, DT, 40.0)
    # No delay: the peaks stay where they are (a causal filter would shift them).
    inner = slice(500, -500)
    assert np.argmax(y[inner][:600]) == np.argmax(x[inner][:600])
    np.testing.assert_allclose(y[inner], x[inner], atol=1e-4)


@given(
    coeffs=st.lists(st.floats(-3.0, 3.0), min_size=4, max_size=4),
    cutoff=st.floats(2.0, 40.0),
)
@settings(max_examples=30, deadline=None)
def test_extrapolated_edges_pass_any_cubic_unchanged(coeffs, cutoff):
    """A zero-phase Butterworth passes polynomials of degree < 2 x order unchanged; with the
    ends continued by their cubic, so does the finite record, its ends and second derivative
    included (the odd reflection flips the curvature there)."""
    t = np.arange(2000) * DT
    x = np.polynomial.polynomial.polyval(t, coeffs)
    y = lowpass(np.column_stack([x, -x]), DT, cutoff, edges="extrapolate")
    # what is left is the filter's start-up transient, which scales with the continued signal
    padded = np.polynomial.polynomial.polyval(
        np.linspace(-6 / cutoff, t[-1] + 6 / cutoff, 99), coeffs
    )
    np.testing.assert_allclose(y[:, 0], x, rtol=0, atol=1e-6 * (1.0 + np.abs(padded).max()))
    np.testing.assert_array_equal(y[:, 1], -y[:, 0])
    curvature = np.gradient(np.gradient(y[:, 0], DT), DT)[2:-2]
    exact = 2.0 * coeffs[2] + 6.0 * coeffs[3] * t[2:-2]
    np.testing.assert_allclose(curvature, exact, atol=1e-2 * (1.0 + np.abs(exact).max()))


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: lowpass(Q, DT, 600.0), "below the Nyquist frequency 500"),
        (lambda: lowpass(Q[:10], DT, 10.0), "needs more than"),
        (lambda: lowpass(Q, DT, 10.0, edges="even"), "'edges' parameter"),
        (lambda: savgol_derivatives(Q, DT, window=20), "odd integer 'window'"),
        (lambda: central_difference(Q, -1.0), "'dt_s' parameter"),
        (lambda: lowpass(np.array([1.0, np.nan] * 50), DT, 10.0), "must be finite"),
        (lambda: decimate_array(Q, 0), "positive integer"),
    ],
)
def test_bad_arguments(call, match):
    with pytest.raises((ParameterError, ValueError), match=match):
        call()


def frame(t, **cols):
    return pd.DataFrame(cols, index=pd.Index(t, name="t_s"))


def test_joint_derivatives_on_the_shipped_sine_sweep():
    df = load_dataset("sine_sweep_example")
    out = joint_derivatives(df.drop(columns=["enc1_counts"]), method="butterworth", cutoff_hz=15.0)
    inner = slice(200, -200)
    assert list(out.columns[:3]) == ["q1_rad", "q2_m", "q3_m"]
    # q1 is quantised to 2 pi / (4096 * 50) rad; still within 0.5 % of the analytic velocity.
    err = (out["qd1_rad_s"] - df["qd1_rad_s"]).to_numpy()[inner]
    assert rms(err) < 5e-3 * rms(df["qd1_rad_s"])
    err = (out["qdd3_m_s2"] - df["qdd3_m_s2"]).to_numpy()[inner]
    assert np.max(np.abs(err)) < 1e-3 * np.max(np.abs(df["qdd3_m_s2"]))
    assert out.attrs["rplik"]["derivatives"]["cutoff_hz"] == 15.0


def test_joint_derivatives_need_uniform_sampling():
    t = np.cumsum(np.r_[0.0, np.full(99, 0.01)])
    t[50:] += 0.003
    with pytest.raises(ParameterError, match="Resample first"):
        joint_derivatives(frame(t, q1_rad=np.sin(t)), method="savgol", window=11)


def test_resample_irregular_log(rng):
    t = np.cumsum(rng.uniform(0.0077, 0.0123, 800))  # TIAGo-like jitter
    t -= t[0]
    df = frame(t, q1_rad=np.sin(2 * t), q2_m=0.1 * t**2)
    out = resample(df, 0.01)
    grid = out.index.to_numpy()
    np.testing.assert_allclose(np.diff(grid), 0.01, rtol=1e-9)
    assert grid[0] == t[0] and grid[-1] <= t[-1]
    np.testing.assert_allclose(out["q1_rad"], np.sin(2 * grid), atol=1e-6)
    np.testing.assert_allclose(out["q2_m"], 0.1 * grid**2, atol=1e-12)  # cubic is exact
    lin = resample(df, 0.01, method="linear")
    # Linear interpolation error bound h^2 / 8 * max|f''| with the longest step h.
    bound = np.diff(t).max() ** 2 / 8 * 4.0
    assert np.max(np.abs(lin["q1_rad"] - np.sin(2 * grid))) <= bound


def test_resample_leaves_counts_out_and_says_so():
    t = np.arange(10) * 0.1
    df = frame(t, enc1_counts=np.arange(10), q1_rad=t)
    out = resample(df, 0.05, method="linear")
    assert list(out.columns) == ["q1_rad"]
    assert out.attrs["rplik"]["resampled"]["dropped"] == ["enc1_counts"]


def test_decimate_keeps_slow_and_removes_fast_content():
    t = np.arange(5000) * DT
    slow, fast = np.sin(2 * np.pi * 1.0 * t), np.sin(2 * np.pi * 120.0 * t)
    out = decimate(frame(t, tau1_Nm=slow + fast), 10)  # new Nyquist 50 Hz
    np.testing.assert_array_equal(out.index, t[::10])
    inner = slice(20, -20)
    # scipy's Chebyshev I filter has 0.05 dB pass-band ripple, twice with zero phase: < 1.2 %.
    np.testing.assert_allclose(out["tau1_Nm"].to_numpy()[inner], slow[::10][inner], atol=0.015)
    fir = decimate(frame(t, tau1_Nm=slow + fast), 10, ftype="fir")
    np.testing.assert_allclose(fir["tau1_Nm"].to_numpy()[inner], slow[::10][inner], atol=0.015)


@settings(max_examples=25, deadline=None)
@given(
    theta=st.lists(st.floats(-10, 10), min_size=3, max_size=3),
    factor=st.integers(1, 8),
)
def test_parallel_decimation_commutes_with_linear_maps(theta, factor):
    rng = np.random.default_rng(7)
    y = rng.standard_normal((600, 3))
    lhs = decimate_array(y @ np.array(theta), factor)
    rhs = decimate_array(y, factor) @ np.array(theta)
    np.testing.assert_allclose(lhs, rhs, atol=1e-9 * (1 + np.abs(theta).max()))


# ------------------------------------------------------------------- estimator inputs
@pytest.fixture(scope="module")
def arm_and_log():
    from rplik.manipulator import CylindricalManipulator
    from rplik.trajectory import helix

    arm = CylindricalManipulator()
    traj = helix(arm, duration=8.0, ramp=1.0, rate_hz=500.0)
    tau = arm.inverse_dynamics(traj.q, traj.qd, traj.qdd)
    df = traj.to_frame()
    df = df.drop(columns=[c for c in df.columns if c.startswith("qd")])
    df = df.assign(tau1_Nm=tau[:, 0], f2_N=tau[:, 1], f3_N=tau[:, 2])
    return arm, traj, df


def test_kinematic_regressors_are_px_py_pz_1(arm_and_log):
    _, traj, df = arm_and_log
    phi, q = kinematic_regressors(df)
    np.testing.assert_array_equal(phi[:, :3], traj.p)
    np.testing.assert_array_equal(phi[:, 3], 1.0)
    np.testing.assert_array_equal(q, traj.q)
    phi2, _ = kinematic_regressors(df, regressor=lambda p: np.column_stack([p, p**2]))
    assert phi2.shape == (len(df), 6)
    # With the arm's own IK features every joint is exactly linear in the rows.
    arm = arm_and_log[0]
    phi3, q3 = kinematic_regressors(df, regressor="cylindrical", arm=arm)
    theta, *_ = np.linalg.lstsq(phi3, q3, rcond=None)
    np.testing.assert_allclose(phi3 @ theta, q3, atol=1e-9)
    with pytest.raises(ParameterError, match="needs the columns"):
        kinematic_regressors(df.drop(columns=["pz_m"]))


@pytest.mark.parametrize("decimation", [1, 5])
def test_dynamic_regressors_recover_the_base_parameters(arm_and_log, decimation):
    arm, _, df = arm_and_log
    rows = dynamic_regressors(df, arm, cutoff_hz=25.0, decimation=decimation, trim=40 // decimation)
    assert rows.Y.shape == (3 * len(rows.t), 11)
    beta, *_ = np.linalg.lstsq(rows.Y, rows.tau, rcond=None)
    true = arm.base_parameters
    # Noise-free log: filtering, differentiation and parallel decimation keep tau = Y beta,
    # so least squares returns the model's base parameters (zero friction included).
    nonzero = np.abs(true) > 0
    np.testing.assert_allclose(beta[nonzero], true[nonzero], rtol=1e-3)
    # Coulomb friction of the slowly reversing prismatic joints is weakly excited by a helix.
    np.testing.assert_allclose(beta[~nonzero], 0.0, atol=1e-4 * rms(rows.tau))
    assert rows.settings["decimation"] == decimation


def test_dynamic_regressors_need_efforts(arm_and_log):
    arm, _, df = arm_and_log
    with pytest.raises(ParameterError, match=r"effort columns \['f3_N'\]"):
        dynamic_regressors(df.drop(columns=["f3_N"]), arm, cutoff_hz=25.0)
