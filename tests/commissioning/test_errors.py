"""Bad input: each a CommissioningError that names the test and the signal."""

from __future__ import annotations

import pytest

from rplik.commissioning import (
    CoastDown,
    DcInjection,
    SpeedSteps,
    check_log,
    identify_motor,
    motor_under_test,
    run_test,
)
from rplik.commissioning.electrical import stator_resistance
from rplik.commissioning.mechanical import friction, inertia
from rplik.exceptions import CommissioningError, ParameterError
from tests.commissioning.conftest import simulated


def drop(df, column):  # type: ignore[no-untyped-def]
    out = df.drop(columns=column)
    out.attrs = dict(df.attrs)
    return out


def scaled(df, factor):  # type: ignore[no-untyped-def]
    out = df.copy()
    out[["ia1_A", "ib1_A", "ic1_A"]] *= factor
    out.attrs = dict(df.attrs)
    return out


@pytest.fixture(scope="module")
def logs():
    return simulated("Imc112M04").logs(seed=1)


@pytest.mark.parametrize(
    ("test", "change", "signal", "match"),
    [
        ("dc_injection", lambda df: drop(df, "ib1_A"), "ib1_A", "no signal 'ib1_A'"),
        ("standstill_ac", lambda df: drop(df, "ua1_V"), "ua1_V", "phase-a voltage"),
        ("coast_down", lambda df: drop(df, "qm1_rad"), "qm1_rad", "the encoder angle"),
        ("speed_steps", lambda df: scaled(df, 4.0), "ia1_A", "beyond the motor's rating"),
        ("no_load", lambda df: df.iloc[: len(df) // 2], "ia1_A", "too short"),
    ],
)
def test_a_bad_log_names_its_test_and_signal(logs, test, change, signal, match):
    bad = {**logs, test: change(logs[test])}
    bad[test].attrs = dict(logs[test].attrs)
    with pytest.raises(CommissioningError, match=match) as info:
        identify_motor(bad)
    assert (info.value.test, info.value.signal) == (test, signal)
    assert repr(test) in str(info.value) and signal in str(info.value)


@pytest.mark.parametrize(
    ("make", "fit", "signal", "parameter"),
    [
        (
            lambda m: run_test(DcInjection(hold_s=0.06), m, seed=0),
            lambda log, m: stator_resistance(log),
            "ia1_A",
            "Rs_ohm",
        ),
        (
            lambda m: run_test(SpeedSteps(speeds=(0.5,), measure_s=0.004), m, seed=0),
            lambda log, m: friction(log, m.Rs),
            "ia1_A",
            "B_N_m_s",
        ),
        (
            lambda m: run_test(CoastDown(duration_s=0.04), m, seed=0),
            lambda log, m: inertia(log, m.B),
            "qm1_rad",
            "J_kg_m2",
        ),
    ],
    ids=["dc-too-short", "steps-too-short", "coast-too-short"],
)
def test_a_test_too_short_to_excite_its_parameter(make, fit, signal, parameter):
    m = motor_under_test("IM_100HP_400V_50Hz")
    log = check_log(make(m))
    with pytest.raises(CommissioningError, match="too short to excite " + parameter) as info:
        fit(log, m)
    assert info.value.signal == signal
    assert info.value.test == log.test


def test_a_missing_test_or_metadata(logs):
    partial = {k: v for k, v in logs.items() if k != "coast_down"}
    with pytest.raises(CommissioningError, match="'coast_down' is missing") as info:
        identify_motor(partial)
    assert info.value.signal == "qm1_rad"
    bare = logs["no_load"].copy()
    bare.attrs = {k: v for k, v in logs["no_load"].attrs.items() if k != "nameplate"}
    with pytest.raises(CommissioningError, match="no 'nameplate'"):
        check_log(bare)
    with pytest.raises(CommissioningError, match="is of test 'no_load'"):
        check_log(logs["no_load"], "dc_injection")


def test_a_test_asking_for_too_much_current_is_refused():
    with pytest.raises(ParameterError, match="levels"):
        DcInjection(levels=(0.5, 1.6))
