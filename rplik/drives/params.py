"""Parameter sets of three-phase squirrel-cage induction motors.

The per-phase T-equivalent circuit (star connection): stator resistance ``Rs``, rotor
resistance ``Rr`` (referred to the stator), stator and rotor leakage inductances ``Lls``,
``Llr`` and the magnetising inductance ``Lm``; rotor inertia ``J`` and ``pole_pairs``.
The sets shipped in ``rplik/drives/data/induction_motors.json`` come from two public
sources (each record keeps its ``source`` and ``licence``):

* 14 catalogue presets (5-200 hp, 400 V/50 Hz and 460 V/60 Hz) that the Modelica Buildings
  library took from MATLAB's asynchronous-machine presets (no rated speed/current/torque);
* two complete records by A. Haumer (4 kW frame 112M and 7.5 kW frame 132M, 400 V Y, 50 Hz)
  with rated data.  Their resistances are given at 20 degC, the rated data hold at the
  95 degC operating temperature: use :meth:`InductionMotorParams.at_temperature`.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from typing import Any

from rplik._validation import check_choice, check_in_interval, check_int, check_positive
from rplik.exceptions import ParameterError

__all__ = ["InductionMotorParams", "RatedData", "list_motors", "load_motor", "resistances_at"]

_OWNER = "InductionMotorParams"


@dataclass(frozen=True)
class RatedData:
    """Rated (nameplate) data of a motor record.

    Parameters
    ----------
    I_A : float
        Rated stator current, rms per phase, A.
    n_rpm : float
        Rated speed, rev/min.
    T_Nm : float
        Rated shaft torque, N·m.
    P_friction_W, P_core_W, P_stray_W : float
        Friction, core and stray-load loss powers at the rated point, W.
    operating_temperature_C : float
        Winding temperature at which the rated data hold, degC.
    alpha20_stator_per_K, alpha20_rotor_per_K : float
        Linear temperature coefficients of the stator and rotor resistances at 20 degC, 1/K.
    note : str
        Free-text remark of the record (materials, where the values were read).

    Examples
    --------
    >>> rated = load_motor("Imc112M04").rated
    >>> rated.I_A, rated.T_Nm, rated.operating_temperature_C  # A, N·m, degC
    (8.493, 26.682, 95.0)
    """

    I_A: float
    n_rpm: float
    T_Nm: float
    P_friction_W: float = 0.0
    P_core_W: float = 0.0
    P_stray_W: float = 0.0
    operating_temperature_C: float = 20.0
    alpha20_stator_per_K: float = 0.0
    alpha20_rotor_per_K: float = 0.0
    note: str = ""


@dataclass(frozen=True)
class InductionMotorParams:
    """Per-phase equivalent-circuit parameters of a squirrel-cage induction motor.

    Parameters
    ----------
    Rs, Rr : float
        Stator and rotor (stator-referred) resistance per phase, ohm; > 0.
    Lls, Llr : float
        Stator and rotor leakage inductance per phase, H; > 0.
    Lm : float
        Magnetising (mutual) inductance per phase, H; > 0.
    J : float
        Rotor moment of inertia, kg·m²; > 0.
    pole_pairs : int
        Number of pole PAIRS p (a 4-pole machine has p = 2).
    V_line_rms : float
        Rated line-to-line rms voltage, V.
    f_Hz : float
        Rated supply frequency, Hz.
    B : float, optional
        Viscous friction of the rotor, N·m·s/rad; >= 0.
    name : str, optional
        Record name.
    rated_power_W : float, optional
        Rated mechanical output, W (0 when unknown).
    resistance_temperature_C : float or None, optional
        Temperature at which ``Rs`` and ``Rr`` hold, degC (None when the source does not say).
    rated : RatedData or None, optional
        Rated data, when the source gives them.
    source, licence : str, optional
        Where the numbers come from and under which licence.

    Raises
    ------
    ParameterError
        For a non-positive resistance, inductance, inertia, voltage or frequency, a
        non-integer or non-positive number of pole pairs, or a negative friction.

    Examples
    --------
    >>> from rplik.drives import load_motor
    >>> m = load_motor("Imc112M04", temperature_C=95.0)
    >>> m.pole_pairs, round(m.synchronous_speed, 3)
    (2, 157.08)
    """

    Rs: float
    Rr: float
    Lls: float
    Llr: float
    Lm: float
    J: float
    pole_pairs: int
    V_line_rms: float
    f_Hz: float
    B: float = 0.0
    name: str = "custom"
    rated_power_W: float = 0.0
    resistance_temperature_C: float | None = None
    rated: RatedData | None = field(default=None, compare=False)
    source: str = ""
    licence: str = ""

    def __post_init__(self) -> None:
        for key in ("Rs", "Rr", "Lls", "Llr", "Lm", "J", "V_line_rms", "f_Hz"):
            object.__setattr__(self, key, check_positive(getattr(self, key), key, _OWNER))
        object.__setattr__(self, "B", check_positive(self.B, "B", _OWNER, strict=False))
        p = self.pole_pairs
        check_int(p, "pole_pairs", _OWNER, minimum=1)  # pole PAIRS, not poles

    # --- derived quantities -------------------------------------------------
    @property
    def Ls(self) -> float:
        """Stator self inductance ``Lls + Lm``, H."""
        return self.Lls + self.Lm

    @property
    def Lr(self) -> float:
        """Rotor self inductance ``Llr + Lm``, H."""
        return self.Llr + self.Lm

    @property
    def sigma(self) -> float:
        """Total leakage factor ``1 - Lm² / (Ls Lr)``, dimensionless, in (0, 1)."""
        return 1.0 - self.Lm**2 / (self.Ls * self.Lr)

    @property
    def omega_s(self) -> float:
        """Rated electrical supply angular frequency ``2 π f``, rad/s."""
        return 2.0 * math.pi * self.f_Hz

    @property
    def synchronous_speed(self) -> float:
        """Synchronous mechanical speed at rated frequency, rad/s."""
        return self.omega_s / self.pole_pairs

    @property
    def V_phase_peak(self) -> float:
        """Peak phase voltage ``sqrt(2/3) V_line_rms``, V (the dq amplitude)."""
        return math.sqrt(2.0 / 3.0) * self.V_line_rms

    @property
    def rated_slip(self) -> float:
        """Rated slip ``1 - n_rated / n_sync``, dimensionless (needs rated data)."""
        if self.rated is None:
            raise ParameterError(f"Motor {self.name!r} has no rated data; its slip is unknown.")
        return 1.0 - self.rated.n_rpm * 2.0 * math.pi / 60.0 / self.synchronous_speed

    # --- constructors / variants -------------------------------------------
    @classmethod
    def from_self_inductances(cls, *, Ls: float, Lr: float, Lm: float, **kwargs: Any):
        """Build from self inductances ``Ls``, ``Lr`` and ``Lm`` (H), as catalogues give them.

        Raises
        ------
        ParameterError
            If ``Ls <= Lm`` or ``Lr <= Lm`` (inconsistent inductances: the leakage would be
            zero or negative and the machine's inductance matrix singular or indefinite).

        Examples
        --------
        >>> m = InductionMotorParams.from_self_inductances(
        ...     Ls=0.178, Lr=0.178, Lm=0.172, Rs=1.4, Rr=1.4, J=0.013,
        ...     pole_pairs=2, V_line_rms=400.0, f_Hz=50.0)
        >>> round(m.Lls, 6)
        0.006
        """
        for key, val in (("Ls", Ls), ("Lr", Lr), ("Lm", Lm)):
            check_positive(val, key, _OWNER)
        if not Ls > Lm or not Lr > Lm:
            raise ParameterError(
                f"Inconsistent inductances for {_OWNER}: the self inductances must exceed the "
                f"mutual one (Ls > Lm and Lr > Lm). Got Ls={Ls!r}, Lr={Lr!r}, Lm={Lm!r} instead."
            )
        return cls(Lls=Ls - Lm, Llr=Lr - Lm, Lm=Lm, **kwargs)

    def at_temperature(self, temperature_C: float) -> InductionMotorParams:
        """Return a copy with ``Rs`` and ``Rr`` raised to ``temperature_C`` (degC).

        ``R(T) = R(Tref) (1 + α20 (T - 20)) / (1 + α20 (Tref - 20))``.

        Raises
        ------
        ParameterError
            If the record has no reference temperature or no temperature coefficients.

        Examples
        --------
        >>> m = load_motor("Imc112M04")
        >>> round(m.at_temperature(95.0).Rs / m.Rs, 4)
        1.294
        """
        t = check_in_interval(temperature_C, "temperature_C", -60.0, 250.0, _OWNER)
        rs, rr = resistances_at(self, t)
        return dataclasses.replace(self, Rs=rs, Rr=rr, resistance_temperature_C=t)


def resistances_at(params: InductionMotorParams, temperature_C: float) -> tuple[float, float]:
    """Stator and rotor resistances at winding temperature ``temperature_C``, ohm (unchecked).

    The one place of the law ``R(T) = R(Tref) (1 + α20 (T - 20)) / (1 + α20 (Tref - 20))``:
    :meth:`InductionMotorParams.at_temperature` and the thermal input of
    :func:`rplik.drives.induction_motor` both use it.

    Parameters
    ----------
    params : InductionMotorParams
        A record with a resistance temperature and temperature coefficients.
    temperature_C : float
        Winding temperature, degC (not range-checked: the inner loops call this).

    Returns
    -------
    Rs, Rr : float
        Resistances at ``temperature_C``, ohm.

    Raises
    ------
    ParameterError
        If the record has no reference temperature or no temperature coefficients.

    Examples
    --------
    >>> m = load_motor("Imc112M04")
    >>> rs, rr = resistances_at(m, 95.0)
    >>> round(rs / m.Rs, 4), round(rr / m.Rr, 4)
    (1.294, 1.3)
    """
    if params.resistance_temperature_C is None or params.rated is None:
        raise ParameterError(
            f"Motor {params.name!r} does not state its resistance temperature or temperature "
            "coefficients; it cannot be moved to another temperature."
        )
    a_s, a_r = params.rated.alpha20_stator_per_K, params.rated.alpha20_rotor_per_K
    t, t0 = temperature_C, params.resistance_temperature_C
    rs = params.Rs * (1 + a_s * (t - 20.0)) / (1 + a_s * (t0 - 20.0))
    rr = params.Rr * (1 + a_r * (t - 20.0)) / (1 + a_r * (t0 - 20.0))
    return rs, rr


@lru_cache(maxsize=1)
def _records() -> dict[str, dict[str, Any]]:
    text = resources.files("rplik.drives").joinpath("data/induction_motors.json").read_text()
    return {rec["name"]: rec for rec in json.loads(text)["motors"]}


def list_motors() -> list[str]:
    """Names of the motor parameter sets shipped with rplik.

    Returns
    -------
    list of str
        Sorted names, each accepted by :func:`load_motor`.

    Examples
    --------
    >>> "Imc112M04" in list_motors()
    True
    """
    return sorted(_records())


def load_motor(name: str, temperature_C: float | None = None) -> InductionMotorParams:
    """Load a shipped motor parameter set.

    Parameters
    ----------
    name : str
        One of :func:`list_motors` (e.g. ``"Imc112M04"``, ``"IM_5HP_400V_50Hz"``).
    temperature_C : float, optional
        Move the resistances to this winding temperature, degC (only for records with
        temperature data; the Haumer records are stored at 20 degC, rated at 95 degC).

    Returns
    -------
    InductionMotorParams

    Raises
    ------
    ParameterError
        For an unknown name.

    Examples
    --------
    >>> load_motor("IM_10HP_400V_50Hz").Lm
    0.1241
    """
    recs = _records()
    check_choice(name, "name", sorted(recs), "load_motor")
    rec = dict(recs[name])
    rated = rec.pop("rated")
    rec.pop("catalogue", None)
    params = InductionMotorParams(rated=RatedData(**rated) if rated else None, **rec)
    if temperature_C is not None:
        params = params.at_temperature(temperature_C)
    return params
