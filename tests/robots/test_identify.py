"""identify_robot on simulated logs: exact recovery without noise, honest ±2σ with noise."""

from __future__ import annotations

import numpy as np
import pytest

from rplik.exceptions import ShapeError
from rplik.identification import IdentifiabilityError
from rplik.identification.robot import identify_robot, validate_robot
from rplik.identification.robot_log import RobotLog
from rplik.robots import SerialManipulator


def fourier(t: np.ndarray, nj: int, seed: int, harmonics: int = 4, wf: float = 2 * np.pi * 0.2):
    """A random finite Fourier series per joint and its exact derivatives."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(-0.6, 0.6, size=(harmonics, nj)) / np.arange(1, harmonics + 1)[:, None]
    b = rng.uniform(-0.6, 0.6, size=(harmonics, nj)) / np.arange(1, harmonics + 1)[:, None]
    k = np.arange(1, harmonics + 1)[:, None]
    ph = wf * k[None, :, 0] * t[:, None]  # (n, h)
    q = np.sin(ph) @ a + np.cos(ph) @ b
    qd = (np.cos(ph) * wf * k[:, 0]) @ a - (np.sin(ph) * wf * k[:, 0]) @ b
    qdd = -(np.sin(ph) * (wf * k[:, 0]) ** 2) @ a - (np.cos(ph) * (wf * k[:, 0]) ** 2) @ b
    return q, qd, qdd


@pytest.fixture(scope="module")
def ur5() -> SerialManipulator:
    rng = np.random.default_rng(0)
    return SerialManipulator.from_urdf(
        "ur5",
        drive_parameters=np.r_[rng.uniform(0.5, 3, 6), rng.uniform(0.2, 2, 6), rng.normal(0, 1, 6)],
    )


def simulated(robot: SerialManipulator, seed: int, n: int = 1500, noise: float = 0.0):  # type: ignore[no-untyped-def]
    t = np.arange(n) * 0.01
    q, qd, qdd = fourier(t, robot.n_joints, seed)
    tau = robot.inverse_dynamics(q, qd, qdd)
    tau = tau + noise * np.random.default_rng(seed + 1000).normal(size=tau.shape)
    return RobotLog(t, q, tau, qd, qdd, source=f"sim{seed}")


def test_noise_free_recovers_base_parameters(ur5: SerialManipulator) -> None:
    res = identify_robot(ur5, simulated(ur5, 1), cutoff_hz=None, decimate=1, weighting="none")
    true = ur5.base_parameters
    np.testing.assert_allclose(res.estimate, true, rtol=0, atol=1e-8 * max(1, np.abs(true).max()))
    val = validate_robot(res, simulated(ur5, 2))
    assert np.all(val.rel_error < 1e-9)


@pytest.mark.slow
def test_two_sigma_coverage_over_30_seeds(ur5: SerialManipulator) -> None:
    true = ur5.base_parameters
    hits = []
    for seed in range(30):
        log = simulated(ur5, seed, n=400, noise=0.5)
        res = identify_robot(ur5, log, cutoff_hz=None, decimate=1, weighting="none")
        hits.append(np.abs(res.estimate - true) <= 2 * res.std)
    coverage = float(np.mean(hits))
    assert 0.90 <= coverage <= 0.98, coverage


def test_filtered_recipe_on_simulated_log_is_close(ur5: SerialManipulator) -> None:
    # Positions only (derivatives from the low-passed positions), 1 kHz, decimated by 10.
    t = np.arange(8000) * 1e-3
    q, qd, qdd = fourier(t, 6, 3)
    log = RobotLog(t, q, ur5.inverse_dynamics(q, qd, qdd), source="sim")
    res = identify_robot(ur5, log, cutoff_hz=10.0, decimate=10)
    assert np.all(res.identification.rel_error < 1e-3)


def test_bad_logs_are_named(ur5: SerialManipulator) -> None:
    log = simulated(ur5, 0, n=200)
    with pytest.raises(ShapeError, match="6 joints"):
        RobotLog(log.t, log.q[:, :5], log.tau[:, :5], source="five.csv").check_joints(
            ur5.joint_names
        )
    with pytest.raises(ShapeError, match=r"five\.csv has 5 joint columns"):
        identify_robot(ur5, RobotLog(log.t, log.q[:, :5], log.tau[:, :5], source="five.csv"))
    names = list(ur5.joint_names)
    names[2] = "elbow"
    wrong = RobotLog(log.t, log.q, log.tau, joint_names=names, source="named.csv")
    with pytest.raises(ShapeError, match=r"Column 3 of named\.csv is joint 'elbow'"):
        identify_robot(ur5, wrong)
    # A joint that never moves: rank-deficient excitation, named parameters.
    still = log.q.copy()
    still[:, 5] = 0.0
    qd, qdd = log.qd.copy(), log.qdd.copy()
    qd[:, 5] = qdd[:, 5] = 0.0
    frozen = RobotLog(log.t, still, log.tau, qd, qdd, source="frozen")
    with pytest.raises(IdentifiabilityError, match="FV6, FC6"):
        identify_robot(ur5, frozen, cutoff_hz=None, decimate=1)


@pytest.mark.parametrize("method", ["rls", "rlspso"])
def test_recursive_methods_agree_with_ls(ur5: SerialManipulator, method: str) -> None:
    log = simulated(ur5, 7, n=300, noise=0.05)
    ls = identify_robot(ur5, log, cutoff_hz=None, decimate=1)
    pso = {"n_particles": 4, "iters": 2, "n_runs": 1}
    rec = identify_robot(ur5, log, cutoff_hz=None, decimate=1, method=method, P0=1e10, pso=pso)
    assert rec.method == method and rec.history is not None
    tau_ls = validate_robot(ls, log).rel_error
    tau_rec = validate_robot(rec, log).rel_error
    np.testing.assert_allclose(tau_rec, tau_ls, atol=0.02)
