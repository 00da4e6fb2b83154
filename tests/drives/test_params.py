"""Parameter sets: shipped data, sources, temperature, and refusal of bad parameters."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from rplik.drives import InductionMotorParams, Transmission, list_motors, load_motor
from rplik.exceptions import ParameterError

GOOD = {
    "Rs": 1.4,
    "Rr": 1.4,
    "Lls": 0.006,
    "Llr": 0.006,
    "Lm": 0.17,
    "J": 0.013,
    "pole_pairs": 2,
    "V_line_rms": 400.0,
    "f_Hz": 50.0,
}


def test_every_set_has_source_and_licence():
    names = list_motors()
    assert len(names) == 16
    for name in names:
        m = load_motor(name)
        assert m.source and m.licence
        assert 0 < m.sigma < 1


@pytest.mark.realdata
def test_shipped_values_equal_the_shared_csv(realdata):
    path = realdata / "induction_motor_params" / "induction_motor_parameters.csv"
    if not path.is_file():
        pytest.skip("induction_motor_parameters.csv is absent")
    with path.open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 16
    for row in rows:
        m = load_motor(row["record"])
        assert m.pole_pairs == int(row["poles"]) // 2 == int(row["pole_pairs"])
        for key, col in (
            ("Rs", "Rs_ohm"),
            ("Rr", "Rr_ohm"),
            ("Lm", "Lm_H"),
            ("J", "J_kgm2"),
            ("Ls", "Ls_H"),
            ("Lr", "Lr_H"),
        ):
            assert getattr(m, key) == pytest.approx(float(row[col]), rel=1e-8), (row, key)
        if row["n_rated_rpm"]:
            assert m.rated.n_rpm == float(row["n_rated_rpm"])
            assert m.rated.T_Nm == float(row["T_rated_Nm"])


def test_temperature_raises_resistances_with_copper_and_aluminium_coefficients():
    cold = load_motor("Imc112M04")
    hot = cold.at_temperature(95.0)
    assert hot.Rs == pytest.approx(1.45 * (1 + 3.92e-3 * 75))
    assert hot.Rr == pytest.approx(1.05 * (1 + 4.0e-3 * 75))
    assert hot.at_temperature(20.0).Rs == pytest.approx(cold.Rs)
    with pytest.raises(ParameterError, match="temperature"):
        load_motor("IM_5HP_400V_50Hz").at_temperature(95.0)


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"Rs": -1.0}, "'Rs'"),
        ({"Rr": 0.0}, "'Rr'"),
        ({"J": 0.0}, "'J'"),
        ({"Lm": -0.1}, "'Lm'"),
        ({"Lls": 0.0}, "'Lls'"),
        ({"pole_pairs": 0}, "pole_pairs"),
        ({"pole_pairs": 2.5}, "pole_pairs"),
        ({"Rs": float("nan")}, "'Rs'"),
        ({"B": -0.1}, "'B'"),
    ],
)
def test_bad_parameters_are_refused(change, match):
    with pytest.raises(ParameterError, match=match):
        InductionMotorParams(**{**GOOD, **change})


@pytest.mark.parametrize(
    ("ls", "lr", "lm"), [(0.17, 0.18, 0.17), (0.18, 0.16, 0.17), (0.1, 0.1, 0.2)]
)
def test_inconsistent_inductances_are_refused(ls, lr, lm):
    kw = {k: v for k, v in GOOD.items() if k not in ("Lls", "Llr", "Lm")}
    with pytest.raises(ParameterError, match="Inconsistent inductances"):
        InductionMotorParams.from_self_inductances(Ls=ls, Lr=lr, Lm=lm, **kw)


def test_unknown_motor_name_is_refused():
    with pytest.raises(ParameterError, match="'name'"):
        load_motor("IM_7HP")


def test_transmission_ratios_and_efficiency():
    gear = Transmission("gear", gear_ratio=50.0, efficiency=0.9)
    screw = Transmission("leadscrew", lead_m_per_rev=0.05, efficiency=0.8)
    assert gear.ratio == 50.0
    assert screw.ratio == pytest.approx(2 * math.pi / 0.05)
    # one motor revolution moves the screw by one lead
    assert screw.joint_position(2 * math.pi) == pytest.approx(0.05)
    eff = screw.effective_efficiency(np.array([1e4, 0.0, -1e4]))
    assert eff == pytest.approx([0.8, 1.0, 1 / 0.8])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"kind": "belt"}, "'kind'"),
        ({"kind": "leadscrew"}, "lead_m_per_rev"),
        ({"kind": "gear", "lead_m_per_rev": 0.01}, "lead screw"),
        ({"kind": "gear", "efficiency": 0.0}, "efficiency"),
        ({"kind": "gear", "efficiency": 1.2}, "efficiency"),
        ({"kind": "gear", "gear_ratio": -5.0}, "gear_ratio"),
    ],
)
def test_bad_transmissions_are_refused(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        Transmission(**kwargs)
