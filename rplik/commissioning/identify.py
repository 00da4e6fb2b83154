"""The motor's parameters from its commissioning logs, and the ``motor.json`` they are kept in.

:func:`identify_motor` runs the fits in the order the physics needs them:

1. ``Rs`` from ``dc_injection`` (:func:`~rplik.commissioning.electrical.stator_resistance`);
2. ``(Rs, Ls, Lσ, R'r)`` from the impedances of ``standstill_ac`` and ``no_load`` with the DC
   test's ``Rs`` as a measurement of its own
   (:func:`~rplik.commissioning.electrical.fit_impedance`);
3. the T circuit ``(Lls, Llr, Lm, Rr)`` by the stated leakage convention
   (:func:`~rplik.commissioning.leakage.t_circuit`; the terminals cannot split the leakage);
4. ``B`` from ``speed_steps`` (:func:`~rplik.commissioning.mechanical.friction`);
5. ``J = B τ`` from ``coast_down`` (:func:`~rplik.commissioning.mechanical.inertia`).

Standard deviations are propagated through each step (the T circuit's by the Jacobian of the
convention's map). The result writes ``motor.json``, whose ``parameters`` (``Rs_ohm``,
``Rr_ohm``, ``Lls_H``, ``Llr_H``, ``Lm_H``, ``J_kg_m2``, ``B_N_m_s``) load back as an
:class:`~rplik.drives.InductionMotorParams` with :func:`read_motor_json`.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from rplik._atomic import atomic_write
from rplik.commissioning.electrical import fit_impedance, impedance_samples, stator_resistance
from rplik.commissioning.leakage import leakage_share, t_circuit
from rplik.commissioning.logs import TestLog, check_log, read_test_logs
from rplik.commissioning.mechanical import friction, inertia
from rplik.commissioning.nameplate import Nameplate
from rplik.commissioning.procedures import TEST_NAMES
from rplik.drives import InductionMotorParams, RatedData
from rplik.exceptions import CommissioningError, DataFormatError, ParameterError

__all__ = [
    "MOTOR_JSON_FORMAT",
    "PARAMETER_NAMES",
    "MotorIdentification",
    "identify_motor",
    "read_motor_json",
]

#: The ``format`` entry of a ``motor.json``.
MOTOR_JSON_FORMAT = "rplik motor parameters 1"

#: The identified parameters, in the order of the table, with their
#: :class:`~rplik.drives.InductionMotorParams` field.
PARAMETER_NAMES: dict[str, str] = {
    "Rs_ohm": "Rs",
    "Rr_ohm": "Rr",
    "Lls_H": "Lls",
    "Llr_H": "Llr",
    "Lm_H": "Lm",
    "J_kg_m2": "J",
    "B_N_m_s": "B",
}

_ELECTRICAL = ["dc_injection", "standstill_ac", "no_load"]
_TESTS_USED = {
    "Rs_ohm": _ELECTRICAL,
    "Rr_ohm": _ELECTRICAL,
    "Lls_H": _ELECTRICAL,
    "Llr_H": _ELECTRICAL,
    "Lm_H": _ELECTRICAL,
    "B_N_m_s": ["dc_injection", "speed_steps"],
    "J_kg_m2": ["dc_injection", "speed_steps", "coast_down"],
}


@dataclass(frozen=True)
class MotorIdentification:
    """The identified motor: parameters, standard deviations, tests and convention.

    Attributes
    ----------
    nameplate : Nameplate
        The motor's nameplate (from the logs).
    parameters : dict of str to float
        :data:`PARAMETER_NAMES` in SI units (ohm, H, kg·m², N·m·s/rad).
    std : dict of str to float
        Their standard deviations.
    tests : dict of str to list of str
        The tests each parameter comes from.
    inverse_gamma : dict of str to float
        What the terminals determine whatever the convention: ``Rs_ohm``, ``Ls_H``,
        ``Lsigma_H``, ``LM_H``, ``Rr_referred_ohm``, ``Tr_s``.
    inverse_gamma_std : dict of str to float
        Their standard deviations.
    convention : dict
        The leakage split applied (``stator_share`` and its source).
    diagnostics : dict
        What the fits saw: the impedances, the DC relaxation, the friction torques, the coast.

    Examples
    --------
    >>> from rplik.commissioning import TestSequence, motor_under_test, run_sequence
    >>> m = motor_under_test("Imc112M04")
    >>> result = identify_motor(run_sequence(m, TestSequence.short(), seed=0))
    >>> abs(result.parameters["Rs_ohm"] / m.Rs - 1.0) < 1e-3
    True
    """

    nameplate: Nameplate
    parameters: dict[str, float]
    std: dict[str, float]
    tests: dict[str, list[str]]
    inverse_gamma: dict[str, float]
    inverse_gamma_std: dict[str, float]
    convention: dict[str, Any]
    diagnostics: dict[str, Any] = field(repr=False)

    def to_params(self) -> InductionMotorParams:
        """The identified motor as an :class:`~rplik.drives.InductionMotorParams`."""
        return _params_from(self.nameplate, self.parameters)

    def table(self) -> pd.DataFrame:
        """One row per parameter: value, standard deviation, relative std, tests."""
        rows = [
            {
                "parameter": key,
                "value": self.parameters[key],
                "std": self.std[key],
                "relative_std": self.std[key] / abs(self.parameters[key]),
                "tests": " ".join(self.tests[key]),
            }
            for key in PARAMETER_NAMES
        ]
        return pd.DataFrame(rows).set_index("parameter")

    def to_dict(self) -> dict[str, Any]:
        """The content of ``motor.json`` (plain JSON types)."""
        return {
            "format": MOTOR_JSON_FORMAT,
            "name": self.nameplate.name,
            "parameters": dict(self.parameters),
            "std": dict(self.std),
            "tests": {k: list(v) for k, v in self.tests.items()},
            "inverse_gamma": dict(self.inverse_gamma),
            "inverse_gamma_std": dict(self.inverse_gamma_std),
            "convention": dict(self.convention),
            "nameplate": self.nameplate.to_dict(),
            "diagnostics": self.diagnostics,
        }

    def write(self, folder: str | Path, *, overwrite: bool = False) -> list[Path]:
        """Write ``motor.json`` and ``parameters.csv`` (the table) into ``folder``, atomically.

        Parameters
        ----------
        folder : str or Path
            An existing folder.
        overwrite : bool, optional
            Replace existing files.

        Returns
        -------
        list of Path
            The files written.
        """
        folder = Path(folder)
        text = json.dumps(self.to_dict(), indent=2, allow_nan=False) + "\n"
        out = [atomic_write(folder / "motor.json", text, overwrite=overwrite)]
        table = self.table().to_csv(float_format="%.10g", lineterminator="\n")
        out.append(atomic_write(folder / "parameters.csv", table, overwrite=overwrite))
        return out


def _params_from(plate: Nameplate, values: dict[str, float]) -> InductionMotorParams:
    rated = RatedData(
        I_A=plate.I_rated_A,
        n_rpm=plate.n_rated_rpm,
        T_Nm=plate.rated_power_W / plate.rated_speed,
        note=f"nameplate ({plate.rated_source}); parameters identified by rplik commissioning",
    )
    return InductionMotorParams(
        **{field_: values[key] for key, field_ in PARAMETER_NAMES.items()},
        pole_pairs=plate.pole_pairs,
        V_line_rms=plate.V_line_rms,
        f_Hz=plate.f_Hz,
        name=plate.name,
        rated_power_W=plate.rated_power_W,
        rated=rated,
        source="identified from commissioning logs (rplik motor identify)",
    )


def _t_circuit_with_cov(
    ls: float, lsig: float, rr_ref: float, cov: NDArray[np.float64], share: float
) -> tuple[dict[str, float], dict[str, float]]:
    """The T circuit and its standard deviations (central-difference Jacobian of the map)."""
    x0 = np.array([ls, lsig, rr_ref])
    keys = ("Lls", "Llr", "Lm", "Rr")

    def f(x: NDArray[np.float64]) -> NDArray[np.float64]:
        tc = t_circuit(x[0], x[1], x[2], share)
        return np.array([tc[k] for k in keys])

    jac = np.empty((4, 3))
    for j in range(3):
        h = 1e-6 * x0[j]
        e = np.zeros(3)
        e[j] = h
        jac[:, j] = (f(x0 + e) - f(x0 - e)) / (2.0 * h)
    values = f(x0)
    std = np.sqrt(np.clip(np.diag(jac @ cov @ jac.T), 0.0, None))
    return dict(zip(keys, values.tolist(), strict=True)), dict(zip(keys, std.tolist(), strict=True))


def _as_logs(logs: Any) -> dict[str, TestLog]:
    if isinstance(logs, (str, Path)):
        return read_test_logs(logs)
    if not isinstance(logs, dict):
        raise ParameterError(
            "The 'logs' argument of identify_motor must be a folder or a mapping of test name "
            f"to log. Got {type(logs).__name__} instead."
        )
    out = {}
    for name, log in logs.items():
        out[name] = log if isinstance(log, TestLog) else check_log(log, name)
    return out


def _require(logs: dict[str, TestLog], name: str) -> TestLog:
    if name not in logs:
        signal = "qm1_rad" if name == "coast_down" else "ia1_A"
        raise CommissioningError(
            f"test {name!r} is missing: the identification needs all of {list(TEST_NAMES)} "
            f"(have {list(logs)}).",
            test=name,
            signal=signal,
        )
    return logs[name]


def _convention_record(convention: str | float, share: float) -> dict[str, Any]:
    if isinstance(convention, str):
        source = f"IEEE Std 112 empirical split for NEMA design {convention}"
    else:
        source = "stated by the user"
    return {
        "leakage": "stator share Lls / (Lls + Llr) of the leakage",
        "stator_share": share,
        "source": source,
        "design": convention if isinstance(convention, str) else None,
        "note": "the terminal tests determine Ls, Lsigma, R'r (the inverse-Gamma circuit); "
        "the split of the leakage between stator and rotor is this convention",
    }


def identify_motor(
    logs: Any,
    *,
    convention: str | float = "A",
    max_relative_std: float = 0.05,
) -> MotorIdentification:
    """Identify ``Rs, Rr, Lls, Llr, Lm, J, B`` from the five commissioning logs.

    Parameters
    ----------
    logs : str, Path or dict
        A folder of logs (``rplik motor test --out``), or a mapping of test name to a log
        (a DataFrame from :func:`~rplik.commissioning.run_sequence` or a checked
        :class:`~rplik.commissioning.TestLog`).
    convention : str or float, optional
        The leakage split: a NEMA design class of :data:`~rplik.commissioning.LEAKAGE_SPLITS`
        (default ``"A"``: half and half) or a stator share in (0, 1).
    max_relative_std : float, optional
        A parameter whose relative standard deviation exceeds this is refused as not excited
        by its test (default 5 %).

    Returns
    -------
    MotorIdentification

    Raises
    ------
    CommissioningError
        For a missing test or signal, a current beyond the rating, or a test too short to
        excite its parameter; the message names the test and the signal.

    Examples
    --------
    >>> from rplik.commissioning import TestSequence, motor_under_test, run_sequence
    >>> m = motor_under_test("IM_5HP_400V_50Hz")
    >>> result = identify_motor(run_sequence(m, TestSequence.short(), seed=1))
    >>> round(result.parameters["Lm_H"] / m.Lm, 3), result.tests["J_kg_m2"][-1]
    (1.0, 'coast_down')
    """
    share = leakage_share(convention)
    checked = _as_logs(logs)
    dc = stator_resistance(_require(checked, "dc_injection"), max_relative_std)
    samples = impedance_samples({k: _require(checked, k) for k in ("standstill_ac", "no_load")})
    imp = fit_impedance(samples, dc.Rs, dc.Rs_std)
    rs, rs_std = imp.Rs, float(imp.std[0])
    tc, tc_std = _t_circuit_with_cov(imp.Ls, imp.Lsigma, imp.Rr_referred, imp.cov[1:, 1:], share)
    fr = friction(_require(checked, "speed_steps"), rs, max_relative_std)
    jn = inertia(_require(checked, "coast_down"), fr.B, fr.B_std, max_relative_std)
    plate = checked["dc_injection"].nameplate
    parameters = {
        "Rs_ohm": rs,
        "Rr_ohm": tc["Rr"],
        "Lls_H": tc["Lls"],
        "Llr_H": tc["Llr"],
        "Lm_H": tc["Lm"],
        "J_kg_m2": jn.J,
        "B_N_m_s": fr.B,
    }
    std = {
        "Rs_ohm": rs_std,
        "Rr_ohm": tc_std["Rr"],
        "Lls_H": tc_std["Lls"],
        "Llr_H": tc_std["Llr"],
        "Lm_H": tc_std["Lm"],
        "J_kg_m2": jn.J_std,
        "B_N_m_s": fr.B_std,
    }
    lM = imp.Ls - imp.Lsigma
    grad_lm = np.array([1.0, -1.0, 0.0])
    var_lm = float(grad_lm @ imp.cov[1:, 1:] @ grad_lm)
    tr = lM / imp.Rr_referred
    grad_tr = np.array([1.0 / imp.Rr_referred, -1.0 / imp.Rr_referred, -tr / imp.Rr_referred])
    inverse_gamma = {
        "Rs_ohm": rs,
        "Ls_H": imp.Ls,
        "Lsigma_H": imp.Lsigma,
        "LM_H": lM,
        "Rr_referred_ohm": imp.Rr_referred,
        "Tr_s": tr,
    }
    inverse_gamma_std = {
        "Rs_ohm": rs_std,
        "Ls_H": float(imp.std[1]),
        "Lsigma_H": float(imp.std[2]),
        "LM_H": math.sqrt(max(var_lm, 0.0)),
        "Rr_referred_ohm": float(imp.std[3]),
        "Tr_s": math.sqrt(max(float(grad_tr @ imp.cov[1:, 1:] @ grad_tr), 0.0)),
    }
    diagnostics = {
        "dc_injection": {
            "Rs_ohm": dc.Rs,
            "Rs_std_ohm": dc.Rs_std,
            "relaxation_s": dc.tau,
            "levels_A": dc.levels_A,
        },
        "impedances": [
            {
                "test": smp.test,
                "omega_rad_s": smp.omega,
                "slip": smp.slip,
                "Z_real_ohm": smp.Z.real,
                "Z_imag_ohm": smp.Z.imag,
                "current_A": smp.current_A,
            }
            for smp in imp.samples
        ],
        "impedance_chi2": imp.chi2,
        "impedance_dof": 2 * len(imp.samples) - 3,
        "speed_steps": {"speeds_rad_s": fr.speeds, "torques_Nm": fr.torques},
        "coast_down": {"tau_s": jn.tau, "tau_std_s": jn.tau_std, "speed_drop": jn.speed_drop},
        "sources": {name: log.source for name, log in checked.items()},
    }
    return MotorIdentification(
        nameplate=plate,
        parameters=parameters,
        std=std,
        tests={k: list(v) for k, v in _TESTS_USED.items()},
        inverse_gamma=inverse_gamma,
        inverse_gamma_std=inverse_gamma_std,
        convention=_convention_record(convention, share),
        diagnostics=diagnostics,
    )


def read_motor_json(path: str | Path) -> InductionMotorParams:
    """Load a ``motor.json`` (``rplik motor identify``) as an ``InductionMotorParams``.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    InductionMotorParams
        The identified machine, accepted by :func:`rplik.drives.foc_drive`,
        :func:`rplik.drives.induction_motor` and :class:`rplik.ctrl.JointDrives`.

    Raises
    ------
    DataFormatError
        If the file is not JSON, is not a ``motor.json``, or a parameter is missing or not a
        positive number.

    Examples
    --------
    >>> import tempfile
    >>> from rplik.commissioning import TestSequence, motor_under_test, run_sequence
    >>> folder = Path(tempfile.mkdtemp())
    >>> logs = run_sequence(motor_under_test("Imc112M04"), TestSequence.short(), seed=0)
    >>> _ = identify_motor(logs).write(folder)
    >>> m = read_motor_json(folder / "motor.json")
    >>> m.name, m.pole_pairs
    ('Imc112M04', 2)
    """
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise DataFormatError(f"{path}: not a readable JSON file ({exc})") from exc
    if not isinstance(data, dict) or data.get("format") != MOTOR_JSON_FORMAT:
        raise DataFormatError(
            f"{path}: not a motor.json (its 'format' must be {MOTOR_JSON_FORMAT!r})"
        )
    params = data.get("parameters")
    if not isinstance(params, dict):
        raise DataFormatError(f"{path}: 'parameters' must be a mapping")
    problems = []
    for key in PARAMETER_NAMES:
        value = params.get(key)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
            problems.append(f"{path}: parameters.{key} must be a positive number, got {value!r}")
    if problems:
        raise DataFormatError(f"{path}: invalid parameters", problems)
    plate = Nameplate.from_dict(data.get("nameplate"), f"{path}: nameplate")
    return _params_from(plate, {k: float(params[k]) for k in PARAMETER_NAMES})
