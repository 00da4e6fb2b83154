"""How well commissioning identifies a motor: the truth it is held to, and the sweep.

* :func:`~rplik.commissioning.truth_under_convention` -- the truth a result is held to;
* :func:`torque_speed_error` -- the identified and the true machine's steady-state torque over
  the whole slip range, by the equivalent circuit;
* :func:`accuracy_study` -- every shipped set, simulated once (:func:`simulate_tests`) and
  measured with several noise seeds, each identified: one row per set, seed and parameter.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable

import numpy as np
import pandas as pd

from rplik.commissioning.identify import PARAMETER_NAMES, identify_motor
from rplik.commissioning.leakage import truth_under_convention
from rplik.commissioning.nameplate import motor_under_test, nameplate_of
from rplik.commissioning.procedures import TestSequence
from rplik.commissioning.simulation import simulate_tests
from rplik.drives import InductionMotorParams, list_motors
from rplik.drives.motor import equivalent_circuit

__all__ = ["accuracy_study", "torque_speed_error"]


def torque_speed_error(
    true: InductionMotorParams, identified: InductionMotorParams, n: int = 400
) -> dict[str, float]:
    """The identified machine's steady-state torque-speed curve against the true one.

    Both on the true rated supply, by :func:`rplik.drives.equivalent_circuit`, at ``n`` slips
    spaced logarithmically from a tenth of the rated slip to standstill (1); the shaft torque
    is ``T_e - B ω_m``.

    Parameters
    ----------
    true, identified : InductionMotorParams
        The machines.
    n : int, optional
        Number of slips.

    Returns
    -------
    dict
        ``max_relative_torque_error`` (of ``T_e``), ``max_shaft_error_over_rated`` (shaft
        torque error over the rated torque), ``max_relative_current_error`` (stator current)
        and ``pull_out_error`` (relative error of the largest torque).

    Examples
    --------
    >>> from rplik.drives import load_motor
    >>> m = load_motor("Imc112M04")
    >>> torque_speed_error(m, m)["max_relative_torque_error"]
    0.0
    """
    plate = nameplate_of(true)
    s_rated = 1.0 - plate.rated_speed / plate.synchronous_speed
    slips = np.geomspace(0.1 * s_rated, 1.0, n)
    t_rated = plate.rated_power_W / plate.rated_speed

    def curve(m: InductionMotorParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        ec = [equivalent_circuit(m, s, true.V_line_rms, true.f_Hz) for s in slips]
        t_e = np.array([e["T_e"] for e in ec])
        w = np.array([e["omega_m"] for e in ec])
        return t_e, t_e - m.B * w, np.array([e["I_s_rms"] for e in ec])

    te_t, sh_t, i_t = curve(true)
    te_i, sh_i, i_i = curve(identified)
    return {
        "max_relative_torque_error": float(np.max(np.abs(te_i / te_t - 1.0))),
        "max_shaft_error_over_rated": float(np.max(np.abs(sh_i - sh_t)) / t_rated),
        "max_relative_current_error": float(np.max(np.abs(i_i / i_t - 1.0))),
        "pull_out_error": float(te_i.max() / te_t.max() - 1.0),
    }


def accuracy_study(
    motors: Iterable[str] | None = None,
    seeds: Iterable[int] = range(10),
    *,
    sequence: TestSequence | None = None,
    convention: str | float = "A",
) -> pd.DataFrame:
    """Identify every set from its simulated tests under several noise seeds.

    Parameters
    ----------
    motors : iterable of str, optional
        Shipped sets (default all 16), each with its stated friction
        (:func:`~rplik.commissioning.motor_under_test`).
    seeds : iterable of int, optional
        Noise seeds (default 0-9); one simulation per set serves them all.
    sequence : TestSequence, optional
        The tests' settings.
    convention : str or float, optional
        The leakage split.

    Returns
    -------
    pandas.DataFrame
        One row per set, seed and parameter: ``identified``, ``true`` (under the convention),
        ``error`` (relative), ``relative_std``, ``z`` (error over std), and per set and seed
        the ``torque_error`` of :func:`torque_speed_error` (100 slips) and the ``identify_s``
        it took.

    Examples
    --------
    >>> df = accuracy_study(["Imc112M04"], [0], sequence=TestSequence.short())
    >>> bool((df["error"].abs() < 0.01).all()), len(df)
    (True, 7)
    """
    rows = []
    for name in list_motors() if motors is None else list(motors):
        params = motor_under_test(name)
        truth = truth_under_convention(params, convention)
        sim = simulate_tests(params, sequence)
        for seed in seeds:
            logs = sim.logs(seed)
            t0 = time.process_time()
            result = identify_motor(logs, convention=convention)
            elapsed = time.process_time() - t0
            ts = torque_speed_error(params, result.to_params(), n=100)
            for key in PARAMETER_NAMES:
                value, true, std = result.parameters[key], truth[key], result.std[key]
                rows.append(
                    {
                        "motor": name,
                        "seed": seed,
                        "parameter": key,
                        "identified": value,
                        "true": true,
                        "error": value / true - 1.0,
                        "relative_std": std / abs(value),
                        "z": (value - true) / std if std > 0.0 else math.inf,
                        "torque_error": ts["max_relative_torque_error"],
                        "identify_s": elapsed,
                    }
                )
    return pd.DataFrame(rows)
