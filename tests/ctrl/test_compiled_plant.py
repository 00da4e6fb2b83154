"""The compiled plant of the sampled loop against the numpy engine of the same laws.

Each law is written once (``rplik.manipulator.dynamics``, ``rplik.ctrl.plant_laws``,
``rplik.drives``); :mod:`rplik.ctrl._sampled` runs its :func:`rplik._jit.law_kernel` twin on
scalars. The twins may differ from numpy in the last bits (numba's ``exp``/``tanh``, the
structured 3×3 solve instead of LAPACK's), so they are compared at a relative tolerance of a
few ulps; the numpy callers themselves must stay bit-identical to the matrix form they replaced
(``C @ qd + G + F``, from :func:`rplik.manipulator.dynamics.coriolis`).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rplik._jit import law_kernel
from rplik.ctrl import _sampled
from rplik.ctrl.integrate import ReducedLoop, SampledPid, integrate_sampled
from rplik.ctrl.pid import design_gains
from rplik.ctrl.plant import PlantModel, default_drives
from rplik.ctrl.plant_laws import coulomb_smoothing, drive_terms
from rplik.drives.reduced import torque_lag_held
from rplik.drives.transmission import smooth_efficiency
from rplik.manipulator import CylindricalManipulator, dynamics
from rplik.trajectory import helix

ULPS = 1e-13
_f = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)
_pos = st.floats(1e-3, 1e3, allow_nan=False, allow_infinity=False)


# the twins, made once (a dispatcher compiles, or loads its cache, on its first call)
TWIN = {
    law: law_kernel(law)
    for law in (
        dynamics.inertia_entries, dynamics.bias_entries, smooth_efficiency, drive_terms,
        coulomb_smoothing, torque_lag_held,
    )
}  # fmt: skip


def _close(fast, slow) -> None:  # type: ignore[no-untyped-def]
    fast, slow = np.atleast_1d(np.asarray(fast, float)), np.atleast_1d(np.asarray(slow, float))
    np.testing.assert_allclose(fast, slow, rtol=ULPS, atol=1e-300)


@settings(max_examples=200, deadline=None)
@given(r=_f, zzr=_pos, mx3r=_f, mz3=_f, m2=_pos, m3=_pos)
def test_inertia_twin(r, zzr, mx3r, mz3, m2, m3) -> None:  # type: ignore[no-untyped-def]
    args = (r, zzr, mx3r, mz3, m2, m3)
    fast_all = TWIN[dynamics.inertia_entries](*args)
    for fast, slow in zip(fast_all, dynamics.inertia_entries(*args), strict=True):
        _close(fast, slow)


@settings(max_examples=200, deadline=None)
@given(r=_f, qd=st.tuples(_f, _f, _f), mz3=_f, m2=_pos, m3=_pos, g=_pos, fr=st.tuples(*[_pos] * 6))
def test_bias_twin(r, qd, mz3, m2, m3, g, fr) -> None:  # type: ignore[no-untyped-def]
    args = (r, *qd, mz3, m2, m3, g, *fr)
    fast = TWIN[dynamics.bias_entries](*args)
    slow = dynamics.bias_entries(*args)
    # a sum of terms of either sign: compare to the size of the terms, not of the sum
    scale = max(abs(x) for x in args) ** 3
    np.testing.assert_allclose(fast, slow, rtol=ULPS, atol=ULPS * scale)


@settings(max_examples=200, deadline=None)
@given(p=st.floats(-1e5, 1e5), eta=st.floats(0.05, 1.0), p0=_pos)
def test_efficiency_twin(p, eta, p0) -> None:  # type: ignore[no-untyped-def]
    args = (p, math.log(eta), p0)
    _close(TWIN[smooth_efficiency](*args), smooth_efficiency(np.float64(p), *args[1:]))


@settings(max_examples=200, deadline=None)
@given(eta=st.floats(0.05, 20.0), te=_f, qd=_f, r=_pos, jm=_pos, bm=_pos, bt=_pos)
def test_drive_twin(eta, te, qd, r, jm, bm, bt) -> None:  # type: ignore[no-untyped-def]
    args = (eta, te, qd, r, jm, bm, bt)
    fast, slow = TWIN[drive_terms](*args), drive_terms(*args)
    _close(fast[0], slow[0])
    scale = eta * r * abs(te) + (eta * r**2 * bm + bt) * abs(qd)
    np.testing.assert_allclose(fast[1], slow[1], rtol=ULPS, atol=ULPS * scale)


@settings(max_examples=200, deadline=None)
@given(
    qd=st.floats(-10.0, 10.0), fc=st.floats(0.0, 1e3), t0=_f, u=_f, wc=_pos, t=st.floats(0.0, 1.0)
)
def test_coulomb_and_lag_twins(qd, fc, t0, u, wc, t) -> None:  # type: ignore[no-untyped-def]
    np.testing.assert_allclose(
        TWIN[coulomb_smoothing](qd, fc), coulomb_smoothing(np.float64(qd), fc),
        rtol=ULPS, atol=ULPS * fc,
    )  # fmt: skip
    np.testing.assert_allclose(
        TWIN[torque_lag_held](t0, u, wc, t), torque_lag_held(np.float64(t0), u, wc, t),
        rtol=ULPS, atol=ULPS * (abs(t0) + abs(u)),
    )  # fmt: skip


ARMS = [
    CylindricalManipulator(),
    CylindricalManipulator(
        geometry="table2", viscous_friction=[1.5, 2.0, 3.3], coulomb_friction=[0.7, 5.0, 2.0]
    ),
]


@pytest.mark.parametrize("arm", ARMS, ids=["paper", "table2+friction"])
def test_numpy_bias_is_bit_identical_to_the_matrix_form(arm) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(7)
    for scale in (1e-6, 1.0, 1e3):
        q, qd = rng.normal(size=(20000, 3)) * scale, rng.normal(size=(20000, 3)) * scale
        qd[::7, 0], qd[::11, 2] = 0.0, -0.0
        pi = arm.dynamic_parameters
        c = dynamics.coriolis(q, qd, pi, arm._geo)
        want = (
            np.einsum("nij,nj->ni", c, qd)
            + dynamics.gravity(q, pi, arm.g)
            + dynamics.friction(qd, pi)
        )
        got = arm.bias_torques(q, qd)
        np.testing.assert_array_equal(got, want)
        np.testing.assert_array_equal(np.signbit(got), np.signbit(want))


@pytest.mark.parametrize("arm", ARMS, ids=["paper", "table2+friction"])
def test_compiled_accelerations_equal_the_plant_model(arm) -> None:  # type: ignore[no-untyped-def]
    model = PlantModel(arm, default_drives())
    rng = np.random.default_rng(3)
    q = rng.uniform([-3, 0, 0], [3, 0.79, 0.9], size=(500, 3))
    qd = rng.normal(size=(500, 3)) * [1.0, 0.5, 0.5]
    qd[::5] *= 1e-4  # inside the Coulomb smoothing and the efficiency switch
    te = rng.normal(size=(500, 3)) * 10.0
    want = model.accelerations(q, qd, te)
    got = np.array(
        [_sampled.plant_accelerations(model.packed, q[i, 2], *qd[i], *te[i]) for i in range(500)]
    )
    np.testing.assert_allclose(got, want, rtol=ULPS)  # measured: 6.5e-15


@settings(max_examples=100, deadline=None)
@given(
    geometry=st.sampled_from(["paper", "table2"]),
    fv=st.tuples(*[st.floats(0.0, 50.0)] * 3),
    fc=st.tuples(*[st.floats(0.0, 50.0)] * 3),
    q3=st.floats(0.0, 0.9),
    qd=st.tuples(*[st.floats(-5.0, 5.0)] * 3),
    te=st.tuples(*[st.floats(-50.0, 50.0)] * 3),
)
def test_compiled_accelerations_property(geometry, fv, fc, q3, qd, te) -> None:  # type: ignore[no-untyped-def]
    arm = CylindricalManipulator(geometry=geometry, viscous_friction=fv, coulomb_friction=fc)
    model = PlantModel(arm, default_drives())
    q = np.array([0.3, 0.4, q3])
    want = model.accelerations(q, np.array(qd), np.array(te))
    got = _sampled.plant_accelerations(model.packed, q3, *qd, *te)
    # the right-hand side is a difference of forces: compare to the size of its terms
    terms = model.accelerations(q, np.zeros(3), np.abs(te) + 1.0) + np.abs(want)
    np.testing.assert_allclose(got, want, rtol=ULPS, atol=ULPS * float(np.abs(terms).max()))


def _python_sampled(loop, controller, t, x0, rate_hz, rk_step):  # type: ignore[no-untyped-def]
    """integrate_sampled as it was before the compiled plant: a numpy RK4 per hold."""
    q, qd, te = x0[0:3].copy(), x0[3:6].copy(), x0[6:9].copy()
    period = 1.0 / rate_hz
    snap = 1e-9 * period
    n_ctrl = int(np.floor((t[-1] - t[0]) / period * (1.0 + 1e-12))) + 1
    t_ctrl = t[0] + period * np.arange(n_ctrl)
    out, held, i_log = np.empty((t.size, 9)), np.empty((t.size, 3)), 0

    def advance(q, qd, te, u, span):  # type: ignore[no-untyped-def]
        if span <= 0.0:
            return q, qd, te
        steps = max(1, math.ceil(span / (rk_step / loop.wc)))
        h = span / steps

        def rhs(qq, vv, s):  # type: ignore[no-untyped-def]
            return vv, loop.plant.accelerations(qq, vv, torque_lag_held(te, u, loop.wc, s))

        for step in range(steps):
            a = step * h
            k1q, k1v = rhs(q, qd, a)
            k2q, k2v = rhs(q + 0.5 * h * k1q, qd + 0.5 * h * k1v, a + 0.5 * h)
            k3q, k3v = rhs(q + 0.5 * h * k2q, qd + 0.5 * h * k2v, a + 0.5 * h)
            k4q, k4v = rhs(q + h * k3q, qd + h * k3v, a + h)
            q = q + h / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q)
            qd = qd + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
        return q, qd, torque_lag_held(te, u, loop.wc, span)

    for k in range(n_ctrl):
        u = controller(k, t_ctrl[k], q, qd)
        last = k + 1 == n_ctrl
        t_end = t[-1] if last else t_ctrl[k + 1]
        t_now = t_ctrl[k]
        while i_log < t.size and (last or t[i_log] < t_end - snap):
            q, qd, te = advance(q, qd, te, u, t[i_log] - t_now)
            t_now = max(t_now, t[i_log])
            out[i_log], held[i_log], i_log = np.concatenate([q, qd, te]), u, i_log + 1
        q, qd, te = advance(q, qd, te, u, t_end - t_now)
    return out, held


@pytest.mark.parametrize(("rate", "rk_step"), [(500.0, 0.5), (1000.0, 2.0), (300.0, 1.0)])
def test_sampled_loop_equals_the_numpy_integrator_and_swaps_plants(rate, rk_step) -> None:  # type: ignore[no-untyped-def]
    """Log at 1 kHz, controller at 500, 1000 and 300 Hz (log times off the controller grid),
    and the plant swapped for a heavier, rubbing arm at 0.1 s, as the scenarios do."""
    tr = helix(duration=0.25, rate_hz=1000.0, ramp=0.05)
    arm, drives = ARMS[0], default_drives()
    heavy = PlantModel(ARMS[1], drives)
    gains = design_gains(arm, drives, bandwidth=2.0 * np.pi * 2.0, integral=True)
    runs = []
    for engine in (integrate_sampled, _python_sampled):
        loop = ReducedLoop(PlantModel(arm, drives), gains, 1800.0, tr.t, tr.q, tr.qd, 0 * tr.q)
        pid = SampledPid(loop, rate)

        def controller(k, t_k, q, qd, loop=loop, pid=pid):  # type: ignore[no-untyped-def]
            if t_k >= 0.1:
                loop.plant = heavy
            return pid(k, t_k, q, qd)

        x0 = np.concatenate([tr.q[0], tr.qd[0], np.zeros(3)])
        runs.append(engine(loop, controller, tr.t, x0, rate, rk_step))
    (x, held), (x_ref, held_ref) = runs
    for j in range(9):  # q, qd, T_e: each to its own scale
        scale = np.abs(x_ref[:, j]).max()
        np.testing.assert_allclose(x[:, j], x_ref[:, j], rtol=1e-10, atol=1e-12 * scale)
    np.testing.assert_allclose(held, held_ref, rtol=1e-9, atol=1e-12 * np.abs(held_ref).max())


def test_post_processing_segments_cover_the_run_in_order() -> None:
    from rplik.simulate import make_scenario
    from rplik.simulate.adaptive import _ScenarioPlants

    t = np.linspace(0.0, 4.0, 4001)
    for kind in ("payload", "friction"):
        plants = _ScenarioPlants(make_scenario(kind, duration=4.0), ARMS[0], default_drives())
        segs = plants.segments(t)
        assert len(segs) > 1
        assert segs[0][1].start == 0 and segs[-1][1].stop == t.size
        for (_, a), (_, b) in itertools.pairwise(segs):
            assert a.stop == b.start
        for plant, rows in segs:
            assert all(plants.plant_at(tk) is plant for tk in t[rows])


def test_a_controller_returning_the_wrong_shape_is_named() -> None:
    from rplik.exceptions import ShapeError

    tr = helix(duration=0.25, rate_hz=1000.0, ramp=0.05)
    loop = ReducedLoop(
        PlantModel(ARMS[0], default_drives()), design_gains(ARMS[0], default_drives()),
        1800.0, tr.t, tr.q, tr.qd, 0 * tr.q,
    )  # fmt: skip
    x0 = np.concatenate([tr.q[0], tr.qd[0], np.zeros(3)])
    with pytest.raises(
        ShapeError, match=r"must return 3 motor torques. Got shape \(2,\) at sample 0"
    ):
        integrate_sampled(loop, lambda k, t, q, qd: np.zeros(2), tr.t, x0, 1000.0)
