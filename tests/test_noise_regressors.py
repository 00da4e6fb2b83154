"""Noise models and inverse-kinematics regressors."""

from __future__ import annotations

import numpy as np
import pytest

from rplik.exceptions import ParameterError
from rplik.manipulator import CylindricalManipulator
from rplik.noise import NoiseSpec, add_noise
from rplik.regressors import affine, cylindrical, get_regressor
from rplik.trajectory import helix


def test_gaussian_noise_has_the_stated_sigma_and_is_seeded() -> None:
    clean = np.zeros((200_000, 3))
    noisy = add_noise(clean, NoiseSpec("gaussian", sigma=0.05), np.random.default_rng(3))
    assert noisy.std(axis=0) == pytest.approx([0.05] * 3, rel=0.01)
    again = add_noise(clean, NoiseSpec("gaussian", sigma=0.05), np.random.default_rng(3))
    np.testing.assert_array_equal(noisy, again)
    np.testing.assert_array_equal(clean, 0)  # input untouched


def test_snr_noise_gives_the_stated_snr_per_channel(rng: np.random.Generator) -> None:
    signal = np.column_stack([np.sin(np.linspace(0, 50, 100_000)) * s for s in (0.1, 1.0, 5.0)])
    noisy = add_noise(signal, NoiseSpec("snr", snr_db=10.0), rng)
    snr = 10 * np.log10(signal.var(axis=0) / (noisy - signal).var(axis=0))
    np.testing.assert_allclose(snr, 10.0, atol=0.05)


def test_outliers_hit_the_stated_fraction(rng: np.random.Generator) -> None:
    spec = NoiseSpec("outliers", sigma=0.01, outlier_fraction=0.05, outlier_scale=20.0)
    noisy = add_noise(np.zeros((100_000, 2)), spec, rng)
    big = np.abs(noisy) > 0.1  # 10 sigma: Gaussian samples never get there
    assert big.mean() == pytest.approx(0.05, abs=0.003)
    # heavy tails: the kurtosis of Gaussian noise is 3
    kurtosis = np.mean(noisy**4, axis=0) / np.mean(noisy**2, axis=0) ** 2
    assert np.all(kurtosis > 6)


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"kind": "pink"}, "'kind'"),
        ({"sigma": -1.0}, "'sigma'"),
        ({"outlier_fraction": 1.0}, "'outlier_fraction'"),
    ],
)
def test_bad_noise_specs(kwargs: dict, fragment: str) -> None:
    with pytest.raises(ParameterError, match=fragment):
        NoiseSpec(**kwargs)


@pytest.mark.parametrize("geometry", ["paper", "table2"])
def test_cylindrical_regressor_makes_the_ik_map_exactly_linear(geometry: str) -> None:
    arm = CylindricalManipulator(geometry=geometry)
    traj = helix(arm, rate_hz=50.0)
    phi = cylindrical(arm)(traj.p)
    theta, *_ = np.linalg.lstsq(phi, traj.q, rcond=None)
    np.testing.assert_allclose(phi @ theta, traj.q, atol=1e-12)
    expected = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, -0.245, -arm.d3_offset]])
    np.testing.assert_allclose(theta, expected, atol=1e-10)


def test_affine_regressor_cannot_fit_the_ik_map_exactly() -> None:
    traj = helix(rate_hz=50.0)
    phi = affine(traj.p)
    theta, *_ = np.linalg.lstsq(phi, traj.q, rcond=None)
    assert np.abs(phi @ theta - traj.q)[:, [0, 2]].max() > 1e-3


def test_unknown_regressor_is_refused() -> None:
    with pytest.raises(ParameterError, match="'regressor'"):
        get_regressor("quadratic")
