"""Each law of the loop is written once; its python-control realisations agree with it, and
the python-control blocks honour ``params`` (issue 19)."""

from __future__ import annotations

import control
import numpy as np
import pytest

from rplik.ctrl import (
    PidGains,
    PlantModel,
    arm_plant,
    closed_loop,
    default_drives,
    design_gains,
    joint_accelerations,
    pid_controller,
)
from rplik.ctrl.loop import initial_state
from rplik.drives import FocTuning, reduced_torque_drive
from rplik.drives.reduced import torque_lag_held, torque_lag_rate
from rplik.drives.transmission import Transmission, effective_efficiency
from rplik.exceptions import ParameterError
from rplik.manipulator import CylindricalManipulator
from rplik.trajectory import demo_helix

ARM = CylindricalManipulator()
DRIVES = default_drives()
HEAVY = ARM.replace(
    links=(
        ARM.links[0],
        ARM.links[1],
        ARM.links[2].__class__(
            ARM.links[2].mass * 1.3, ARM.links[2].com, ARM.links[2].inertia, ARM.links[2].name
        ),
    )
)


def _run(sys, t, q, qd, qdd, params=None):  # type: ignore[no-untyped-def]
    t_hold = np.array([0.0, 0.0, 0.0])
    x0 = initial_state(sys, DRIVES, FocTuning(), "reduced", q[0], qd[0], t_hold)
    res = control.input_output_response(
        sys,
        t,
        np.hstack([q, qd, qdd]).T,
        x0,
        params=params,
        solve_ivp_kwargs={"rtol": 1e-6, "atol": 1e-9},
    )
    return res.outputs


@pytest.fixture(scope="module")
def reference():  # type: ignore[no-untyped-def]
    return demo_helix(0.02, 200.0, turns=0.01, rise=0.01)


def test_params_change_the_plant_like_rebuilding_it(reference) -> None:  # type: ignore[no-untyped-def]
    gains = design_gains(ARM, DRIVES)
    sys = closed_loop(ARM, DRIVES, gains)
    rebuilt = closed_loop(HEAVY, DRIVES, gains, ff_arm=ARM)  # heavier arm, same feedforward
    default = _run(sys, *reference)
    via_params = _run(sys, *reference, params={"arm": HEAVY})
    np.testing.assert_allclose(via_params, _run(rebuilt, *reference), rtol=1e-12, atol=1e-12)
    assert not np.allclose(via_params[0:6], default[0:6], rtol=1e-9, atol=1e-12)
    np.testing.assert_array_equal(_run(sys, *reference), default)  # params do not stick


def test_params_change_the_feedforward_like_rebuilding_it(reference) -> None:  # type: ignore[no-untyped-def]
    gains = design_gains(ARM, DRIVES)
    sys = closed_loop(ARM, DRIVES, gains)
    rebuilt = closed_loop(ARM, DRIVES, gains, ff_arm=HEAVY)
    via_params = _run(sys, *reference, params={"ff_arm": HEAVY})
    np.testing.assert_allclose(via_params, _run(rebuilt, *reference), rtol=1e-12, atol=1e-12)
    assert not np.allclose(via_params, _run(sys, *reference), rtol=1e-9, atol=1e-12)


def test_plant_refuses_params_of_the_wrong_type() -> None:
    plant = arm_plant(ARM, DRIVES)
    with pytest.raises(ParameterError, match="'arm'"):
        plant.dynamics(0.0, np.zeros(6), np.zeros(3), params={"arm": "heavy"})


def test_vector_signals_connect_in_one_line() -> None:
    sys = closed_loop(ARM, DRIVES, design_gains(ARM, DRIVES), feedforward=False)
    assert sys.input_labels == [f"{s}[{i}]" for s in ("q_ref", "qd_ref") for i in range(3)]
    assert sys.output_labels[:3] == ["q[0]", "q[1]", "q[2]"]
    assert arm_plant(ARM, DRIVES).state_labels[:3] == ["q[0]", "q[1]", "q[2]"]


def test_pid_law_equals_its_state_space_realisation(rng) -> None:  # type: ignore[no-untyped-def]
    gains = PidGains(rng.uniform(1, 10, 3), rng.uniform(0.1, 1, 3), rng.uniform(1, 5, 3))
    ss = pid_controller(gains)
    e, ed, xi = rng.normal(size=(3, 3))
    q, qd = rng.normal(size=(2, 3))
    u = np.concatenate([q + e, qd + ed, q, qd])
    np.testing.assert_allclose(ss.output(0.0, xi, u), gains.command(e, ed, xi=xi), rtol=1e-13)
    np.testing.assert_allclose(ss.dynamics(0.0, xi, u), e, rtol=1e-13)


def test_drive_lag_equals_the_reduced_drive(rng) -> None:  # type: ignore[no-untyped-def]
    drv = reduced_torque_drive(DRIVES.motors[0])
    wc = FocTuning().current_bandwidth
    te0, u = rng.normal(size=2)
    assert float(drv.dynamics(0.0, [te0], [u])[0]) == pytest.approx(
        float(torque_lag_rate(np.array([u]), np.array([te0]), wc)[0]), rel=1e-14
    )
    t = np.linspace(0.0, 3.0 / wc, 31)
    step = control.forced_response(drv, t, np.full(t.size, u), X0=[te0]).outputs[0]
    held = [float(torque_lag_held(np.array([te0]), np.array([u]), wc, s)[0]) for s in t]
    np.testing.assert_allclose(step, held, rtol=1e-6, atol=1e-9)


def test_efficiency_law_is_shared_and_switches_with_the_power_flow() -> None:
    tr = Transmission("gear", gear_ratio=10.0, efficiency=0.8, power_scale_W=2.0)
    p = np.array([-1e3, -1.0, 0.0, 1.0, 1e3])
    np.testing.assert_array_equal(tr.effective_efficiency(p), effective_efficiency(p, 0.8, 2.0))
    assert tr.effective_efficiency(1e3) == pytest.approx(0.8, rel=1e-12)
    assert tr.effective_efficiency(-1e3) == pytest.approx(1 / 0.8, rel=1e-12)


def test_plant_model_single_state_equals_trajectory(rng) -> None:  # type: ignore[no-untyped-def]
    model = PlantModel(ARM.replace(coulomb_friction=[1.0, 5.0, 2.0]), DRIVES)
    q = rng.uniform([-1, 0.1, 0.1], [1, 0.7, 0.8], (5, 3))
    qd, te = rng.normal(size=(5, 3)), rng.normal(size=(5, 3)) * 5
    batch = model.accelerations(q, qd, te)
    for k in range(5):
        np.testing.assert_allclose(model.accelerations(q[k], qd[k], te[k]), batch[k], rtol=1e-13)
    qdd, tau = joint_accelerations(model.arm, DRIVES, q, qd, te)
    np.testing.assert_array_equal(qdd, batch)
    # tau is what the arm's own inverse dynamics needs for qdd (up to the smoothed Coulomb term)
    from rplik.ctrl.plant import bias_forces

    want = np.einsum("nij,nj->ni", model.arm.inertia(q), qdd) + bias_forces(model.arm, q, qd)
    np.testing.assert_allclose(tau, want, rtol=1e-10, atol=1e-10)
