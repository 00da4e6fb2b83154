"""The recorded phase currents: frequency, magnitude, balance; the nameplate's no-load current."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy.optimize import curve_fit

from rplik.commissioning import no_load_current_prediction, track_fundamental
from rplik.drives import equivalent_circuit, load_motor
from rplik.exceptions import ParameterError, ShapeError

A = np.exp(2j * np.pi / 3)


def synthetic(rng, f=59.97, pos=2.8, neg=0.08, fifth=0.06, noise=0.01, n=1000, rate=1000.0):
    t = np.arange(n) / rate
    w = 2 * np.pi * f
    s_pos = pos * np.exp(1j * (w * t + 0.4))
    s_neg = neg * np.exp(-1j * (w * t - 1.0))
    cols = []
    for k in range(3):  # inverse Clarke: phase k is Re(s A^-k)
        phase = ((s_pos + s_neg) * A ** (-k)).real
        phase += fifth * np.cos(5 * (w * t) - 5 * k * 2 * np.pi / 3)
        cols.append(phase + noise * rng.normal(size=n))
    return t, np.column_stack(cols), (pos, neg)


def test_the_tracker_recovers_a_known_unbalanced_distorted_set(rng):
    t, i, (pos, neg) = synthetic(rng)
    s = track_fundamental(t, i, f0_Hz=60.0).summary()
    assert s["frequency_Hz"] == pytest.approx(59.97, abs=2e-3)
    assert s["unbalance"] == pytest.approx(neg / pos, abs=2e-3)
    # each phase's fundamental: the positive and negative sequences' sum
    for k, key in enumerate(("rms_a_A", "rms_b_A", "rms_c_A")):
        rot = A ** (-k)
        amp = abs(pos * np.exp(0.4j) * rot + np.conj(neg * np.exp(1.0j) * rot))
        assert s[key] == pytest.approx(amp / math.sqrt(2), rel=3e-3)


def test_a_balanced_set_is_balanced(rng):
    t, i, _ = synthetic(rng, neg=0.0, fifth=0.0)
    s = track_fundamental(t, i, f0_Hz=60.0).summary()
    assert s["shift_ab_deg"] == pytest.approx(120.0, abs=0.1)
    assert s["shift_bc_deg"] == pytest.approx(120.0, abs=0.1)
    assert s["unbalance"] < 2e-3


def test_the_recorded_motor_against_a_nonlinear_fit(realdata):
    """Per repetition, the recursive track's frequency and rms beside scipy's curve_fit of one
    sinusoid per phase (a different estimator: nonlinear, batch, phase by phase)."""
    path = (
        realdata / "induction_motor_params/itsc_recorded_currents/itsc_healthy_cropped_currents.csv"
    )
    if not path.is_file():
        pytest.skip(f"{path} is absent")
    d = pd.read_csv(path)
    for _, g in d.groupby("repetition"):
        t, i = g["t_s"].to_numpy(), g[["iA", "iB", "iC"]].to_numpy()
        s = track_fundamental(t, i, f0_Hz=60.0).summary()

        def sine(tt, a, w, ph, c):
            return a * np.cos(w * tt + ph) + c

        fits = [
            curve_fit(sine, t, i[:, k], p0=[2.8, 2 * np.pi * 60, 0.0, 0.0])[0] for k in range(3)
        ]
        f_nl = np.mean([p[1] for p in fits]) / (2 * np.pi)
        assert s["frequency_Hz"] == pytest.approx(f_nl, abs=0.01)
        for k, key in enumerate(("rms_a_A", "rms_b_A", "rms_c_A")):
            assert s[key] == pytest.approx(abs(fits[k][0]) / math.sqrt(2), rel=0.01)
        assert 1.8 < s["rms_a_A"] < 2.2  # the README's "rms ~2.0 per phase"
        assert 0.0 < s["unbalance"] < 0.06


def test_a_record_scaled_to_its_own_nameplate_is_itself():
    m = load_motor("IM_5HP_460V_60Hz")
    from rplik.commissioning import nameplate_of

    plate = nameplate_of(m)
    df = no_load_current_prediction(
        m.rated_power_W, m.V_line_rms, m.f_Hz, plate.n_rated_rpm, m.pole_pairs, [m.name]
    )
    row = df.loc[m.name]
    assert row["I_no_load_A"] == pytest.approx(equivalent_circuit(m, 1e-9)["I_s_rms"], rel=1e-8)
    assert row["I_rated_A"] == pytest.approx(plate.I_rated_A, rel=1e-8)


def test_bad_inputs_are_refused():
    t = np.arange(100) / 1000.0
    with pytest.raises(ShapeError):
        track_fundamental(t, np.zeros((100, 2)))
    with pytest.raises(ParameterError, match="uniformly"):
        track_fundamental(t**2, np.ones((100, 3)))
    with pytest.raises(ParameterError, match="n_rated_rpm"):
        no_load_current_prediction(559.0, 230.0, 60.0, 1900.0, 2)
