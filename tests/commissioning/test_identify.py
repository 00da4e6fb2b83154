"""Identification from the simulated logs: exact without noise, within 1 % with it."""

from __future__ import annotations

import dataclasses
import json

import control
import numpy as np
import pytest

from rplik.commissioning import (
    PARAMETER_NAMES,
    accuracy_study,
    identify_motor,
    read_motor_json,
    torque_speed_error,
    truth_under_convention,
)
from rplik.ctrl import JointDrives
from rplik.drives import default_transmissions, foc_drive, foc_initial_state, list_motors
from rplik.exceptions import DataFormatError, OutputExistsError
from tests.commissioning.conftest import REPRESENTATIVE, simulated
from tests.commissioning.test_simulation import QUIET


@pytest.fixture(scope="module")
def results():
    return {name: identify_motor(simulated(name).logs(seed=0)) for name in REPRESENTATIVE}


@pytest.mark.parametrize("name", ["IM_200HP_460V_60Hz", "Imc112M04"])
def test_without_noise_every_parameter_is_recovered(name):
    """The identification's models are the simulation's physics: no bias to speak of."""
    sim = dataclasses.replace(simulated(name), sensors=QUIET)
    result = identify_motor(sim.logs(seed=0))
    truth = truth_under_convention(sim.params)
    for key in PARAMETER_NAMES:
        assert result.parameters[key] == pytest.approx(truth[key], rel=2e-5), key


@pytest.mark.parametrize("name", REPRESENTATIVE)
def test_with_noise_every_parameter_is_within_one_percent(name, results):
    result = results[name]
    truth = truth_under_convention(simulated(name).params)
    for key in PARAMETER_NAMES:
        err = result.parameters[key] / truth[key] - 1.0
        assert abs(err) < 0.01, (key, err)
        assert abs(result.parameters[key] - truth[key]) < 5.0 * result.std[key], key


@pytest.mark.parametrize("name", REPRESENTATIVE)
def test_the_identified_machine_has_the_true_torque_speed_curve(name, results):
    err = torque_speed_error(simulated(name).params, results[name].to_params())
    assert err["max_relative_torque_error"] < 0.01
    assert err["max_shaft_error_over_rated"] < 0.01


def test_the_result_loads_as_a_motor_the_drives_accept(tmp_path, results):
    result = results["Imc132M04"]
    files = result.write(tmp_path)
    assert [f.name for f in files] == ["motor.json", "parameters.csv"]
    data = json.loads((tmp_path / "motor.json").read_text())
    assert set(data["parameters"]) == set(PARAMETER_NAMES) == set(data["std"])
    assert data["tests"]["J_kg_m2"] == ["dc_injection", "speed_steps", "coast_down"]
    assert data["convention"]["stator_share"] == 0.5
    m = read_motor_json(tmp_path / "motor.json")
    assert m == result.to_params()
    drive = foc_drive(m)
    x0 = foc_initial_state(drive, m)
    t = np.linspace(0.0, 0.01, 11)
    res = control.input_output_response(drive, t, np.vstack([np.full(11, 5.0), np.zeros(11)]), x0)
    assert np.isfinite(res.outputs).all()
    JointDrives((m, m, m), default_transmissions())
    with pytest.raises(OutputExistsError):
        result.write(tmp_path)  # no overwrite unless asked


def test_read_motor_json_refuses_what_is_not_one(tmp_path):
    bad = tmp_path / "motor.json"
    bad.write_text("{not json")
    with pytest.raises(DataFormatError, match="not a readable JSON"):
        read_motor_json(bad)
    bad.write_text(json.dumps({"format": "other"}))
    with pytest.raises(DataFormatError, match=r"not a motor\.json"):
        read_motor_json(bad)
    bad.write_text(json.dumps({"format": "rplik motor parameters 1", "parameters": {"Rs_ohm": -1}}))
    with pytest.raises(DataFormatError, match="Rs_ohm must be a positive number"):
        read_motor_json(bad)


def test_another_convention_changes_only_the_split(results):
    sim = simulated("Imc132M04")
    b = identify_motor(sim.logs(seed=0), convention="B")
    a = results["Imc132M04"]
    assert b.parameters["Lls_H"] / (b.parameters["Lls_H"] + b.parameters["Llr_H"]) == (
        pytest.approx(0.4)
    )
    for key in ("Ls_H", "Lsigma_H", "Rr_referred_ohm", "Tr_s"):
        assert b.inverse_gamma[key] == a.inverse_gamma[key]
    assert b.parameters["J_kg_m2"] == a.parameters["J_kg_m2"]


@pytest.mark.slow
@pytest.mark.parametrize("name", list_motors())
def test_all_sixteen_sets_over_ten_seeds_within_one_percent(name):
    """The issue's study, one set per test (xdist spreads them): 10 noise seeds each."""
    df = accuracy_study([name], seeds=range(10))
    assert df["seed"].nunique() == 10 and len(df) == 10 * len(PARAMETER_NAMES)
    worst = df.assign(e=df["error"].abs()).groupby("parameter")["e"].max()
    assert (worst < 0.01).all(), worst
    assert df["torque_error"].max() < 0.01
    assert df["z"].abs().max() < 6.0  # the standard deviations describe the errors
