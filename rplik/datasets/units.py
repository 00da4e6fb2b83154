"""Unit conversion: foreign units to SI, and raw encoder counts to joint positions.

Foreign logs (read through a :class:`~rplik.datasets.columnmap.ColumnMap`) may be in degrees,
millimetres, milliseconds, ... :data:`FOREIGN_UNITS` lists the units a column map accepts by
name, each with the SI unit suffix it converts to and the factor. Anything else is given as an
explicit float scale in the column map.

Encoder counts become SI positions with the joint's resolution metadata:

* revolute joint: ``q = 2*pi * (counts - zero_counts) / (counts_per_rev * gear_ratio)`` [rad]
* prismatic joint: ``q = lead_m * (counts - zero_counts) / (counts_per_rev * gear_ratio)`` [m]

``counts_per_rev`` is the encoder resolution on the motor shaft (counts per motor revolution,
after quadrature), ``gear_ratio`` the motor-to-joint reduction (motor revolutions per joint
revolution, or per screw revolution; may be negative for a reversed direction) and ``lead_m`` the
screw lead (m of travel per screw revolution). ``zero_counts`` (default 0) is the reading at the
joint's zero.

Examples
--------
>>> import numpy as np
>>> res = EncoderResolution(counts_per_rev=4096, gear_ratio=1.0)
>>> float(res.to_si(np.array([1024]))[0])  # a quarter turn
1.5707963267948966
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["FOREIGN_UNITS", "EncoderResolution", "foreign_unit_factor"]

_DEG = np.pi / 180.0
_RPM = 2.0 * np.pi / 60.0

#: Foreign unit name -> (SI unit suffix, factor to SI).
FOREIGN_UNITS: dict[str, tuple[str, float]] = {
    # time
    "s": ("s", 1.0),
    "ms": ("s", 1e-3),
    "us": ("s", 1e-6),
    "ns": ("s", 1e-9),
    # angles and their derivatives
    "rad": ("rad", 1.0),
    "deg": ("rad", _DEG),
    "rad/s": ("rad_s", 1.0),
    "deg/s": ("rad_s", _DEG),
    "rpm": ("rad_s", _RPM),
    "rad/s^2": ("rad_s2", 1.0),
    "deg/s^2": ("rad_s2", _DEG),
    # lengths and their derivatives
    "m": ("m", 1.0),
    "mm": ("m", 1e-3),
    "um": ("m", 1e-6),
    "m/s": ("m_s", 1.0),
    "mm/s": ("m_s", 1e-3),
    "m/s^2": ("m_s2", 1.0),
    "mm/s^2": ("m_s2", 1e-3),
    # efforts, electrical
    "Nm": ("Nm", 1.0),
    "mNm": ("Nm", 1e-3),
    "N": ("N", 1.0),
    "kN": ("N", 1e3),
    "A": ("A", 1.0),
    "mA": ("A", 1e-3),
    "V": ("V", 1.0),
    "counts": ("counts", 1.0),
}


def foreign_unit_factor(unit: str) -> tuple[str, float]:
    """SI unit suffix and multiplicative factor of a foreign unit.

    Parameters
    ----------
    unit : str
        A key of :data:`FOREIGN_UNITS` (e.g. ``"deg"``, ``"mm/s"``).

    Returns
    -------
    suffix : str
        The SI unit suffix of the schema (e.g. ``"rad"``).
    factor : float
        Multiply the foreign values by this to get SI.

    Raises
    ------
    KeyError
        If the unit is not in the table.

    Examples
    --------
    >>> foreign_unit_factor("mm")
    ('m', 0.001)
    """
    if unit not in FOREIGN_UNITS:
        raise KeyError(
            f"unknown unit {unit!r}; known: {', '.join(FOREIGN_UNITS)} (or give a float scale)"
        )
    return FOREIGN_UNITS[unit]


@dataclass(frozen=True)
class EncoderResolution:
    """Resolution of one joint's encoder, turning counts into an SI joint position.

    Parameters
    ----------
    counts_per_rev : float
        Encoder counts per motor revolution (after quadrature decoding), > 0.
    gear_ratio : float
        Motor revolutions per joint (or screw) revolution, non-zero; negative reverses the sign.
    lead_m : float, optional
        Screw lead [m per screw revolution], > 0; given for a prismatic joint, absent for a
        revolute one.
    zero_counts : float, optional
        Encoder reading at joint position zero [counts]. Default 0.

    Examples
    --------
    >>> res = EncoderResolution(counts_per_rev=1000, gear_ratio=2.0, lead_m=0.005)
    >>> res.joint_type, res.si_unit
    ('prismatic', 'm')
    """

    counts_per_rev: float
    gear_ratio: float
    lead_m: float | None = None
    zero_counts: float = 0.0

    @property
    def joint_type(self) -> str:
        """``'prismatic'`` when a lead is given, else ``'revolute'``."""
        return "revolute" if self.lead_m is None else "prismatic"

    @property
    def si_unit(self) -> str:
        """Unit suffix of the converted position: ``'rad'`` or ``'m'``."""
        return "rad" if self.lead_m is None else "m"

    @property
    def si_per_count(self) -> float:
        """Joint position per count [rad or m]."""
        per_rev = 2.0 * np.pi if self.lead_m is None else self.lead_m
        return per_rev / (self.counts_per_rev * self.gear_ratio)

    def to_si(self, counts: NDArray[Any]) -> NDArray[np.float64]:
        """Convert counts to the joint position [rad or m] (float64)."""
        offset = np.asarray(counts, dtype=np.float64) - self.zero_counts
        return offset * self.si_per_count

    @classmethod
    def from_metadata(cls, entry: Mapping[str, Any]) -> EncoderResolution:
        """Build from a joint's metadata mapping, raising ``ValueError`` with every problem.

        The mapping may also hold ``type`` (``revolute``/``prismatic``), which must agree with the
        presence of ``lead_m``; other keys are ignored here.
        """
        problems: list[str] = []

        def number(key: str, required: bool, positive: bool, nonzero: bool = False):
            if key not in entry or entry[key] is None:
                if required:
                    problems.append(f"'{key}' is missing")
                return None
            value = entry[key]
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                problems.append(f"'{key}' must be a number, got {value!r}")
                return None
            value = float(value)
            bad = not np.isfinite(value) or (positive and value <= 0) or (nonzero and value == 0)
            if bad:
                need = "a positive" if positive else "a non-zero" if nonzero else "a finite"
                problems.append(f"'{key}' must be {need} number, got {value!r}")
                return None
            return value

        cpr = number("counts_per_rev", True, True)
        gear = number("gear_ratio", True, False, nonzero=True)
        lead = number("lead_m", False, True)
        zero = number("zero_counts", False, False)
        kind = entry.get("type")
        if kind is not None and kind not in ("revolute", "prismatic"):
            problems.append(f"'type' must be 'revolute' or 'prismatic', got {kind!r}")
        elif kind == "prismatic" and lead is None and "lead_m" not in entry:
            problems.append("a prismatic joint needs 'lead_m' (screw lead, m per revolution)")
        elif kind == "revolute" and "lead_m" in entry:
            problems.append("a revolute joint takes no 'lead_m'")
        if not problems and cpr is not None and gear is not None:
            per_rev = 2.0 * np.pi if lead is None else lead
            scale = cpr * gear
            per_count = per_rev / scale if scale != 0.0 else np.inf
            if not (np.isfinite(per_count) and per_count != 0.0):
                problems.append(
                    f"the position per count, {per_rev!r} / (counts_per_rev * gear_ratio) = "
                    f"{per_rev!r} / {scale!r}, is not a finite non-zero number"
                )
        if problems:
            raise ValueError("; ".join(problems))
        return cls(cpr, gear, lead, 0.0 if zero is None else zero)
