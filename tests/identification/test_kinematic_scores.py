"""identify_kinematics reports the RLS R² (one-step-ahead) and the final fit under its own name."""

from __future__ import annotations

import numpy as np
import pytest

from rplik.filters import RecursiveLeastSquares
from rplik.identification import identify_kinematics
from rplik.manipulator import CylindricalManipulator
from rplik.metrics import r2_score, rmse


@pytest.fixture
def log(rng):
    arm = CylindricalManipulator()
    t = np.linspace(0.0, 4.0 * np.pi, 400)
    q = np.column_stack([np.sin(t), 0.3 + 0.1 * np.cos(t), 0.35 + 0.1 * np.sin(2 * t)])
    return arm, arm.fkine(q), q + 1e-3 * rng.normal(size=q.shape)


def test_rls_r2_scores_the_one_step_ahead_predictions(log):
    arm, p, q = log
    res = identify_kinematics(p, q, method="rls", P0=10.0, arm=arm)
    H = np.column_stack([p, np.ones(len(p))])  # the affine regressor
    rls = RecursiveLeastSquares(4, 3, P0=10.0, shared_regressor=True)
    ahead = rls.batch_filter(q, H).z_pred
    np.testing.assert_array_equal(res.r2, r2_score(q, ahead))
    np.testing.assert_array_equal(res.rmse, rmse(q, ahead))
    np.testing.assert_array_equal(res.r2_final, r2_score(q, H @ res.theta))
    assert np.all(res.r2 < res.r2_final)  # the start-up transient counts in the RLS R²
    np.testing.assert_array_equal(res.validate(p, q)[0], res.r2_final)


def test_ls_has_one_r2_and_a_still_joint_gives_nan(log):
    arm, p, q = log
    res = identify_kinematics(p, q, method="ls", arm=arm)
    np.testing.assert_array_equal(res.r2, res.r2_final)
    q_still = q.copy()
    q_still[:, 1] = 0.5  # exactly representable, so its spread is exactly 0
    r2, _ = res.validate(p, q_still)
    assert np.isnan(r2[1]) and np.all(np.isfinite(r2[[0, 2]]))
