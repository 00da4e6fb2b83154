"""The drive's measurement chain: the transforms, the quantisers and their bias."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rplik.commissioning import DriveSensors, clarke, phases
from rplik.exceptions import ParameterError

finite = st.floats(-1e3, 1e3, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(finite, finite)
def test_clarke_inverts_phases(alpha, beta):
    a, b, c = phases(alpha, beta)
    assert float(a + b + c) == pytest.approx(0.0, abs=1e-12)
    back = clarke(a, b, c)
    assert float(back[0]) == pytest.approx(alpha, abs=1e-12)
    assert float(back[1]) == pytest.approx(beta, abs=1e-12)


def test_a_balanced_set_is_a_vector_of_its_peak():
    t = np.linspace(0.0, 0.02, 101)
    w = 2 * math.pi * 50.0
    a, b, c = (3.0 * np.cos(w * t - k * 2 * math.pi / 3) for k in range(3))
    alpha, beta = clarke(a, b, c)
    np.testing.assert_allclose(np.hypot(alpha, beta), 3.0, rtol=1e-13)
    np.testing.assert_allclose((alpha + 1j * beta) / 3.0, np.exp(1j * w * t), atol=1e-12)


def test_dithered_quantisers_do_not_bias_a_mean(rng):
    s = DriveSensors()
    i_peak = 10.0
    lsb = s.current_lsb(i_peak)
    true = np.full((200_000, 3), 0.3 * lsb)  # a constant between two ADC steps
    meas = s.currents(true, i_peak, rng)
    assert set(np.unique(np.round(meas / lsb))) <= set(range(-10, 11))
    assert meas.mean() == pytest.approx(0.3 * lsb, abs=5 * 1.5 * lsb / math.sqrt(true.size))
    v = s.voltages(np.full((200_000, 3), 0.3), 400.0, rng)
    assert v.mean() == pytest.approx(0.3, abs=5 * s.pwm_step(400.0) / math.sqrt(12 * v.size))


def test_the_encoder_counts_and_differences():
    s = DriveSensors(counts_per_rev=1024, sample_rate_Hz=1000.0)
    theta = 0.5 + 3.0 * np.arange(50) / 1000.0
    q, w = s.encoder(theta)
    step = 2 * math.pi / 1024
    np.testing.assert_allclose(q / step, np.floor(theta / step))
    assert np.all(np.abs(q - theta) <= step)
    assert w[1:].mean() == pytest.approx((q[-1] - q[0]) / 0.049)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"sample_rate_Hz": 0.0}, "sample_rate_Hz"),
        ({"adc_bits": 0}, "adc_bits"),
        ({"current_noise_lsb": -1.0}, "current_noise_lsb"),
        ({"counts_per_rev": 2.5}, "counts_per_rev"),
    ],
)
def test_bad_sensors_are_refused(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        DriveSensors(**kwargs)
