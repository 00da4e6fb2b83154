"""Calibration recovers known errors: exactly without noise, with calibrated std with noise."""

from __future__ import annotations

import numpy as np
import pytest

from rplik.calibration import (
    CalibrationModel,
    Frames,
    Measurements,
    calibrate,
    identifiable_parameters,
    planar_configurations,
    random_configurations,
    random_errors,
    simulate_measurements,
)
from rplik.exceptions import DataFormatError, ParameterError
from tests.calibration.conftest import structural

NOISE = {"position": 1e-4, "orientation": 1e-4}  # 0.1 mm, 0.1 mrad


def _frames(model: CalibrationModel) -> Frames:
    pl = model.placements(np.zeros(len(model.names)))
    planes = np.column_stack([model.plane_normals, model.nominal[model.plane_parameters[:, 2]]])
    return Frames(pl["base"], pl["tool"], pl["markers"], planes)


def _recovery(robot, model, measure, method="lm", n=30, seed=0):  # type: ignore[no-untyped-def]
    ident = structural(model, robot, measure)
    truth = random_errors(model, ident.kept, length=2e-3, angle=2e-3, seed=seed)
    q = random_configurations(robot, n, seed=seed + 1)
    meas = simulate_measurements(model, truth, q, measure)
    res = calibrate(robot, meas, method=method, frames=_frames(model), identifiability=ident)
    k = [model.index(name) for name in ident.kept]
    return res, truth, k


@pytest.mark.parametrize(
    ("name", "measure", "markers"),
    [
        ("ur10", "pose", None),
        ("panda", "pose", None),
        ("rpp", "position", None),
        ("ur10", "position", np.array([[0.05, 0.0, 0.03], [0.0, 0.06, 0.02], [0.04, 0.05, 0.1]])),
        ("tiago", "position", np.array([[0.05, 0.0, 0.1], [0.0, 0.06, 0.12], [0.04, 0.05, 0.15]])),
    ],
)
def test_noise_free_errors_are_recovered(request, name, measure, markers) -> None:  # type: ignore[no-untyped-def]
    """Known errors in every identifiable parameter come back to 1e-9 (m, rad)."""
    robot = request.getfixturevalue(name)
    model = CalibrationModel(robot, markers=markers)
    res, truth, k = _recovery(robot, model, measure)
    np.testing.assert_allclose(res.delta[k], truth[k], rtol=0, atol=1e-9)
    assert res.settings["cost"] < 1e-16


@pytest.mark.parametrize("method", ["ls", "rls", "rls-sqrt", "rlspso"])
def test_the_linearised_estimators_reach_the_same_solution(ur10, method) -> None:  # type: ignore[no-untyped-def]
    model = CalibrationModel(ur10)
    res, truth, k = _recovery(ur10, model, "pose", method=method, n=20)
    np.testing.assert_allclose(res.delta[k], truth[k], rtol=0, atol=1e-9)
    assert res.settings["method"] == method
    if method == "rlspso":
        assert len(res.settings["P0_diag"]) == len(k)


def test_planar_constraints_recover_the_robot_and_the_planes(ur10) -> None:  # type: ignore[no-untyped-def]
    planes = np.array([[0.0, 0.0, 1.0, 0.2], [1.0, 0.0, 0.0, 0.2], [0.0, 1.0, 0.0, 0.2]])
    model = CalibrationModel(ur10, markers=np.array([[0.05, 0.02, 0.1]]), planes=planes)
    which = np.arange(60) % 3
    q0 = random_configurations(ur10, 60, seed=1)
    ident = identifiable_parameters(model, Measurements(q0, ur10.joint_names, planes=which))
    assert {"plane1.d", "marker1.x"} <= set(ident.kept)
    truth = random_errors(model, ident.kept, seed=3)
    true_planes = np.array(
        [[*model.plane(truth, i)[0], model.plane(truth, i)[1]] for i in range(3)]
    )
    q = planar_configurations(model, truth, q0, true_planes, which)
    meas = Measurements(q, ur10.joint_names, planes=which)
    res = calibrate(ur10, meas, frames=_frames(model), identifiability=ident)
    k = [model.index(n) for n in ident.kept]
    np.testing.assert_allclose(res.delta[k], truth[k], rtol=0, atol=1e-9)


def test_registration_finds_the_frames_and_the_kinematics_whatever_the_gauge(ur10) -> None:  # type: ignore[no-untyped-def]
    """From far-off frames (a camera 90 degrees turned, the base 0.9 m up), the default start
    (closed-form registration) reaches the true forward kinematics; the frames' gauge moves
    the confounded parameters, not the kinematics."""
    model = CalibrationModel(ur10)
    ident = structural(model, ur10, "pose")
    truth = random_errors(model, ident.kept, seed=4)
    truth[model.index("base.z")] += 0.9
    truth[model.index("base.rx")] += 0.3
    truth[model.index("tool.rx")] += np.pi / 2
    truth[model.index("tool.z")] += 0.1
    q = random_configurations(ur10, 25, seed=5)
    res = calibrate(ur10, simulate_measurements(model, truth, q, "pose"))
    qt = random_configurations(ur10, 50, seed=6)
    np.testing.assert_allclose(
        res.model.tool_pose(res.delta, qt), model.tool_pose(truth, qt), rtol=0, atol=1e-9
    )


def test_weights_per_type_and_standard_deviations(ur10) -> None:  # type: ignore[no-untyped-def]
    model = CalibrationModel(ur10)
    ident = structural(model, ur10, "pose")
    truth = random_errors(model, ident.kept, seed=7)
    q = random_configurations(ur10, 40, seed=8)
    meas = simulate_measurements(model, truth, q, "pose", noise=NOISE, seed=9)
    kw = {"frames": _frames(model), "identifiability": ident}
    a = calibrate(ur10, meas, sigma=NOISE, **kw)
    b = calibrate(ur10, meas, sigma={"position": 2e-4, "orientation": 2e-4}, **kw)
    c = calibrate(ur10, meas, sigma={"position": 1e-4, "orientation": 1e-2}, **kw)
    np.testing.assert_allclose(a.delta, b.delta, rtol=0, atol=1e-9)  # only ratios weigh
    assert np.abs(a.delta - c.delta).max() > 1e-6
    known = calibrate(ur10, meas, sigma=NOISE, scale_covariance=False, **kw)
    np.testing.assert_allclose(a.std, known.std * np.sqrt(a.variance_factor), rtol=1e-12)
    assert 0.7 < a.variance_factor < 1.3  # the residuals' variance matches the noise
    rows = a.table()
    assert {r["status"] for r in rows} >= {"estimated", "fixed (not asked for)"}


@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "measure"), [("ur10", "pose"), ("panda", "pose"), ("rpp", "position")]
)
def test_two_sigma_intervals_cover_the_truth(request, name, measure) -> None:  # type: ignore[no-untyped-def]
    """Over 30 seeds of noise, about 95 % of |estimate - truth| fall within 2 std."""
    robot = request.getfixturevalue(name)
    model = CalibrationModel(robot)
    ident = structural(model, robot, measure)
    truth = random_errors(model, ident.kept, seed=10)
    q = random_configurations(robot, 30, seed=11)
    k = [model.index(n) for n in ident.kept]
    inside = []
    for seed in range(30):
        meas = simulate_measurements(model, truth, q, measure, noise=NOISE, seed=100 + seed)
        res = calibrate(
            robot,
            meas,
            sigma=NOISE,
            scale_covariance=False,
            frames=_frames(model),
            identifiability=ident,
        )
        inside.append(np.abs(res.delta[k] - truth[k]) <= 2 * res.std[k])
    coverage = float(np.mean(inside))
    print(f"\n{name}: +-2 sigma coverage over 30 seeds x {len(k)} parameters: {coverage:.3f}")
    assert 0.90 <= coverage <= 0.98


def test_the_robust_loss_flags_a_bad_pose(ur10) -> None:  # type: ignore[no-untyped-def]
    model = CalibrationModel(ur10)
    ident = structural(model, ur10, "pose")
    truth = random_errors(model, ident.kept, seed=12)
    q = random_configurations(ur10, 30, seed=13)
    meas = simulate_measurements(model, truth, q, "pose", noise=NOISE, seed=14)
    pos = meas.positions.copy()
    pos[17, 0] += [0.004, -0.003, 0.002]  # a 5 mm glitch of one pose
    bad = Measurements(q, ur10.joint_names, positions=pos, rotations=meas.rotations, source="m.csv")
    kw = {"sigma": NOISE, "frames": _frames(model), "identifiability": ident}
    plain = calibrate(ur10, bad, **kw)
    robust = calibrate(ur10, bad, loss="cauchy", **kw)
    assert plain.outliers == () and robust.outliers == (18,)  # rows count from 1
    k = [model.index(n) for n in ident.kept]
    err_plain = np.abs(plain.delta[k] - truth[k]).max()
    err_robust = np.abs(robust.delta[k] - truth[k]).max()
    assert err_robust < 0.2 * err_plain


def test_bad_requests_are_refused(ur10, tiago) -> None:  # type: ignore[no-untyped-def]
    model = CalibrationModel(ur10)
    q = random_configurations(ur10, 20, seed=1)
    meas = simulate_measurements(model, np.zeros(len(model.names)), q, "pose", source="m.csv")
    with pytest.raises(DataFormatError, match=r"m\.csv: the joint columns .* do not match"):
        calibrate(tiago, meas)
    with pytest.raises(ParameterError, match="'method' parameter of calibrate"):
        calibrate(ur10, meas, method="newton")
    with pytest.raises(ParameterError, match="'sigma' parameter of calibrate takes the keys"):
        calibrate(ur10, meas, sigma={"angle": 1e-3})
