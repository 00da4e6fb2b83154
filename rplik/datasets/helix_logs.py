"""Builders of the shipped helix logs: the reproduction's trajectory, clean and measured.

* ``helix`` — the noise-free reference: the default :func:`rplik.trajectory.helix`
  (1 kHz, 20 s) with tip positions, joint values, their exact derivatives and the
  joint torques/forces of the correct dynamics of the default arm.
* ``helix_noisy`` — the measurements of the reproduction's ``"noisy"`` case at seed 0
  (σ = 0.05 on the tip positions and the joint values), with the exact joint values as
  references (``q{j}_ref_*``).
* ``helix_outliers`` — the same for the ``"outliers"`` case.

The noisy logs are bit for bit (to 12 significant digits) what ``rplik reproduce
--seed 0`` feeds its estimators, because both draw the noise from
:func:`rplik.noise.case_seed` by the case's name.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from rplik.datasets.build import _round12, register_builder
from rplik.manipulator import CylindricalManipulator
from rplik.noise import PAPER_NOISE_CASES, case_seed, measure
from rplik.trajectory import helix

__all__ = ["helix_log", "measured_helix_log"]

_JOINT = ("q1_rad", "q2_m", "q3_m")
_CASES = dict(PAPER_NOISE_CASES)


def _frame(columns: dict[str, np.ndarray], t: np.ndarray, attrs: dict) -> pd.DataFrame:
    df = pd.DataFrame(
        {k: _round12(v) for k, v in columns.items()}, index=pd.Index(_round12(t), name="t_s")
    )
    df.attrs = attrs
    return df


def _attrs(kind: str) -> dict:
    return {
        "robot": "RPP cylindrical arm of the RLSPSO paper, geometry 'paper', Table 1 masses",
        "generator": f"rplik.datasets.helix_logs.{kind}",
        "trajectory": "rplik.trajectory.helix() with its defaults (see rplik.trajectory.HelixSpec)",
    }


def helix_log() -> pd.DataFrame:
    """The noise-free helix of the reproduction with exact derivatives and torques.

    Returns
    -------
    pandas.DataFrame
        Index ``t_s``; columns ``px_m, py_m, pz_m``, ``q1_rad, q2_m, q3_m``, their
        velocities and accelerations, and ``tau1_Nm, f2_N, f3_N`` from the correct dynamics.

    Examples
    --------
    >>> df = helix_log()
    >>> len(df), float(df.index[-1])
    (20001, 20.0)
    """
    arm = CylindricalManipulator()
    traj = helix(arm)
    tau = arm.inverse_dynamics(traj.q, traj.qd, traj.qdd)
    frame = traj.to_frame()
    columns = {c: frame[c].to_numpy() for c in frame.columns}
    columns.update({"tau1_Nm": tau[:, 0], "f2_N": tau[:, 1], "f3_N": tau[:, 2]})
    return _frame(columns, traj.t, _attrs("helix_log"))


def measured_helix_log(case: str, seed: int = 0) -> pd.DataFrame:
    """The measured tip positions and joint values of one noise case of the reproduction.

    Parameters
    ----------
    case : str
        A label of :data:`rplik.noise.PAPER_NOISE_CASES` (e.g. ``"noisy"``).
    seed : int
        The reproduction's seed.

    Returns
    -------
    pandas.DataFrame
        Index ``t_s``; measured ``px_m, py_m, pz_m, q1_rad, q2_m, q3_m`` and the exact
        joint values as ``q1_ref_rad, q2_ref_m, q3_ref_m``.

    Examples
    --------
    >>> df = measured_helix_log("noisy")
    >>> round(float((df["q2_m"] - df["q2_ref_m"]).std()), 2)
    0.05
    """
    spec = _CASES[case]
    traj = helix(CylindricalManipulator())
    noise_seed, _ = case_seed(seed, case).spawn(2)
    p_meas, q_meas = measure(traj.p, traj.q, spec, "both", np.random.default_rng(noise_seed))
    columns = {"px_m": p_meas[:, 0], "py_m": p_meas[:, 1], "pz_m": p_meas[:, 2]}
    columns.update({name: q_meas[:, j] for j, name in enumerate(_JOINT)})
    columns.update({name.replace("_", "_ref_", 1): traj.q[:, j] for j, name in enumerate(_JOINT)})
    attrs = _attrs("measured_helix_log")
    attrs.update({"noise": spec.describe(), "noise_on": "both", "seed": seed, "case": case})
    return _frame(columns, traj.t, attrs)


register_builder(
    "helix",
    """
    The noise-free helical trajectory of the paper's experiment as rplik defines it
    (`rplik.trajectory.helix()` defaults: radius 0.2 m about a vertical axis 0.7 m from the
    base, 3 turns rising 0.3 m in 20 s with 1 s smooth ramps, 1 kHz, 20,001 rows), for the
    default `CylindricalManipulator()`: tip positions, joint values with their exact
    velocities and accelerations, and the joint torque/forces of the correct dynamics.
    `rplik reproduce` reads it by default. Floats rounded to 12 significant digits.
    """,
)(helix_log)

register_builder(
    "helix_noisy",
    """
    The measurements of `rplik reproduce`'s "noisy" case at seed 0 (the paper's Table 4):
    white Gaussian noise of standard deviation 0.05 on the tip positions (m) and on the joint
    values (rad, m), drawn with `rplik.noise.case_seed(0, "noisy")`. The exact joint values are
    kept as the references `q{j}_ref_*`. Floats rounded to 12 significant digits.
    """,
)(lambda: measured_helix_log("noisy"))

register_builder(
    "helix_outliers",
    """
    The measurements of `rplik reproduce`'s "outliers" case at seed 0: the noise of
    `helix_noisy` plus impulses of ±0.5 (10 σ) on 2 % of the samples of each channel, drawn
    with `rplik.noise.case_seed(0, "outliers")`. The exact joint values are kept as the
    references `q{j}_ref_*`. Floats rounded to 12 significant digits.
    """,
)(lambda: measured_helix_log("outliers"))
