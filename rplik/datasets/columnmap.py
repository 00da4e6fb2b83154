"""Column maps: read foreign logs (other names, other units) without editing them.

A :class:`ColumnMap` says, for each foreign column, which schema column it becomes and how its
values convert to SI: a unit name from :data:`~rplik.datasets.units.FOREIGN_UNITS` (``"deg"``,
``"mm/s"``, ...), or an explicit float scale for anything else (e.g. a motor constant times a gear
ratio). Columns to leave out are listed in ``ignore``: leaving a column out is always explicit.

Examples
--------
>>> cmap = ColumnMap.per_joint(
...     {"t": "t_s", "pos_{j}": ("q{j}_rad", "deg")}, joints=[1, 2], ignore=["status"]
... )
>>> cmap.columns["pos_2"]
('q2_rad', 'deg')
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from rplik.datasets.schema import SchemaProblem, parse_column
from rplik.datasets.units import FOREIGN_UNITS
from rplik.exceptions import ParameterError

__all__ = ["ColumnMap"]

Entry = str | tuple[str, str | float]


@dataclass(frozen=True)
class ColumnMap:
    """Mapping from a foreign log's columns to schema columns.

    Parameters
    ----------
    columns : mapping of str to str or (str, str | float)
        ``foreign name -> schema name`` (values already in SI), or
        ``foreign name -> (schema name, unit)`` with a unit of
        :data:`~rplik.datasets.units.FOREIGN_UNITS` whose SI suffix must match the schema
        name's, or ``foreign name -> (schema name, scale)`` with a float factor to SI.
    ignore : iterable of str, optional
        Foreign columns deliberately not loaded.
    metadata : mapping, optional
        Metadata the foreign file lacks (e.g. encoder resolution under ``joints``); merged with the
        file's own metadata (conflicting values are an error).
    name : str, optional
        A label stored in ``df.attrs``.

    Raises
    ------
    ParameterError
        If a target is not a schema column name, a unit is unknown or does not match the
        target's unit suffix, a scale is not a finite non-zero number, or two foreign columns map
        to the same target.
    """

    columns: Mapping[str, Entry]
    ignore: tuple[str, ...] = ()
    metadata: Mapping[str, Any] = field(default_factory=dict)
    name: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "columns", dict(self.columns))
        object.__setattr__(self, "ignore", tuple(self.ignore))
        object.__setattr__(self, "metadata", dict(self.metadata))
        problems: list[str] = []
        targets: dict[str, str] = {}
        for foreign, entry in self.columns.items():
            try:
                target, _ = self._resolve(foreign, entry)
            except (SchemaProblem, ParameterError) as exc:
                problems.append(f"'{foreign}': {exc}")
                continue
            if target in targets:
                problems.append(f"'{foreign}' and '{targets[target]}' both map to '{target}'")
            targets[target] = foreign
        both = sorted(set(self.ignore) & set(self.columns))
        if both:
            problems.append(f"columns both mapped and ignored: {both}")
        if problems:
            raise ParameterError(
                "The 'columns' parameter of ColumnMap is invalid: " + "; ".join(problems)
            )

    @staticmethod
    def _resolve(foreign: str, entry: Entry) -> tuple[str, float]:
        if isinstance(entry, str):
            parse_column(entry)
            return entry, 1.0
        if not (isinstance(entry, tuple) and len(entry) == 2 and isinstance(entry[0], str)):
            raise ParameterError(f"expected 'name' or ('name', unit or scale), got {entry!r}")
        target, how = entry
        spec = parse_column(target)
        if isinstance(how, str):
            if how not in FOREIGN_UNITS:
                raise ParameterError(
                    f"unknown unit {how!r} (known: {', '.join(FOREIGN_UNITS)}; "
                    "or give a float scale)"
                )
            suffix, factor = FOREIGN_UNITS[how]
            if suffix != spec.unit:
                raise ParameterError(
                    f"unit {how!r} converts to '{suffix}', but '{target}' is in '{spec.unit}'"
                )
            return target, factor
        if isinstance(how, bool) or not isinstance(how, (int, float)):
            raise ParameterError(f"scale must be a number or a unit name, got {how!r}")
        scale = float(how)
        if not (scale == scale and abs(scale) != float("inf") and scale != 0.0):
            raise ParameterError(f"scale must be finite and non-zero, got {how!r}")
        return target, scale

    def resolve(self, foreign: str) -> tuple[str, float]:
        """Schema name and SI factor of a mapped foreign column.

        Examples
        --------
        >>> ColumnMap({"pos": ("q1_rad", "deg")}).resolve("pos")[0]
        'q1_rad'
        """
        return self._resolve(foreign, self.columns[foreign])

    @classmethod
    def per_joint(
        cls,
        patterns: Mapping[str, Entry],
        joints: Iterable[int],
        ignore: Iterable[str] = (),
        metadata: Mapping[str, Any] | None = None,
        name: str = "",
    ) -> ColumnMap:
        """Build a map from ``{j}`` patterns repeated for every joint.

        Parameters
        ----------
        patterns : mapping
            Like ``columns``; ``{j}`` in a key or target is replaced by each joint number. Keys
            without ``{j}`` are used once.
        joints : iterable of int
            Joint numbers (from 1).
        ignore : iterable of str, optional
            Foreign columns to leave out; may also contain ``{j}``.
        metadata : mapping, optional
            As for the constructor.
        name : str, optional
            As for the constructor.

        Returns
        -------
        ColumnMap
        """
        joints = list(joints)
        columns: dict[str, Entry] = {}
        for key, entry in patterns.items():
            if "{j}" not in key:
                columns[key] = entry
                continue
            for j in joints:
                if isinstance(entry, str):
                    columns[key.format(j=j)] = entry.format(j=j)
                else:
                    columns[key.format(j=j)] = (entry[0].format(j=j), entry[1])
        ignored: list[str] = []
        for key in ignore:
            ignored.extend([key.format(j=j) for j in joints] if "{j}" in key else [key])
        return cls(columns, tuple(ignored), dict(metadata or {}), name)

    def describe(self) -> dict[str, str]:
        """``foreign -> "target (x factor)"`` for display and for ``df.attrs``."""
        out = {}
        for foreign in self.columns:
            target, factor = self.resolve(foreign)
            out[foreign] = target if factor == 1.0 else f"{target} (x {factor:.12g})"
        for foreign in self.ignore:
            out[foreign] = "(ignored)"
        return out
