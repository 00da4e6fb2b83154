"""What a drive knows of a motor before commissioning: its nameplate, and the stated friction.

A drive is told the rated power, voltage, frequency, current and speed and the number of poles;
the equivalent-circuit parameters are what commissioning finds. Two of rplik's 16 shipped
records (``Imc112M04``, ``Imc132M04``) carry a rated point; the 14 catalogue presets do not, so
their rated current and speed are taken from the equivalent circuit at the rated output (the
slip at which ``T_e ω_m`` equals the rated power), a stated convention.

No shipped record states a rotor friction ``B``. :func:`stated_friction` gives one: the record's
own friction loss at rated speed where it has one (``B = P_friction / ω_rated²``, as
:func:`rplik.ctrl.default_drives` does), else a friction-and-windage loss of 1 % of the rated
output at rated speed (typical of four-pole machines of 4-150 kW).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import brentq

from rplik._validation import check_in_interval, check_int, check_positive
from rplik.drives import InductionMotorParams, load_motor
from rplik.exceptions import DataFormatError, ParameterError

__all__ = [
    "FRICTION_LOSS_SHARE",
    "OVERLOAD_FACTOR",
    "Nameplate",
    "motor_under_test",
    "nameplate_of",
    "stated_friction",
]

#: Largest phase current a motor may carry, as a multiple of its rated peak current: IEC
#: 60034-1 asks a motor of up to 315 kW to stand 1.5 times its rated current for two minutes.
OVERLOAD_FACTOR = 1.5

#: Friction and windage loss at the rated point, as a share of the rated output, for records
#: that state none (dimensionless).
FRICTION_LOSS_SHARE = 0.01

_OWNER = "Nameplate"


@dataclass(frozen=True)
class Nameplate:
    """Rated data of a three-phase induction motor, as a drive is told them.

    Parameters
    ----------
    name : str
        Motor name.
    rated_power_W : float
        Rated mechanical output, W.
    V_line_rms : float
        Rated line-to-line voltage, V rms (star connection).
    f_Hz : float
        Rated frequency, Hz.
    pole_pairs : int
        Number of pole PAIRS.
    I_rated_A : float
        Rated stator current, A rms per phase.
    n_rated_rpm : float
        Rated speed, rev/min.
    rated_source : str, optional
        Where ``I_rated_A`` and ``n_rated_rpm`` come from (``"record"`` or
        ``"equivalent circuit at rated output"``).

    Examples
    --------
    >>> plate = nameplate_of(load_motor("Imc112M04"))
    >>> plate.I_rated_A, plate.n_rated_rpm, round(plate.I_peak_A, 3)
    (8.493, 1431.57, 12.011)
    """

    name: str
    rated_power_W: float
    V_line_rms: float
    f_Hz: float
    pole_pairs: int
    I_rated_A: float
    n_rated_rpm: float
    rated_source: str = "record"

    def __post_init__(self) -> None:
        for key in ("rated_power_W", "V_line_rms", "f_Hz", "I_rated_A", "n_rated_rpm"):
            object.__setattr__(self, key, check_positive(getattr(self, key), key, _OWNER))
        check_int(self.pole_pairs, "pole_pairs", _OWNER, minimum=1)

    @property
    def I_peak_A(self) -> float:
        """Rated phase current, peak (the dq amplitude), A."""
        return math.sqrt(2.0) * self.I_rated_A

    @property
    def V_phase_peak(self) -> float:
        """Rated phase voltage, peak (the dq amplitude), V."""
        return math.sqrt(2.0 / 3.0) * self.V_line_rms

    @property
    def omega_s(self) -> float:
        """Rated electrical angular frequency, rad/s."""
        return 2.0 * math.pi * self.f_Hz

    @property
    def synchronous_speed(self) -> float:
        """Synchronous mechanical speed at rated frequency, rad/s."""
        return self.omega_s / self.pole_pairs

    @property
    def rated_speed(self) -> float:
        """Rated mechanical speed, rad/s."""
        return self.n_rated_rpm * 2.0 * math.pi / 60.0

    @property
    def base_impedance(self) -> float:
        """Rated phase voltage over rated current, ohm (the per-unit base)."""
        return self.V_phase_peak / self.I_peak_A

    def to_dict(self) -> dict[str, Any]:
        """The fields as a plain mapping (for a log's metadata or a JSON file)."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: Any, where: str = "nameplate") -> Nameplate:
        """Read back :meth:`to_dict`'s mapping; ``where`` names the source in errors.

        Raises
        ------
        DataFormatError
            If a field is missing, unknown or of the wrong kind.
        """
        if not isinstance(data, dict):
            raise DataFormatError(f"{where}: the nameplate must be a mapping, got {data!r}")
        fields = {f.name for f in dataclasses.fields(cls)}
        required = fields - {"rated_source"}
        missing = sorted(required - set(data))
        unknown = sorted(set(data) - fields)
        if missing or unknown:
            raise DataFormatError(
                f"{where}: the nameplate lacks {missing} or has unknown keys {unknown}"
            )
        try:
            return cls(**data)
        except ParameterError as exc:
            raise DataFormatError(f"{where}: {exc}") from exc


def _rated_slip_from_circuit(params: InductionMotorParams) -> float:
    """Slip at which the equivalent circuit's mechanical output equals the rated power."""
    from rplik.drives.motor import equivalent_circuit  # python-control: only when needed

    def surplus(s: float) -> float:
        ec = equivalent_circuit(params, s)
        return ec["T_e"] * ec["omega_m"] - params.rated_power_W

    # the first slip of a fine logarithmic scan at which the output reaches the rating: the
    # root below it is the stable (low-slip) operating point
    for hi in np.geomspace(1e-5, 0.5, 200):
        if surplus(hi) >= 0.0:
            return float(brentq(surplus, 1e-9, hi, xtol=1e-14, rtol=1e-13))
    raise ParameterError(
        f"Motor {params.name!r}: its equivalent circuit never delivers the rated power "
        f"{params.rated_power_W:g} W below 50 % slip; give its rated current and speed."
    )


def nameplate_of(params: InductionMotorParams) -> Nameplate:
    """The nameplate of a parameter record: its rated data, or the circuit's rated point.

    Parameters
    ----------
    params : InductionMotorParams
        A record with ``rated_power_W`` (and, where known, ``rated``).

    Returns
    -------
    Nameplate

    Raises
    ------
    ParameterError
        If the record states no rated power.

    Examples
    --------
    >>> plate = nameplate_of(load_motor("IM_5HP_400V_50Hz"))
    >>> round(plate.I_rated_A, 2), round(plate.n_rated_rpm, 1), plate.rated_source
    (7.39, 1441.0, 'equivalent circuit at rated output')
    """
    if not isinstance(params, InductionMotorParams):
        raise ParameterError(
            "The 'params' argument of nameplate_of must be an InductionMotorParams. "
            f"Got {type(params).__name__} instead."
        )
    if params.rated_power_W <= 0.0:
        raise ParameterError(f"Motor {params.name!r} states no rated power; it has no nameplate.")
    common = {
        "name": params.name,
        "rated_power_W": params.rated_power_W,
        "V_line_rms": params.V_line_rms,
        "f_Hz": params.f_Hz,
        "pole_pairs": params.pole_pairs,
    }
    if params.rated is not None:
        return Nameplate(**common, I_rated_A=params.rated.I_A, n_rated_rpm=params.rated.n_rpm)
    from rplik.drives.motor import equivalent_circuit

    s = _rated_slip_from_circuit(params)
    ec = equivalent_circuit(params, s)
    return Nameplate(
        **common,
        I_rated_A=ec["I_s_rms"],
        n_rated_rpm=ec["omega_m"] * 60.0 / (2.0 * math.pi),
        rated_source="equivalent circuit at rated output",
    )


def stated_friction(params: InductionMotorParams) -> float:
    """The rotor friction ``B`` rplik states for a record that has none, N·m·s/rad.

    ``B = P_fw / ω_rated²`` with ``P_fw`` the record's friction loss at rated speed, or
    :data:`FRICTION_LOSS_SHARE` of the rated output where the record gives none.

    Parameters
    ----------
    params : InductionMotorParams
        A record with a rated power.

    Returns
    -------
    float
        Viscous friction coefficient, N·m·s/rad.

    Examples
    --------
    >>> round(stated_friction(load_motor("Imc112M04")), 6)
    0.00267
    >>> round(stated_friction(load_motor("IM_5HP_400V_50Hz")), 7)
    0.0016373
    """
    plate = nameplate_of(params)
    loss = (
        params.rated.P_friction_W
        if params.rated is not None and params.rated.P_friction_W > 0.0
        else FRICTION_LOSS_SHARE * params.rated_power_W
    )
    return loss / plate.rated_speed**2


def motor_under_test(name: str, temperature_C: float | None = None) -> InductionMotorParams:
    """A shipped motor as the commissioning tests meet it: with its stated friction.

    Parameters
    ----------
    name : str
        One of :func:`rplik.drives.list_motors`.
    temperature_C : float, optional
        Winding temperature, degC (records with temperature data only; default: as stored,
        20 degC for the Haumer records).

    Returns
    -------
    InductionMotorParams
        The record with ``B`` set by :func:`stated_friction` when it has none.

    Examples
    --------
    >>> m = motor_under_test("IM_10HP_460V_60Hz")
    >>> m.B > 0.0
    True
    """
    params = load_motor(name, temperature_C=temperature_C)
    if temperature_C is not None:
        check_in_interval(temperature_C, "temperature_C", -60.0, 250.0, "motor_under_test")
    if params.B == 0.0:
        params = dataclasses.replace(params, B=stated_friction(params))
    return params
