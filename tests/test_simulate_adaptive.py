"""The adaptive loop: what issue 16 says it must show, on seeded runs of the sampled loop.

The runs are 10 s of the reproduction's helix at 1 kHz (the payload, +30 % of link 3's mass,
picked up at 5 s), each 0.2-0.5 s of wall time since the plant's hold interval and the
controllers' sample steps are compiled; the 10-seed studies (60 runs, 22 s of test time in the
whole suite) are still marked slow, to keep the fast loop under a minute (they run in CI). The
fixed-model loop has the same sensors and filters as the adaptive one.
"""

from __future__ import annotations

import numpy as np
import pytest

from rplik.datasets import load_encoder_log
from rplik.exceptions import ParameterError
from rplik.simulate import make_scenario, simulate_adaptive
from rplik.trajectory import helix

DURATION = 10.0
SEEDS = range(10)


@pytest.fixture(scope="module")
def ref():
    tr = helix(duration=DURATION, rate_hz=1000.0)
    return tr.t, tr.q, tr.qd, tr.qdd


def run(ref, adapt, scenario, seed, **kw):
    return simulate_adaptive(
        *ref, adapt=adapt, scenario=scenario, seed=seed, position_noise=0.5, **kw
    )


@pytest.mark.slow
@pytest.mark.parametrize("seed", SEEDS)
def test_payload_adaptive_beats_the_fixed_model_and_raises_one_alarm(ref, seed):
    pay = make_scenario("payload", duration=DURATION)
    fixed = run(ref, "none", pay, seed)
    adaptive = run(ref, "rls", pay, seed)
    after = pay.t_change
    ratio = fixed.rms_error(after) / adaptive.rms_error(after)
    assert np.all(ratio >= 5.0), ratio
    alarms = [ev.t for ev in adaptive.events]
    assert alarms and pay.t_change <= alarms[0] <= pay.t_change + 0.5, alarms
    # the estimate found the payload: M3 within 2 % at the end
    m3 = adaptive.theta[-1, 4] / adaptive.true_theta[-1, 4]
    assert abs(m3 - 1.0) < 0.02, m3


@pytest.mark.slow
@pytest.mark.parametrize("seed", SEEDS)
def test_no_alarm_without_a_change(ref, seed):
    res = run(ref, "rls", make_scenario("none", duration=DURATION), seed)
    assert res.events == [], [(ev.t, ev.statistic) for ev in res.events]


@pytest.mark.slow
@pytest.mark.parametrize("seed", SEEDS)
def test_wrong_initial_model_catches_up_with_the_true_one(ref, seed):
    wrong = make_scenario("wrong-model", duration=DURATION, seed=seed)
    adaptive = run(ref, "rls", wrong, seed)
    knows = run(ref, "none", make_scenario("none", duration=DURATION), seed)
    ratio = adaptive.rms_error(5.0) / knows.rms_error(5.0)
    assert np.all(ratio <= 2.0), ratio
    # and the wrong model alone is worse than both
    fixed_wrong = run(ref, "none", wrong, seed)
    assert np.all(fixed_wrong.rms_error(5.0) > adaptive.rms_error(5.0))


@pytest.mark.slow
def test_slotine_li_moves_the_masses_toward_the_payload():
    tr = helix(duration=4.0, rate_hz=1000.0)
    pay = make_scenario("payload", duration=4.0)
    args = (tr.t, tr.q, tr.qd, tr.qdd)
    sl = simulate_adaptive(*args, adapt="slotine-li", scenario=pay, seed=0, position_noise=0.5)
    fixed = simulate_adaptive(*args, adapt="none", scenario=pay, seed=0, position_noise=0.5)
    gravity = sl.theta[:, 3] + sl.theta[:, 4]  # M2 + M3 carries joint 2's weight
    k = int(pay.t_change * 1000)
    assert gravity[-1] - gravity[k] > 0.5 * (sl.true_theta[-1, 4] - sl.true_theta[k, 4])
    assert sl.rms_error(3.0)[1] < 0.5 * fixed.rms_error(3.0)[1]
    assert sl.events == [] and np.all(np.isnan(sl.innovations))


@pytest.mark.slow
def test_friction_drift_is_tracked():
    """The viscous ramp of joints 2-3 (0 to 100 N·s/m over 2.5-5 s) shows in the estimates."""
    tr = helix(duration=10.0, rate_hz=1000.0)
    drift = make_scenario("friction", duration=10.0)
    res = simulate_adaptive(
        tr.t, tr.q, tr.qd, tr.qdd, adapt="rls", scenario=drift, seed=0, position_noise=0.5
    )
    fv = res.theta[-1, 5:8]
    np.testing.assert_allclose(fv[2], drift.drift[2], rtol=0.25)


def test_errors_name_the_argument(ref):
    t, q, qd, qdd = ref
    with pytest.raises(ParameterError, match="'adapt'"):
        simulate_adaptive(t, q, qd, qdd, adapt="mrac")
    with pytest.raises(ParameterError, match="'on_alarm'"):
        simulate_adaptive(t[:20], q[:20], qd[:20], qdd[:20], on_alarm="panic")
    with pytest.raises(ParameterError, match="'t'"):
        simulate_adaptive(t[::-1], q, qd, qdd)


def test_cli_writes_log_estimates_and_figures(tmp_path, capsys):
    from rplik.cli import main

    out = tmp_path / "pay.csv"
    code = main(
        ["simulate", "--adapt", "rls", "--lam", "0.9995", "--scenario", "payload",
         "--duration", "3", "--seed", "2", "--out", str(out)]
    )  # fmt: skip
    assert code == 0
    printed = capsys.readouterr().out
    assert "alarms: 1.5" in printed
    log = load_encoder_log(out)
    assert log.attrs["scenario"]["kind"] == "payload"
    assert log.attrs["adaptive"]["law"] == "rls"
    assert log.attrs["trajectory"] == "rplik.trajectory.helix"
    import pandas as pd

    est = pd.read_csv(tmp_path / "pay_estimates.csv", index_col="t_s")
    assert est["alarm"].sum() == 1 and "M3_hat" in est.columns
    for name in ("pay_tracking.png", "pay_estimates.png"):
        assert (tmp_path / name).read_bytes()[:4] == b"\x89PNG"
    # refuses to overwrite, before any work; refuses a feedback it does not run
    assert main(["simulate", "--adapt", "rls", "--duration", "3", "--out", str(out)]) == 2
    other = str(tmp_path / "other.csv")
    args = ["simulate", "--adapt", "rls", "--controller", "pid", "--out", other]
    assert main(args) == 2
    assert "leave --controller at ff+pd" in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.parametrize("action", ["log", "forget"])
def test_alarm_actions_and_a_plugged_in_estimator(action):
    """Any estimator with the protocol plugs in; each alarm action is logged with the event."""
    from rplik.filters import RecursiveLeastSquares
    from rplik.manipulator import CylindricalManipulator
    from rplik.simulate.adaptive import rls_prior

    tr = helix(duration=3.0, rate_hz=1000.0)
    pay = make_scenario("payload", duration=3.0)
    p0 = np.diag(rls_prior(CylindricalManipulator().base_parameters))
    est = RecursiveLeastSquares(11, 3, lam=0.9995, P0=p0, max_trace=1e3)
    res = simulate_adaptive(
        tr.t, tr.q, tr.qd, tr.qdd, adapt="rls", estimator=est, scenario=pay, seed=1,
        position_noise=0.5, on_alarm=action,
    )  # fmt: skip
    # with "log" the estimate is left to converge at its own pace, so the alarm may come again
    # after the hold-off; each event says what was done
    assert res.events and {ev.action for ev in res.events} == {action}
    assert pay.t_change <= res.events[0].t <= pay.t_change + 0.5
    assert "max_trace=1000.0" in res.log.metadata["adaptive"]["estimator"]
    assert est.x.tolist() == [0.0] * 11  # the caller's estimator is not touched


@pytest.mark.slow
def test_cusum_detector_plugs_in():
    """The estimators' CUSUM detector has the protocol: it runs in the loop, its alarms logged.

    Tuned for white innovations (ARL0 10⁶ samples), it alarms without any change: the loop's
    innovations are correlated over the filters' time constants (what ThresholdDetector's
    40-sample run is for). Wiring it in needs a tuning for correlated innovations.
    """
    from rplik.filters.detect import CusumDetector

    tr = helix(duration=3.0, rate_hz=1000.0)
    det = CusumDetector(drift=0.5, arl0=1e6, dim=3)
    res = simulate_adaptive(
        tr.t, tr.q, tr.qd, tr.qdd, adapt="rls", detector=det, seed=0, position_noise=0.5,
        scenario=make_scenario("none", duration=3.0),
    )  # fmt: skip
    assert res.events  # false alarms: the white-noise tuning does not hold in the loop
    assert "CusumDetector" in res.log.metadata["adaptive"]["detector"]
    assert det.alarm_index is None  # the caller's detector is not touched
