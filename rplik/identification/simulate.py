"""Synthetic identification logs of the RPP arm: known parameters, exact motion, seeded noise."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rplik._validation import as_finite_array, check_positive
from rplik.exceptions import ParameterError
from rplik.identification.excitation import FourierTrajectory
from rplik.manipulator import CylindricalManipulator

__all__ = ["simulate_rpp_log"]


def simulate_rpp_log(
    arm: CylindricalManipulator,
    trajectory: FourierTrajectory,
    *,
    duration: float,
    rate_hz: float = 100.0,
    effort_noise_std: ArrayLike = (0.0, 0.0, 0.0),
    offsets: ArrayLike = (0.0, 0.0, 0.0),
    arm_after: CylindricalManipulator | None = None,
    switch_time: float | None = None,
    seed: int = 0,
) -> Any:
    """A log of the arm following ``trajectory``, efforts from its inverse dynamics.

    Parameters
    ----------
    arm : CylindricalManipulator
        The "true" arm.
    trajectory : FourierTrajectory
        Joint motion (evaluated exactly, so ``q``, ``qd``, ``qdd`` are consistent).
    duration : float
        Length of the log, s.
    rate_hz : float, default 100
        Sample rate, Hz.
    effort_noise_std : array_like (3,)
        Standard deviation of white Gaussian noise added to the efforts (N·m, N, N).
    offsets : array_like (3,)
        Constant effort offsets added (N·m, N, N).
    arm_after : CylindricalManipulator, optional
        A second arm whose dynamics apply from ``switch_time`` on (e.g. a payload change).
    switch_time : float, optional
        When ``arm_after`` takes over, s.
    seed : int, default 0
        Seed of the noise.

    Returns
    -------
    pandas.DataFrame
        Index ``t_s``; columns ``q1_rad, q2_m, q3_m, qd1_rad_s, qd2_m_s, qd3_m_s, qdd1_rad_s2,
        qdd2_m_s2, qdd3_m_s2, tau1_Nm, f2_N, f3_N``; ``attrs`` holds the true base parameters.

    Examples
    --------
    >>> from rplik.identification import design_excitation
    >>> arm = CylindricalManipulator()
    >>> df = simulate_rpp_log(arm, design_excitation(arm, maxiter=1).trajectory, duration=1.0)
    >>> df.shape
    (100, 12)
    """
    import pandas as pd

    owner = "simulate_rpp_log"
    duration = check_positive(duration, "duration", owner)
    rate_hz = check_positive(rate_hz, "rate_hz", owner)
    std = as_finite_array(effort_noise_std, "effort_noise_std", (3,), owner)
    off = as_finite_array(offsets, "offsets", (3,), owner)
    if np.any(std < 0):
        raise ParameterError(f"The 'effort_noise_std' parameter of {owner} must be >= 0.")
    if (arm_after is None) != (switch_time is None):
        raise ParameterError(f"{owner} needs both 'arm_after' and 'switch_time', or neither.")
    t = np.arange(round(duration * rate_hz)) / rate_hz
    q, qd, qdd = trajectory.evaluate(t)
    tau = arm.inverse_dynamics(q, qd, qdd)
    if arm_after is not None:
        late = t >= float(switch_time)  # type: ignore[arg-type]
        tau[late] = arm_after.inverse_dynamics(q[late], qd[late], qdd[late])
    rng = np.random.default_rng(seed)
    tau = tau + off + rng.normal(size=tau.shape) * std
    cols = {}
    for j, pu in enumerate(("rad", "m", "m")):
        cols[f"q{j + 1}_{pu}"] = q[:, j]
    for j, pu in enumerate(("rad", "m", "m")):
        cols[f"qd{j + 1}_{pu}_s"] = qd[:, j]
    for j, pu in enumerate(("rad", "m", "m")):
        cols[f"qdd{j + 1}_{pu}_s2"] = qdd[:, j]
    cols.update({"tau1_Nm": tau[:, 0], "f2_N": tau[:, 1], "f3_N": tau[:, 2]})
    df = pd.DataFrame(cols, index=pd.Index(t, name="t_s"))
    df.attrs["simulation"] = {
        "robot": "rplik RPP arm (simulated)",
        "base_parameters": dict(
            zip(arm.base_parameter_names, arm.base_parameters.tolist(), strict=True)
        ),
        "offsets": off.tolist(),
        "effort_noise_std": std.tolist(),
        "seed": int(seed),
    }
    return df
