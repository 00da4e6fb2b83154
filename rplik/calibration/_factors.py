"""Elementary motions: the translations and rotations every calibration parameter is one of.

A chain segment (the base frame, a joint's placement, the tool frame) is a product of
factors, each a translation along or a rotation about one axis of the frame it starts from,
or a constant transform. Everything here is a pure function of numbers; the model in
:mod:`rplik.calibration.model` strings the segments together.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["Factor", "elementary", "frame_factors", "rotation_about", "segment_frames"]

#: Kind of each elementary factor: (axis index, is a rotation).
KINDS: dict[str, tuple[int, bool]] = {
    "tx": (0, False),
    "ty": (1, False),
    "tz": (2, False),
    "rx": (0, True),
    "ry": (1, True),
    "rz": (2, True),
}


@dataclass(frozen=True)
class Factor:
    """One factor of a segment: an elementary motion by a parameter's value, or a constant.

    ``kind`` is one of :data:`KINDS` or ``"const"``; ``param`` the index of the parameter
    whose value (nominal + error) the motion takes (-1 for a constant); ``matrix`` the
    constant's 4x4 homogeneous transform.
    """

    kind: str
    param: int = -1
    matrix: NDArray[np.float64] | None = None


def rotation_about(axis: NDArray[np.float64], angle: float) -> NDArray[np.float64]:
    """Rotation matrix ``(3, 3)`` of ``angle`` (rad) about the unit vector ``axis``."""
    x, y, z = axis
    c, s = math.cos(angle), math.sin(angle)
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + s * k + (1.0 - c) * (k @ k)


def elementary(kind: str, value: float) -> NDArray[np.float64]:
    """The 4x4 transform of one elementary factor (``"tx"``, ..., ``"rz"``) by ``value``."""
    axis, rotation = KINDS[kind]
    out = np.eye(4)
    if rotation:
        c, s = math.cos(value), math.sin(value)
        i, j = [(1, 2), (2, 0), (0, 1)][axis]
        out[i, i], out[i, j], out[j, i], out[j, j] = c, -s, s, c
    else:
        out[axis, 3] = value
    return out


def frame_factors(first_param: int, rotation: NDArray[np.float64]) -> list[Factor]:
    """The six factors of a frame ``T(x, y, z) Rz(rz) Ry(ry) Rx(rx) R0``.

    Parameters ``first_param`` ... ``first_param + 5`` are ``x, y, z`` (the origin in the
    parent frame, m) and ``rx, ry, rz`` (a rotation about the parent frame's axes applied
    before the constant nominal rotation ``R0``, rad; nominal 0). Unlike the URDF's own roll,
    pitch and yaw, these three are never degenerate at the nominal value, whatever ``R0``.
    """
    const = np.eye(4)
    const[:3, :3] = rotation
    kinds = ("tx", "ty", "tz", "rz", "ry", "rx")
    order = (0, 1, 2, 5, 4, 3)  # parameter order x, y, z, rx, ry, rz
    out = [Factor(k, first_param + o) for k, o in zip(kinds, order, strict=True)]
    out.append(Factor("const", -1, const))
    return out


def segment_frames(
    factors: list[Factor], values: NDArray[np.float64]
) -> tuple[NDArray[np.float64], list[tuple[Factor, NDArray[np.float64]]]]:
    """Product of a segment's factors and, for each parameter factor, the frame after it.

    Returns
    -------
    total : numpy.ndarray, shape (4, 4)
        The segment's transform.
    frames : list of (Factor, numpy.ndarray (4, 4))
        Each parameter factor with the cumulative product up to and including it (the
        frame in which its axis is expressed, relative to the segment's start).
    """
    total = np.eye(4)
    frames = []
    for f in factors:
        if f.kind == "const":
            total = total @ f.matrix  # type: ignore[operator]
        else:
            total = total @ elementary(f.kind, float(values[f.param]))
            frames.append((f, total.copy()))
    return total, frames
