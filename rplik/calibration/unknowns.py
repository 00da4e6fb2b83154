"""How a calibration's unknowns are named: aliases, glob patterns and parameter names.

A calibration estimates the parameters its ``unknowns`` name (:func:`resolve_unknowns`): an
alias of a group (``joints``, ``geometry``, ``offsets``, ``base``, ``tool``, ``markers``,
``planes``), a glob pattern over the parameter names, or one name. Unless told, it estimates
the joints and what the kind of data needs (:func:`default_unknowns`); the frame entries of a
list (:func:`frame_unknowns`) make the "before" model of a calibration. Which of the named
parameters the measurements determine is :mod:`rplik.calibration.identifiability`'s question.
"""

from __future__ import annotations

import fnmatch
from collections.abc import Sequence

from rplik.calibration.measurements import Measurements
from rplik.calibration.model import CalibrationModel
from rplik.exceptions import ParameterError

__all__ = ["ALIASES", "default_unknowns", "frame_unknowns", "resolve_unknowns"]

#: Words :func:`resolve_unknowns` accepts besides parameter names and glob patterns.
ALIASES: dict[str, tuple[str, ...]] = {
    "joints": ("joint", "offset"),
    "geometry": ("joint",),
    "offsets": ("offset",),
    "base": ("base",),
    "tool": ("tool",),
    "markers": ("marker",),
    "planes": ("plane",),
}


def default_unknowns(meas: Measurements) -> tuple[str, ...]:
    """The unknowns a calibration estimates unless told: joints and what the data need.

    Poses: ``joints, base, tool``; positions: ``joints, base, markers``; planar contacts:
    ``joints, markers, planes`` (the planes absorb the base frame).

    Parameters
    ----------
    meas : Measurements
        The data.

    Returns
    -------
    tuple of str

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.calibration import Measurements
    >>> default_unknowns(Measurements(np.zeros((2, 1)), ("j",), positions=np.zeros((2, 1, 3))))
    ('joints', 'base', 'markers')
    """
    out = ["joints"]
    if meas.rotations is not None:
        out += ["base", "tool"]
    elif meas.positions is not None:
        out += ["base", "markers"]
    if meas.planes is not None:
        out += [w for w in ("markers", "planes") if w not in out]
    return tuple(out)


def resolve_unknowns(
    model: CalibrationModel, unknowns: Sequence[str]
) -> tuple[list[int], list[int]]:
    """Parameter indices that ``unknowns`` names, and those it names one by one.

    Each entry is an alias (``joints``, ``geometry``, ``offsets``, ``base``, ``tool``,
    ``markers``, ``planes``), a glob pattern over the names (``"*.offset"``, ``"base.r*"``) or
    one parameter's name. A name given one by one must be identifiable (else
    :func:`identifiable_parameters` raises); an alias or a pattern keeps what it can.

    Parameters
    ----------
    model : CalibrationModel
        The model whose parameters are named.
    unknowns : sequence of str
        The entries.

    Returns
    -------
    selected, explicit : list of int
        Every index named, in the model's order; the indices named one by one.

    Raises
    ------
    ParameterError
        If an entry matches nothing (the message lists the parameters).

    Examples
    --------
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.calibration import CalibrationModel
    >>> model = CalibrationModel(SerialManipulator.from_urdf("ur10"))
    >>> sel, explicit = resolve_unknowns(model, ["offsets", "base.x"])
    >>> len(sel), [model.names[i] for i in explicit]
    (7, ['base.x'])
    """
    if isinstance(unknowns, str):
        unknowns = [u.strip() for u in unknowns.split(",") if u.strip()]
    selected: set[int] = set()
    explicit: list[int] = []
    for word in unknowns:
        if word in ALIASES:
            hits = [i for i, g in enumerate(model.groups) if g in ALIASES[word]]
        elif any(ch in word for ch in "*?["):
            hits = [i for i, n in enumerate(model.names) if fnmatch.fnmatchcase(n, word)]
        elif word in model.names:
            hits = [model.names.index(word)]
            explicit.append(hits[0])
        else:
            hits = []
        if not hits:
            raise ParameterError(
                f"The unknown {word!r} names no parameter of this model. Use "
                f"{', '.join(ALIASES)}, a pattern such as '*.offset', or a name: "
                f"{', '.join(model.names)}."
            )
        selected.update(hits)
    return sorted(selected), explicit


def frame_unknowns(unknowns: Sequence[str]) -> tuple[str, ...]:
    """The frame entries of ``unknowns`` (``base``, ``tool``, ``markers``, ``planes``).

    The "before" model of a calibration: the nominal joints with these frames fitted.

    Parameters
    ----------
    unknowns : sequence of str
        A calibration's unknowns.

    Returns
    -------
    tuple of str

    Examples
    --------
    >>> frame_unknowns(["joints", "base", "tool"])
    ('base', 'tool')
    """
    words = [u.strip() for u in unknowns.split(",")] if isinstance(unknowns, str) else unknowns
    frames = ("base", "tool", "markers", "planes")
    prefixes = ("base.", "tool.", "marker", "plane")
    return tuple(w for w in words if w in frames or w.startswith(prefixes))
