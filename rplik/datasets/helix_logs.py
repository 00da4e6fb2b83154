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

__all__ = ["closed_loop_log", "helix_log", "measured_helix_log"]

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


#: Sensor noise of the shipped closed-loop logs: N·m on joint 1, N on joints 2-3, A.
CLOSED_LOOP_TORQUE_NOISE = (0.2, 1.0, 0.5)
CLOSED_LOOP_CURRENT_NOISE = 0.01


def closed_loop_log(reference: str) -> pd.DataFrame:
    """An encoder log of the arm and its induction-motor drives in closed loop.

    Computed-torque feedforward plus PD (:func:`rplik.simulate.simulate`, reduced
    drives, 8192-count motor encoders) following ``reference``: ``"helix"`` (the
    reproduction's helix) or ``"excitation"`` (the Fourier excitation of
    :func:`rplik.identification.design_excitation` with seed 0, two periods).
    White sensor noise on the logged torques/forces and currents, seed 0.

    Returns
    -------
    pandas.DataFrame
        The simulation's log (:meth:`rplik.simulate.SimulationResult.to_frame`), floats
        rounded to 12 significant digits.

    Examples
    --------
    >>> df = closed_loop_log("helix")
    >>> [c for c in df.columns if c.startswith("enc")]
    ['enc1_counts', 'enc2_counts', 'enc3_counts']
    """
    from rplik.simulate import SensorNoise, simulate

    arm = CylindricalManipulator()
    if reference == "helix":
        traj = helix(arm)
        t, q, qd, qdd = traj.t, traj.q, traj.qd, traj.qdd
    elif reference == "excitation":
        from rplik.identification import design_excitation

        fourier = design_excitation(arm, seed=0).trajectory
        t = np.linspace(0.0, 2 * fourier.period, round(2 * fourier.period * 1000) + 1)
        q, qd, qdd = fourier.evaluate(t)
    else:
        raise ValueError(f"unknown reference {reference!r}")
    noise = SensorNoise(torque=CLOSED_LOOP_TORQUE_NOISE, current=CLOSED_LOOP_CURRENT_NOISE)
    result = simulate(t, q, qd, qdd, arm=arm, controller="ff+pd", noise=noise, seed=0)
    frame = result.to_frame()
    rounded = {
        c: (frame[c].to_numpy() if c.startswith("enc") else _round12(frame[c].to_numpy()))
        for c in frame.columns
    }
    df = pd.DataFrame(rounded, index=pd.Index(_round12(frame.index.to_numpy()), name="t_s"))
    df.attrs = dict(frame.attrs)
    df.attrs["generator"] = f"rplik.datasets.helix_logs.closed_loop_log({reference!r})"
    return df


_CLOSED_LOOP_TEXT = """
    The default arm with its three induction-motor drives (reduced drive model, 4 kW motors,
    50:1 gear on joint 1, 50 mm/rev ball screws on joints 2-3; see docs/drives.md) in closed
    loop with computed-torque feedforward plus PD, made by `rplik.simulate.simulate(...,
    controller="ff+pd", seed=0)`. Positions are 8192-count motor-encoder readings (the loader
    adds `q1_rad, q2_m, q3_m`); torques/forces carry white noise of 0.2 N·m, 1 N, 0.5 N and the
    q-axis currents 0.01 A; the position references are kept as `q{j}_ref_*`.
    """

register_builder(
    "helix_closed_loop",
    "Closed-loop log of the reproduction's helix (20 s, 1 kHz). " + _CLOSED_LOOP_TEXT,
)(lambda: closed_loop_log("helix"))

register_builder(
    "excitation_closed_loop",
    "Closed-loop log of an identification excitation: the Fourier trajectory of "
    "`rplik.identification.design_excitation(seed=0)`, two 10 s periods at 1 kHz. "
    + _CLOSED_LOOP_TEXT,
)(lambda: closed_loop_log("excitation"))
