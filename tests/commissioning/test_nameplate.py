"""Nameplates and stated friction: against the equivalent circuit and the records."""

from __future__ import annotations

import math

import pytest

from rplik.commissioning import (
    FRICTION_LOSS_SHARE,
    Nameplate,
    motor_under_test,
    nameplate_of,
    stated_friction,
)
from rplik.drives import equivalent_circuit, list_motors, load_motor
from rplik.exceptions import DataFormatError, ParameterError


@pytest.mark.parametrize("name", list_motors())
def test_the_nameplate_is_the_record_or_the_circuit_at_rated_output(name):
    m = load_motor(name)
    plate = nameplate_of(m)
    if m.rated is not None:
        assert (plate.I_rated_A, plate.n_rated_rpm) == (m.rated.I_A, m.rated.n_rpm)
        assert plate.rated_source == "record"
        return
    slip = 1.0 - plate.rated_speed / m.synchronous_speed
    ec = equivalent_circuit(m, slip)
    assert ec["T_e"] * ec["omega_m"] == pytest.approx(m.rated_power_W, rel=1e-10)
    assert ec["I_s_rms"] == pytest.approx(plate.I_rated_A, rel=1e-12)
    # the stable root: below the pull-out slip, where the torque still rises with slip
    assert equivalent_circuit(m, 1.01 * slip)["T_e"] > ec["T_e"]


@pytest.mark.parametrize("name", list_motors())
def test_stated_friction_is_the_loss_at_rated_speed(name):
    m = load_motor(name)
    plate = nameplate_of(m)
    loss = m.rated.P_friction_W if m.rated is not None else FRICTION_LOSS_SHARE * m.rated_power_W
    b = stated_friction(m)
    assert b * plate.rated_speed**2 == pytest.approx(loss, rel=1e-12)
    assert motor_under_test(name).B == b


def test_the_haumer_friction_matches_the_arms_drives():
    from rplik.ctrl import default_drives

    # default_drives moves the record to 95 degC first; the rated speed is the record's either way
    assert stated_friction(load_motor("Imc112M04")) == pytest.approx(
        default_drives().motors[0].B, rel=1e-12
    )


def test_nameplate_round_trip_and_bad_records():
    plate = nameplate_of(load_motor("IM_20HP_460V_60Hz"))
    assert Nameplate.from_dict(plate.to_dict()) == plate
    assert plate.I_peak_A == pytest.approx(math.sqrt(2.0) * plate.I_rated_A)
    with pytest.raises(DataFormatError, match="lacks"):
        Nameplate.from_dict({"name": "x"})
    with pytest.raises(DataFormatError, match="I_rated_A"):
        Nameplate.from_dict({**plate.to_dict(), "I_rated_A": -1.0})
    with pytest.raises(ParameterError, match="InductionMotorParams"):
        nameplate_of("Imc112M04")
