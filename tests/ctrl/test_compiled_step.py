"""The compiled per-sample steps of the adaptive controllers against the numpy laws they apply.

Each law (drive effort, motor-torque fixed point, base and Slotine-Li regressor entries,
quantisation, the derivative filter's step) is one plain function; the controllers call its
compiled twin (:func:`rplik._jit.law_kernel`) on floats. numba's ``exp`` and ``tanh`` differ
from numpy's in the last bit, so the twins are compared at a relative tolerance of 1e-13 over
wide inputs; the bookkeeping around them (``H x``, ``H P Hᵀ``, ``Y θ``, the Slotine-Li update)
against the numpy arithmetic the controllers used before they were compiled.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rplik.ctrl import _step, default_drives
from rplik.ctrl.adaptive import _slotine_li_step, slotine_li_regressor
from rplik.ctrl.estimator import ArmRegressor
from rplik.ctrl.feedforward import motor_torque_law, motor_torques
from rplik.ctrl.plant import PlantModel
from rplik.ctrl.sensing import DerivativeFilter, Sensing, _quantise, filter_step, quantise
from rplik.drives.drivetrain import drive_effort
from rplik.exceptions import ShapeError
from rplik.manipulator import CylindricalManipulator
from rplik.manipulator.dynamics import base_regressor
from rplik.manipulator.kinematics import get_geometry

ARM = CylindricalManipulator(viscous_friction=[1.0, 2.0, 3.0], coulomb_friction=[0.5, 0.0, 1.5])
GEO = get_geometry(ARM.geometry)
DRIVES = default_drives()
TABLE = DRIVES.law_table()
RTOL = 1e-13


def vec(scale: float):  # type: ignore[no-untyped-def]
    """Three floats of either sign over ``[-scale, scale]``, zero included."""
    return st.lists(st.floats(-scale, scale), min_size=3, max_size=3).map(np.array)


def close(got, want, rtol=RTOL):  # type: ignore[no-untyped-def]
    scale = np.max(np.abs(want)) if np.size(want) else 0.0
    np.testing.assert_allclose(got, want, rtol=rtol, atol=rtol * scale)


@settings(max_examples=200, deadline=None)
@given(
    t=st.floats(-50.0, 50.0),
    qd=st.floats(-20.0, 20.0),
    qdd=st.floats(-500.0, 500.0),
    j=st.integers(0, 2),
)
def test_drive_effort_and_motor_torque_twins_agree_with_the_numpy_laws(t, qd, qdd, j):
    args = tuple(TABLE[:, j])
    close(_step._drive_effort(t, qd, qdd, *args), drive_effort(t, qd, qdd, *args))
    tau = 300.0 * t
    close(_step._motor_torque(tau, qd, qdd, *args), motor_torque_law(tau, qd, qdd, *args))
    close(_step.motor_torque(tau, qd, qdd, TABLE, j), motor_torque_law(tau, qd, qdd, *args))


@settings(max_examples=100, deadline=None)
@given(q=vec(1.0), qd=vec(5.0), qdd=vec(50.0))
def test_the_compiled_base_regressor_is_the_vectorised_one(q, qd, qdd):
    reg = ArmRegressor(ARM)
    want = base_regressor(q[None], qd[None], qdd[None], GEO, ARM.g)[0]
    got = reg.matrix(q, qd, qdd)
    close(got, want)
    assert got is not reg.matrix(q, qd, qdd)  # a new array each call: estimators may keep it


@settings(max_examples=100, deadline=None)
@given(
    q=vec(1.0), qd=vec(5.0), qdd=vec(50.0), te=vec(10.0), sig=vec(3.0),
    seed=st.integers(0, 2**32 - 1),
)  # fmt: skip
def test_observe_is_the_estimators_numpy_input(q, qd, qdd, te, sig, seed):
    """Efforts, regressor, innovation and the detector's S as the loop computed them in numpy."""
    rng = np.random.default_rng(seed)
    x = rng.standard_normal(11) * 10.0
    a = rng.standard_normal((11, 11))
    P = a @ a.T
    sigma2 = sig * sig
    H, v = np.empty((3, 11)), np.empty((5, 3))
    _step.observe(q, qd, qdd, te, x, P, sigma2, TABLE, GEO.d3_offset, ARM.g, H, v)
    tau = PlantModel(ARM, DRIVES).joint_efforts(qd, qdd, te)
    Hn = ARM.base_regressor(q, qd, qdd)
    close(H, Hn)
    close(v[0], tau)
    close(v[1], tau - Hn @ x, rtol=1e-12)
    sd = np.sqrt(sigma2)
    close(v[2:], (np.eye(3) + Hn @ P @ Hn.T) * np.outer(sd, sd), rtol=1e-12)


@settings(max_examples=100, deadline=None)
@given(k=st.integers(0, 4), seed=st.integers(0, 2**32 - 1))
def test_feedforward_is_motor_torques_of_y_ref_theta(k, seed):
    rng = np.random.default_rng(seed)
    qs = [rng.standard_normal((5, 3)) * s for s in (1.0, 3.0, 30.0)]
    y_ref = base_regressor(*qs, GEO, ARM.g)
    theta = ARM.base_parameters * (1.0 + 0.3 * rng.standard_normal(11))
    out = np.empty(3)
    _step.feedforward(y_ref, k, theta, qs[1], qs[2], TABLE, out)
    close(out, motor_torques(DRIVES, y_ref[k] @ theta, qs[1][k], qs[2][k]), rtol=1e-12)


@settings(max_examples=100, deadline=None)
@given(qm=vec(1.0), ed_f=vec(0.5), adapt=st.booleans(), seed=st.integers(0, 2**32 - 1))
def test_slotine_li_step_is_the_numpy_law(qm, ed_f, adapt, seed):
    """The compiled step against SlotineLi's arithmetic as it was written with numpy."""
    rng = np.random.default_rng(seed)
    q_d, qd_d, qdd_d = (rng.standard_normal((3, 3)) * s for s in (1.0, 2.0, 20.0))
    lam, k_d = rng.uniform(5.0, 50.0, 3), rng.uniform(100.0, 1e4, 3)
    gamma, period = rng.uniform(0.0, 2.0, 11), 1e-3
    theta0 = ARM.base_parameters * (1.0 + 0.3 * rng.standard_normal(11))
    k = 1
    e, ed = qm - q_d[k], -ed_f
    vf = qd_d[k] + ed
    s = ed + lam * e
    v = qd_d[k] - lam * e
    a = qdd_d[k] - lam * ed
    Y = slotine_li_regressor(GEO, ARM.g, qm, vf, v, a)
    want_theta = theta0 - gamma * (Y.T @ s) * period if adapt else theta0
    want_u = motor_torques(DRIVES, Y @ theta0 - k_d * s, vf, a)
    theta, u = theta0.copy(), np.empty(3)
    _slotine_li_step(
        k, qm, ed_f, q_d, qd_d, qdd_d, lam, k_d, gamma, period, adapt, theta,
        GEO.d3_offset, ARM.g, TABLE, np.empty((3, 11)), u,
    )  # fmt: skip
    close(theta, want_theta, rtol=1e-12)
    close(u, want_u, rtol=1e-12)


def test_quantisation_rounds_half_to_even_in_both_engines():
    res = 2.0**-10  # exact halves are representable
    q = (np.arange(-6, 7) + 0.5) * res  # -5.5 ... 6.5 counts
    counts = quantise(q, 0.0, res) / res
    np.testing.assert_array_equal(counts, [-6, -4, -4, -2, -2, 0, 0, 2, 2, 4, 4, 6, 6])
    np.testing.assert_array_equal([_quantise(x, 0.0, res) for x in q], quantise(q, 0.0, res))
    np.testing.assert_array_equal(quantise(q, 0.0, res), np.round(q / res) * res)


@pytest.mark.parametrize("hold", ["linear", "zero"])
def test_the_compiled_filter_is_its_law_and_the_state_space_step(hold):
    """The filter's kernel against ``filter_step`` on arrays and ``A s + b0 u⁻ + b1 (u - u⁻)``."""
    rng = np.random.default_rng(3)
    f = DerivativeFilter(2 * np.pi * 25.0, 1000.0, n=3, hold=hold)
    f.reset(np.array([0.1, -0.2, 0.3]))
    c = f._coef
    state, last = f.state, np.array([0.1, -0.2, 0.3])
    for _ in range(500):
        u = last + 1e-3 * rng.standard_normal(3)
        got = np.array(f(u))
        law = np.array(filter_step(c, *state, last, u))
        matrix = c[:, :3] @ state + np.outer(c[:, 3], last) + np.outer(c[:, 4], u - last)
        for row in range(3):  # each with its own scale: the value, its two derivatives
            close(got[row], law[row])
            close(got[row], matrix[row], rtol=1e-12)
        state, last = law, u
    np.testing.assert_array_equal(f.state, got)


def test_sensing_reads_in_one_call_what_its_three_filters_give():
    rng = np.random.default_rng(5)
    res = np.array([1e-5, 2e-6, 2e-6])
    n = 300
    noise = 0.5 * res * rng.standard_normal((n, 3))
    q0 = np.array([0.0, 0.3, 0.4])
    sensing = Sensing(res, noise, 2 * np.pi * 20.0, 1000.0, q0)
    alone = [DerivativeFilter(2 * np.pi * 20.0, 1000.0), DerivativeFilter(2 * np.pi * 20.0, 1000.0, hold="zero"), DerivativeFilter(2 * np.pi * 150.0, 1000.0)]  # fmt: skip
    for f, v in zip(alone, (q0, np.zeros(3), np.zeros(3)), strict=True):
        f.reset(v)
    sensing.u_filter.reset(np.array([0.5, 2.8, -0.1]))  # reset acts on the state read() uses
    alone[1].reset(np.array([0.5, 2.8, -0.1]))
    for k in range(n):
        t = k / 1000.0
        q = q0 + np.array([0.3, 0.1, -0.05]) * np.sin(3.0 * t)
        u, q_d = rng.standard_normal(3), q + 1e-4
        got = sensing.read(k, q, u, q_d)
        qm = np.round((q + noise[k]) / res) * res
        qf, vf, af = alone[0](qm)
        want = (qm, qf, vf, af, alone[1](u)[0], alone[2](q_d - qm)[1])
        for g_, w_ in zip(got, want, strict=True):
            close(g_, w_)
        np.testing.assert_array_equal(got[0], qm)  # the counts are exact


def test_the_compiled_steps_refuse_what_they_cannot_index():
    """The kernels do not check bounds, so their callers do, with numpy's kinds of error."""
    f = DerivativeFilter(100.0, 1000.0, n=2)
    with pytest.raises(ShapeError, match=r"shape \(2,\)"):
        f(np.zeros(3))
    sensing = Sensing([1e-3] * 3, np.zeros((4, 3)), 100.0, 1000.0, np.zeros(3))
    z = np.zeros(3)
    with pytest.raises(IndexError, match="sample 4"):
        sensing.read(4, z, z, z)
    assert sensing.read(-1, z, z, z)[0].tolist() == [0.0, 0.0, 0.0]  # numpy's wrap-around
