"""Column names of rplik encoder logs: quantities, joint numbers, tags and unit suffixes.

A column name has the form ``<quantity>[<joint>][_<tag>]_<unit>``:

* ``quantity`` -- what is measured (table below);
* ``joint`` -- the joint number, counted from 1; absent for time and Cartesian columns;
* ``tag`` -- optional qualifier: ``ref`` (reference / command), ``ff`` (feed-forward value
  computed by a model, not a measurement), ``sec`` (secondary, link-side sensor);
* ``unit`` -- the unit suffix, which must be one the quantity allows. An unknown suffix is an
  error, never guessed.

================  =====================================  =========================  ===========
quantity          meaning                                unit suffixes              joint
================  =====================================  =========================  ===========
``t``             time                                   ``s``                      no
``q``             joint position                         ``rad`` / ``m``            yes
``qd``            joint velocity                         ``rad_s`` / ``m_s``        yes
``qdd``           joint acceleration                     ``rad_s2`` / ``m_s2``      yes
``tau``           joint torque                           ``Nm``                     yes
``f``             joint force (prismatic joint)          ``N``                      yes
``enc``           raw encoder reading                    ``counts``                 yes
``i``             motor current                          ``A``                      yes
``u``             motor voltage                          ``V``                      yes
``ia`` ``ib``     phase current of a three-phase motor   ``A``                      yes
``ic``
``ua`` ``ub``     phase voltage (to the star point)      ``V``                      yes
``uc``
``qm``            motor-side position                    ``rad``                    yes
``w``             motor-side angular velocity            ``rad_s``                  yes
``tau_m``         motor-side torque                      ``Nm``                     yes
``px`` ``py``     Cartesian tip position                 ``m``                      no
``pz``
================  =====================================  =========================  ===========

Unit suffixes: ``s`` second, ``rad`` radian, ``m`` metre, ``rad_s`` rad/s, ``m_s`` m/s,
``rad_s2`` rad/s², ``m_s2`` m/s², ``Nm`` newton metre, ``N`` newton, ``counts`` encoder
increments (integers), ``A`` ampere, ``V`` volt.

The joint type follows from the unit of its position-like columns: ``rad`` -> revolute,
``m`` -> prismatic; a joint whose columns disagree is an error.

Examples
--------
>>> from rplik.datasets.schema import parse_column
>>> parse_column("q2_m")
ColumnSpec(name='q2_m', quantity='q', joint=2, tag=None, unit='m')
>>> parse_column("q1_ref_rad").tag
'ref'
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from rplik.exceptions import DataFormatError

__all__ = [
    "QUANTITIES",
    "TAGS",
    "TIME_COLUMN",
    "UNITS",
    "ColumnSpec",
    "SchemaProblem",
    "column_name",
    "parse_column",
]

TIME_COLUMN = "t_s"

#: Unit suffix -> human-readable SI unit.
UNITS: dict[str, str] = {
    "s": "s",
    "rad": "rad",
    "m": "m",
    "rad_s": "rad/s",
    "m_s": "m/s",
    "rad_s2": "rad/s^2",
    "m_s2": "m/s^2",
    "Nm": "N m",
    "N": "N",
    "counts": "encoder counts",
    "A": "A",
    "V": "V",
}

#: Quantity -> (allowed unit suffixes, has a joint number, description).
QUANTITIES: dict[str, tuple[tuple[str, ...], bool, str]] = {
    "t": (("s",), False, "time"),
    "q": (("rad", "m"), True, "joint position"),
    "qd": (("rad_s", "m_s"), True, "joint velocity"),
    "qdd": (("rad_s2", "m_s2"), True, "joint acceleration"),
    "tau": (("Nm",), True, "joint torque"),
    "f": (("N",), True, "joint force"),
    "enc": (("counts",), True, "raw encoder counts"),
    "i": (("A",), True, "motor current"),
    "u": (("V",), True, "motor voltage"),
    "ia": (("A",), True, "phase-a motor current"),
    "ib": (("A",), True, "phase-b motor current"),
    "ic": (("A",), True, "phase-c motor current"),
    "ua": (("V",), True, "phase-a motor voltage"),
    "ub": (("V",), True, "phase-b motor voltage"),
    "uc": (("V",), True, "phase-c motor voltage"),
    "qm": (("rad",), True, "motor-side position"),
    "w": (("rad_s",), True, "motor-side angular velocity"),
    "tau_m": (("Nm",), True, "motor-side torque"),
    "px": (("m",), False, "Cartesian tip position x"),
    "py": (("m",), False, "Cartesian tip position y"),
    "pz": (("m",), False, "Cartesian tip position z"),
}

#: Optional qualifiers between joint number and unit.
TAGS: dict[str, str] = {
    "ref": "reference (commanded) value",
    "ff": "feed-forward value computed by a model, not measured",
    "sec": "secondary (link-side) sensor",
}

# Units that fix the joint type: revolute ('rad' family) or prismatic ('m' family).
_JOINT_TYPE_OF_UNIT = {
    "rad": "revolute",
    "rad_s": "revolute",
    "rad_s2": "revolute",
    "m": "prismatic",
    "m_s": "prismatic",
    "m_s2": "prismatic",
    "Nm": "revolute",
    "N": "prismatic",
}
# Quantities whose unit says which kind of joint it is (motor-side quantities do not).
_TYPED_QUANTITIES = {"q", "qd", "qdd", "tau", "f"}

_QUANT_ALT = "|".join(sorted(QUANTITIES, key=len, reverse=True))
_NAME_RE = re.compile(
    rf"^(?P<quantity>{_QUANT_ALT})(?P<joint>\d+)?(?:_(?P<tag>{'|'.join(TAGS)}))?_(?P<unit>.+)$"
)


class SchemaProblem(DataFormatError):
    """A column name that does not follow the schema (the loader collects these into one error)."""


class NotASchemaName(SchemaProblem):
    """A column name of no schema quantity at all: a foreign column (a ColumnMap maps it)."""


#: The form of a schema column name, and what to do with a foreign one (in messages).
NAME_FORM = (
    f"<quantity>[<joint>][_<tag>]_<unit> (quantities: {', '.join(QUANTITIES)}); "
    "map foreign columns with a ColumnMap"
)


@dataclass(frozen=True)
class ColumnSpec:
    """One parsed column name.

    Attributes
    ----------
    name : str
        The column name as written.
    quantity : str
        Key of :data:`QUANTITIES`.
    joint : int or None
        Joint number (from 1), ``None`` for time and Cartesian columns.
    tag : str or None
        Key of :data:`TAGS` or ``None``.
    unit : str
        Key of :data:`UNITS`.

    Examples
    --------
    >>> spec = parse_column("qd2_ref_m_s")
    >>> spec.quantity, spec.joint, spec.tag, spec.unit, spec.joint_type
    ('qd', 2, 'ref', 'm_s', 'prismatic')
    """

    name: str
    quantity: str
    joint: int | None
    tag: str | None
    unit: str

    @property
    def joint_type(self) -> str | None:
        """``'revolute'``, ``'prismatic'`` or ``None`` when the unit does not say."""
        if self.quantity in _TYPED_QUANTITIES:
            return _JOINT_TYPE_OF_UNIT.get(self.unit)
        return None


def parse_column(name: str) -> ColumnSpec:
    """Parse a column name of the schema.

    Parameters
    ----------
    name : str
        Column name such as ``"q1_rad"`` or ``"tau2_Nm"``.

    Returns
    -------
    ColumnSpec

    Raises
    ------
    SchemaProblem
        If the name does not follow ``<quantity>[<joint>][_<tag>]_<unit>``, the unit suffix is
        unknown or not allowed for the quantity, or the joint number is missing, superfluous or 0.

    Examples
    --------
    >>> parse_column("tau_m3_Nm").quantity
    'tau_m'
    >>> try:
    ...     parse_column("q1_deg")
    ... except SchemaProblem as exc:
    ...     print(exc)
    unknown unit suffix 'deg' for joint position (allowed: rad, m)
    """
    match = _NAME_RE.match(name)
    if match is None:
        raise NotASchemaName(f"not a schema column name {NAME_FORM}")
    quantity = match["quantity"]
    units, has_joint, what = QUANTITIES[quantity]
    unit = match["unit"]
    if unit not in units:
        kind = "unknown unit suffix" if unit not in UNITS else "unit suffix"
        tail = "" if unit not in UNITS else " not valid"
        raise SchemaProblem(f"{kind} '{unit}'{tail} for {what} (allowed: {', '.join(units)})")
    joint_text = match["joint"]
    if has_joint and joint_text is None:
        raise SchemaProblem(f"{what} needs a joint number, e.g. '{quantity}1_{units[0]}'")
    if not has_joint and joint_text is not None:
        raise SchemaProblem(f"{what} takes no joint number, e.g. '{quantity}_{units[0]}'")
    joint = int(joint_text) if joint_text is not None else None
    if joint is not None and (joint < 1 or joint_text.startswith("0")):
        raise SchemaProblem(f"joint numbers start at 1 without leading zeros, got '{joint_text}'")
    return ColumnSpec(name, quantity, joint, match["tag"], unit)


def column_name(
    quantity: str, joint: int | None = None, unit: str | None = None, tag: str | None = None
) -> str:
    """Build a schema column name; the inverse of :func:`parse_column`.

    Parameters
    ----------
    quantity : str
        Key of :data:`QUANTITIES`.
    joint : int, optional
        Joint number from 1 (required for joint quantities).
    unit : str, optional
        Unit suffix; defaults to the quantity's first allowed unit.
    tag : str, optional
        Key of :data:`TAGS`.

    Returns
    -------
    str

    Examples
    --------
    >>> column_name("qd", 2, "m_s")
    'qd2_m_s'
    """
    units = QUANTITIES[quantity][0]
    unit = units[0] if unit is None else unit
    name = f"{quantity}{'' if joint is None else joint}{'' if tag is None else '_' + tag}_{unit}"
    parse_column(name)  # raises on an inconsistent combination
    return name


def derivative_unit(position_unit: str, order: int) -> str:
    """Unit suffix of the ``order``-th time derivative of a position in ``rad`` or ``m``.

    Examples
    --------
    >>> derivative_unit("m", 2)
    'm_s2'
    """
    if position_unit not in ("rad", "m"):
        raise ValueError(f"not a position unit: {position_unit!r}")
    return {0: position_unit, 1: f"{position_unit}_s", 2: f"{position_unit}_s2"}[order]
