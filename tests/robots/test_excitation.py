"""Fourier excitation of a serial robot: within its limits, better conditioned, seeded."""

from __future__ import annotations

import numpy as np
import pytest

from rplik.identification.excitation_serial import design_serial_excitation
from rplik.identification.robot import identify_robot
from rplik.identification.robot_log import RobotLog
from rplik.robots import SerialManipulator


@pytest.mark.slow
def test_ur5_excitation_respects_limits_and_identifies() -> None:
    robot = SerialManipulator.from_urdf(
        "ur5", drive_parameters=np.r_[np.ones(6), np.ones(6), np.zeros(6)]
    )
    kw = {"n_harmonics": 3, "grid_points": 40, "maxiter": 3, "acceleration_limits": 3.0}
    design = design_serial_excitation(robot, seed=1, **kw)
    assert design.condition_number <= design.initial_condition_number
    # The limits are constraints on the design grid; between its points they hold to ~10 %.
    for points, slack in ((40, 1e-6), (1000, 0.1)):
        t = np.arange(points) * design.trajectory.period / points
        q, qd, qdd = design.trajectory.evaluate(t)
        lim = np.clip(robot.joint_limits, -np.pi, np.pi)
        assert np.all(q >= lim[:, 0] - slack) and np.all(q <= lim[:, 1] + slack)
        assert np.all(np.abs(qd) <= robot.velocity_limits * (1 + slack))
        assert np.all(np.abs(qdd) <= 3.0 * (1 + slack))
    again = design_serial_excitation(robot, seed=1, **kw)
    np.testing.assert_array_equal(again.trajectory.a, design.trajectory.a)
    log = RobotLog(t, q, robot.inverse_dynamics(q, qd, qdd), qd, qdd, source="excitation")
    res = identify_robot(robot, log, cutoff_hz=None, decimate=1, weighting="none")
    np.testing.assert_allclose(res.estimate, robot.base_parameters, atol=1e-7)
