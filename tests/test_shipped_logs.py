"""The shipped helix logs are exactly what the reproduction generates and measures."""

from __future__ import annotations

import numpy as np
import pytest

from rplik.datasets import list_datasets, load_dataset
from rplik.manipulator import CylindricalManipulator
from rplik.noise import PAPER_NOISE_CASES, case_seed, measure
from rplik.trajectory import Trajectory, helix

ARM = CylindricalManipulator()


@pytest.fixture(scope="module")
def generated() -> Trajectory:
    return helix(ARM)


def test_helix_datasets_are_listed() -> None:
    names = set(list_datasets())
    assert {"helix", "helix_noisy", "helix_outliers"} <= names


def test_shipped_helix_is_the_default_helix(generated: Trajectory) -> None:
    shipped = Trajectory.from_frame(load_dataset("helix"), ARM)
    np.testing.assert_allclose(shipped.t, generated.t, rtol=1e-12, atol=0)
    for name in ("p", "q", "qd", "qdd", "pd", "pdd"):
        np.testing.assert_allclose(
            getattr(shipped, name), getattr(generated, name), rtol=1e-10, atol=1e-12, err_msg=name
        )
    tau = load_dataset("helix")[["tau1_Nm", "f2_N", "f3_N"]].to_numpy()
    np.testing.assert_allclose(
        tau, ARM.inverse_dynamics(generated.q, generated.qd, generated.qdd), rtol=1e-10, atol=1e-9
    )


@pytest.mark.parametrize(
    ("name", "case"), [("helix_noisy", "noisy"), ("helix_outliers", "outliers")]
)
def test_shipped_measurements_are_the_reproductions(
    name: str, case: str, generated: Trajectory
) -> None:
    spec = dict(PAPER_NOISE_CASES)[case]
    noise_seed, _ = case_seed(0, case).spawn(2)
    p_meas, q_meas = measure(
        generated.p, generated.q, spec, "both", np.random.default_rng(noise_seed)
    )
    df = load_dataset(name)
    np.testing.assert_allclose(df[["px_m", "py_m", "pz_m"]].to_numpy(), p_meas, rtol=1e-11)
    np.testing.assert_allclose(
        df[["q1_rad", "q2_m", "q3_m"]].to_numpy(), q_meas, rtol=1e-11, atol=1e-13
    )
    np.testing.assert_allclose(
        df[["q1_ref_rad", "q2_ref_m", "q3_ref_m"]].to_numpy(), generated.q, rtol=1e-11, atol=1e-13
    )
    assert df.attrs["seed"] == 0


def test_trajectory_from_frame_needs_its_columns() -> None:
    from rplik.exceptions import DataFormatError

    df = load_dataset("helix").drop(columns=["qd2_m_s"])
    with pytest.raises(DataFormatError, match="qd2_m_s"):
        Trajectory.from_frame(df, ARM)


def test_closed_loop_excitation_log_identifies_the_arm() -> None:
    """The shipped closed-loop log carries the default arm: LS recovers its base parameters."""
    from rplik.identification import identify_rpp, rpp_signals

    _, q, qd, qdd, tau, _ = rpp_signals(load_dataset("excitation_closed_loop"))
    result = identify_rpp(q, qd, qdd, tau, arm=ARM, method="ls")
    truth = np.concatenate([ARM.base_parameters, np.zeros(3)])  # + three zero offsets
    assert list(result.names[:11]) == list(ARM.base_parameter_names)
    assert np.all(np.abs(result.estimate - truth) < 5 * result.std)


def test_closed_loop_helix_log_follows_the_helix(generated: Trajectory) -> None:
    df = load_dataset("helix_closed_loop")
    q = df[["q1_rad", "q2_m", "q3_m"]].to_numpy()
    np.testing.assert_allclose(
        df[["q1_ref_rad", "q2_ref_m", "q3_ref_m"]].to_numpy(), generated.q, rtol=1e-10, atol=1e-12
    )
    # computed torque + PD: tracking within the encoder resolution (1e-5 rad, 1e-5 m)
    assert np.abs(q - generated.q).max() < 2e-5
