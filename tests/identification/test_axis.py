"""Single-axis identification: closed-form simulated axes, and a real KUKA KR300 axis."""

from __future__ import annotations

import numpy as np
import pytest

from rplik.exceptions import ParameterError
from rplik.identification import AxisModel, FourierTrajectory, identify_axis


def _motion(n=2000, dt=0.005):  # type: ignore[no-untyped-def]
    traj = FourierTrajectory(0.2, [[0.4], [0.2], [-0.1]], [[0.1], [0.3], [0.05]], [0.2])
    return traj.evaluate(np.arange(n) * dt)


@pytest.mark.parametrize(
    ("kind", "gravity", "params"),
    [
        ("prismatic", False, [3.0, 12.0, 4.0, -0.7]),
        ("prismatic", True, [3.0, 12.0, 4.0, -0.7]),
        ("revolute", False, [0.8, 1.5, 0.6, 0.2]),
        ("revolute", True, [0.8, 1.5, 0.6, 0.2, 9.0, -2.5]),
    ],
)
@pytest.mark.parametrize("method", ["ls", "rls"])
def test_noise_free_axis_parameters_are_recovered(kind, gravity, params, method):  # type: ignore[no-untyped-def]
    q, qd, qdd = (a[:, 0] for a in _motion())
    params = np.array(params)
    # an independent closed form of the model
    tau = params[0] * (qdd + (9.81 if kind == "prismatic" and gravity else 0.0))
    tau += params[1] * qd + params[2] * np.sign(qd) + params[3]
    if kind == "revolute" and gravity:
        tau += params[4] * np.cos(q) + params[5] * np.sin(q)
    res = identify_axis(q, qd, qdd, tau, kind=kind, gravity=gravity, method=method)
    np.testing.assert_allclose(res.estimate, params, rtol=1e-6)
    assert res.model.names == res.names
    np.testing.assert_allclose(res.model.predict(q, qd, qdd)[:, 0], tau, rtol=1e-6, atol=1e-6)


def test_noisy_axis_estimates_lie_within_their_standard_deviations(rng):  # type: ignore[no-untyped-def]
    q, qd, qdd = (a[:, 0] for a in _motion())
    truth = np.array([0.8, 1.5, 0.6, 0.2])
    model = AxisModel("revolute", truth)
    tau = model.predict(q, qd, qdd)[:, 0] + 0.05 * rng.normal(size=q.size)
    res = identify_axis(q, qd, qdd, tau, kind="revolute")
    z = (res.estimate - truth) / res.std
    assert np.all(np.abs(z) < 4.0), z
    assert 0.9 < np.sqrt(res.sigma2) / 0.05 < 1.1


def test_pso_tuned_rls_runs_and_is_seeded(rng):  # type: ignore[no-untyped-def]
    q, qd, qdd = (a[:, 0] for a in _motion(n=600))
    truth = np.array([0.8, 1.5, 0.6, 0.2])
    tau = AxisModel("revolute", truth).predict(q, qd, qdd)[:, 0] + 0.05 * rng.normal(size=q.size)
    kw = {
        "kind": "revolute",
        "method": "rlspso",
        "seed": 3,
        "pso": {"n_particles": 6, "iters": 3, "n_runs": 1},
    }
    a, b = identify_axis(q, qd, qdd, tau, **kw), identify_axis(q, qd, qdd, tau, **kw)
    np.testing.assert_array_equal(a.estimate, b.estimate)
    assert a.pso is not None and a.settings["P0_diag"] == b.settings["P0_diag"]
    ls = identify_axis(q, qd, qdd, tau, kind="revolute")
    assert np.all(np.abs(a.estimate - ls.estimate) < 3 * ls.std)


def test_axis_model_rejects_a_wrong_parameter_count():  # type: ignore[no-untyped-def]
    from rplik.exceptions import ShapeError

    with pytest.raises(ShapeError, match="'parameters'"):
        AxisModel("revolute", [1.0, 2.0, 3.0, 4.0], gravity=True)
    with pytest.raises(ParameterError, match="'kind' parameter"):
        AxisModel("helical", [1.0, 2.0, 3.0, 4.0])


KUKA = "kuka_kr300_weigand2021"


@pytest.mark.realdata
def test_kuka_kr300_axis_1_identified_on_a_validated_on_b_and_c(realdata, record_property):  # type: ignore[no-untyped-def]
    """Axis 1 (rotation about the vertical, no gravity) of the real KR300; A identifies."""
    import warnings

    from rplik.datasets import load_encoder_log
    from rplik.datasets.maps import KUKA_KR300_WEIGAND2021
    from rplik.identification import axis_signals

    folder = realdata / KUKA
    if not folder.is_dir():
        pytest.skip(f"{folder} is absent")
    sig, ff = {}, {}
    for name in "ABC":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            df = load_encoder_log(
                folder / f"kr300_traj_{name}.csv", column_map=KUKA_KR300_WEIGAND2021
            )
        sig[name] = axis_signals(df, 1, "revolute", cutoff_hz=10.0)
        # the authors' own model feed-forward (motor side), for comparison
        ff[name] = df["tau1_ff_Nm"].to_numpy() * df.attrs["joints"][1]["gear_ratio"]
    _, q, qd, qdd, tau, notes = sig["A"]
    assert "joint 1 effort: tau_m1_Nm * gear_ratio 256.857" in notes
    res = identify_axis(q, qd, qdd, tau, kind="revolute", velocity_threshold=0.01)
    errors = {"A": float(res.identification.rel_error[0])}
    authors = {}
    for name in "BC":
        val = res.validate(*sig[name][1:5])
        errors[name] = float(val.rel_error[0])
        used = val.used[:, 0]
        meas = val.tau[used, 0]
        authors[name] = float(np.linalg.norm(meas - ff[name][used]) / np.linalg.norm(meas))
    for name, value in errors.items():
        record_property(f"rel_error_{name}", value)
    for name, value in authors.items():
        record_property(f"authors_ff_rel_error_{name}", value)
    for k, v in res.params.items():
        record_property(f"param_{k}", v)
    record_property("excluded_A", int(res.identification.n_excluded[0]))
    print(
        f"\nKR300 axis 1: {res.params}; rel std % {res.rel_std_percent.round(2).tolist()}; "
        f"cond {res.condition_number:.1f}; relative torque error A {errors['A']:.3f}, "
        f"B {errors['B']:.3f}, C {errors['C']:.3f} (authors' feed-forward B "
        f"{authors['B']:.3f}, C {authors['C']:.3f}); "
        f"excluded |qd|<0.01 rad/s: {int(res.identification.n_excluded[0])} of {q.size}"
    )
    # physically plausible: positive inertia and friction, well determined
    assert res.estimate[0] > 0 and res.estimate[1] > 0 and res.estimate[2] > 0
    assert np.all(res.rel_std_percent[:3] < 5.0)
    # the single-axis model explains most of the validation torque
    assert errors["B"] < 0.5 and errors["C"] < 0.5


@pytest.mark.realdata
def test_tiago_torso_lift_identified_on_one_half_validated_on_the_other(realdata, record_property):  # type: ignore[no-untyped-def]
    """The real TIAGo's prismatic torso (FIGAROH's ROS log). Its driver reports the effort with
    gravity already compensated, in N by FIGAROH's own conversion (ratio 1, motor constant 1),
    so the model is M qdd + Fv qd + Fc sign(qd) + off with no gravity term. The log is
    irregular (7.7-12.3 ms) and is resampled to 100 Hz first; FIGAROH's samples 921-6791 are
    split in two halves: identify on the first, validate on the second."""
    import warnings

    from rplik.datasets import load_encoder_log
    from rplik.datasets.maps import TIAGO_FIGAROH
    from rplik.identification import axis_signals
    from rplik.preprocess import resample

    folder = realdata / "figaroh_tiago_tx40" / "tiago"
    if not folder.is_dir():
        pytest.skip(f"{folder} is absent")
    files = [folder / f"tiago_{k}.csv" for k in ("position", "velocity", "effort")]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the ROS stamps' jitter is reported as a warning
        df = load_encoder_log(files, column_map=TIAGO_FIGAROH)
    log = resample(df[["q1_m", "qd1_m_s", "f1_N"]], 0.01)
    first, second = log.iloc[921:3856], log.iloc[3856:6791]
    fits = {}
    for cutoff in (2.0, 10.0):
        sig1 = axis_signals(first, 1, "prismatic", cutoff_hz=cutoff)
        sig2 = axis_signals(second, 1, "prismatic", cutoff_hz=cutoff)
        assert "joint 1 effort: f1_N" in sig1[5]
        fit = identify_axis(*sig1[1:5], kind="prismatic")
        fits[cutoff] = (fit, fit.validate(*sig2[1:5]))
    fit, val = fits[10.0]
    table = fit.to_frame()
    for name, row in table.iterrows():
        record_property(f"param_{name}", float(row["estimate"]))
    record_property("rel_error_identification", float(fit.identification.rel_error[0]))
    record_property("rel_error_validation", float(val.rel_error[0]))
    print(
        f"\nTIAGo torso: {table.round(4).to_dict()}; relative effort error "
        f"{fit.identification.rel_error[0]:.3f} (identification), {val.rel_error[0]:.3f} (validation)"
    )
    # friction and offset are well determined and positive; the inertia barely (tiny accelerations)
    assert table.loc["FC", "estimate"] > 0 and table.loc["FC", "rel_std_percent"] < 5.0
    assert table.loc["FV", "estimate"] > 0 and table.loc["OFF", "rel_std_percent"] < 5.0
    assert table.loc["M", "rel_std_percent"] > 5.0
    # the model carries over to the half it has not seen, and does not hinge on the cut-off
    assert val.rel_error[0] < 1.25 * fit.identification.rel_error[0] < 0.25
    np.testing.assert_allclose(fits[2.0][0].estimate[1:], fit.estimate[1:], rtol=0.05)
