"""What a robot model must be before rplik builds anything on it (issue 27).

A model file is data from a user, read like a log (:mod:`rplik._strict`: a regular file of
bounded size, UTF-8, YAML without aliases or duplicate keys; a URDF without a DOCTYPE, so no
entity can expand). Then its physics is checked, each failure a
:class:`~rplik.exceptions.DataFormatError` that names the file, the link or joint, and the
value:

* a joint's axis is finite and of unit length (``0 0 0`` divided by zero in Pinocchio and gave
  wrong torques with a warning);
* a link's mass is finite and not negative; its inertia about the centre of mass is finite,
  symmetric positive semi-definite and its principal moments satisfy the triangle
  inequalities ``I1 + I2 >= I3`` (a massless link without inertia is allowed; a massless link
  with inertia is not);
* origins, the base pose and gravity are finite; a base pose's rotation is a rotation.

The tolerances: eigenvalues and triangle inequalities at :data:`INERTIA_RTOL` of the trace (a
URDF's inertias are printed to a few digits), unit length of an axis at :data:`AXIS_TOL`.
"""

from __future__ import annotations

import math
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from rplik._strict import StrictInputError, decode_utf8, read_regular_file
from rplik.exceptions import DataFormatError, RplikWarning

__all__ = [
    "AXIS_TOL",
    "INERTIA_RTOL",
    "MAX_MODEL_BYTES",
    "MAX_URDF_DEPTH",
    "check_axis",
    "check_inertial",
    "check_pose",
    "check_urdf",
    "read_model_text",
]

#: The largest model file read (a URDF of a humanoid with its comments is well under 1 MiB).
MAX_MODEL_BYTES = 8 << 20
#: Relative tolerance (of the trace) of the inertia checks.
INERTIA_RTOL = 1e-6
#: Deepest nesting of elements accepted in a URDF (a real one nests four or five levels).
MAX_URDF_DEPTH = 32
#: Tolerance on the length of a joint axis.
AXIS_TOL = 1e-6
_MOVING = {"revolute", "continuous", "prismatic"}


def read_model_text(path: str | Path, what: str = "model file") -> str:
    """The text of a model file, read through :func:`rplik._strict.read_regular_file`.

    Raises
    ------
    DataFormatError
        Missing, not a regular file, larger than :data:`MAX_MODEL_BYTES`, or not UTF-8.
    """
    try:
        return decode_utf8(read_regular_file(path, MAX_MODEL_BYTES, what), f"{path}: the {what}")
    except StrictInputError as exc:
        raise DataFormatError(str(exc)) from None


def _numbers(text: str | None, n: int, where: str, default: str) -> np.ndarray:
    parts = (default if text is None else text).split()
    what = "a number" if n == 1 else f"{n} numbers"
    try:
        values = np.array([float(p) for p in parts])
    except ValueError:
        raise DataFormatError(f"{where}: {text!r} is not {what}") from None
    if values.size != n:
        raise DataFormatError(f"{where}: {text!r} is not {what}")
    if not np.all(np.isfinite(values)):
        raise DataFormatError(f"{where}: {text!r} is not finite")
    return values


def check_axis(axis: Sequence[float], where: str) -> None:
    """A joint axis: finite, of unit length within :data:`AXIS_TOL`.

    Examples
    --------
    >>> check_axis([0.0, 0.0, 0.0], "joint 'j1' of arm.urdf")
    Traceback (most recent call last):
    ...
    rplik.exceptions.DataFormatError: joint 'j1' of arm.urdf: the axis [0.0, 0.0, 0.0] has length 0, not 1
    """
    a = np.asarray(axis, dtype=float)
    norm = float(np.linalg.norm(a)) if np.all(np.isfinite(a)) else math.nan
    if not abs(norm - 1.0) <= AXIS_TOL:
        raise DataFormatError(f"{where}: the axis {a.tolist()} has length {norm:g}, not 1")


def check_inertial(mass: float, inertia: Any, where: str) -> None:
    """A link's mass (kg) and inertia about its centre of mass (3x3, kg·m²) (see the module).

    Examples
    --------
    >>> check_inertial(1.0, np.diag([1.0, 1.0, 3.0]), "link 'l2' of arm.urdf")
    Traceback (most recent call last):
    ...
    rplik.exceptions.DataFormatError: link 'l2' of arm.urdf: principal moments [1, 1, 3] kg·m² break the triangle inequality (1 + 1 < 3)
    """
    m = float(mass)
    i3 = np.asarray(inertia, dtype=float).reshape(3, 3)
    if not math.isfinite(m) or m < 0.0:
        raise DataFormatError(f"{where}: the mass {m!r} kg is not a finite mass >= 0")
    if not np.all(np.isfinite(i3)):
        raise DataFormatError(f"{where}: the inertia {i3.tolist()} is not finite")
    scale = float(np.abs(i3).max())
    if np.abs(i3 - i3.T).max() > INERTIA_RTOL * max(scale, 1e-300):
        raise DataFormatError(f"{where}: the inertia {i3.tolist()} is not symmetric")
    if m == 0.0:
        if scale > 0.0:
            raise DataFormatError(f"{where}: a link of mass 0 has the inertia {i3.tolist()}")
        return
    moments = np.sort(np.linalg.eigvalsh(0.5 * (i3 + i3.T)))
    tol = INERTIA_RTOL * max(float(np.sum(np.abs(moments))), 1e-300)
    shown = "[" + ", ".join(f"{v:.6g}" for v in moments) + "]"
    if moments[0] < -tol:
        raise DataFormatError(
            f"{where}: the inertia has a negative principal moment: {shown} kg·m²"
        )
    if moments[0] + moments[1] < moments[2] - tol:
        raise DataFormatError(
            f"{where}: principal moments {shown} kg·m² break the triangle inequality "
            f"({moments[0]:.6g} + {moments[1]:.6g} < {moments[2]:.6g})"
        )


def check_urdf(text: str, path: str | Path, *, inertia: str = "error") -> None:
    """Check a URDF's text before Pinocchio reads it (see the module).

    Parameters
    ----------
    text : str
        The URDF.
    path : str or Path
        Its file, for the messages.
    inertia : {"error", "warn"}
        What a physically impossible inertia (negative principal moment, a triangle inequality
        broken, a massless link with inertia) of a link that moves is: an error (default), or a
        :class:`~rplik.exceptions.RplikWarning` for a model whose nominal inertials do not
        matter to the work (identification estimates them). Links fixed to the base, which
        the dynamics never moves, only warn. Non-finite values, negative masses and bad axes
        are errors either way.

    Raises
    ------
    DataFormatError
        Naming the file and the link or joint.
    """
    if inertia not in ("error", "warn"):
        raise DataFormatError(f"The 'inertia' check must be 'error' or 'warn'. Got {inertia!r}.")
    if "<!DOCTYPE" in text or "<!ENTITY" in text:
        raise DataFormatError(f"{path}: a URDF with a DOCTYPE or ENTITY declaration is refused")
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise DataFormatError(f"{path}: not valid XML: {exc}") from None
    if root.tag != "robot":
        raise DataFormatError(f"{path}: the root element is <{root.tag}>, not <robot>")
    depth = _depth(root)
    if depth > MAX_URDF_DEPTH:  # urdfdom's parser recurses: a deep file crashed Pinocchio 3.3
        raise DataFormatError(
            f"{path}: elements nested {depth} levels deep, more than the {MAX_URDF_DEPTH} a URDF "
            "has any use for"
        )
    moving_links = _moving_links(root)
    for joint in root.iter("joint"):
        where = f"joint {joint.get('name')!r} of {path}"
        origin = joint.find("origin")
        if origin is not None:
            _numbers(origin.get("xyz"), 3, f"{where}, origin xyz", "0 0 0")
            _numbers(origin.get("rpy"), 3, f"{where}, origin rpy", "0 0 0")
        if joint.get("type") in _MOVING:
            axis_el = joint.find("axis")
            axis = _numbers(None if axis_el is None else axis_el.get("xyz"), 3, where, "1 0 0")
            check_axis(axis, where)
    for link in root.iter("link"):
        where = f"link {link.get('name')!r} of {path}"
        inertial = link.find("inertial")
        if inertial is None:
            continue
        mass_el, inertia_el = inertial.find("mass"), inertial.find("inertia")
        if mass_el is None:
            raise DataFormatError(f"{where}: <inertial> without <mass>")
        mass = _numbers(mass_el.get("value"), 1, f"{where}, mass", "")[0]
        origin = inertial.find("origin")
        if origin is not None:
            _numbers(origin.get("xyz"), 3, f"{where}, inertial origin xyz", "0 0 0")
            _numbers(origin.get("rpy"), 3, f"{where}, inertial origin rpy", "0 0 0")
        matrix = np.zeros((3, 3))
        if inertia_el is not None:
            keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
            v = {k: _numbers(inertia_el.get(k), 1, f"{where}, inertia {k}", "0")[0] for k in keys}
            matrix = np.array(
                [
                    [v["ixx"], v["ixy"], v["ixz"]],
                    [v["ixy"], v["iyy"], v["iyz"]],
                    [v["ixz"], v["iyz"], v["izz"]],
                ]
            )
        if not math.isfinite(mass) or mass < 0.0:
            raise DataFormatError(f"{where}: the mass {mass!r} kg is not a finite mass >= 0")
        try:
            check_inertial(mass, matrix, where)
        except DataFormatError as exc:
            if inertia == "error" and link.get("name") in moving_links:
                raise DataFormatError(
                    f"{exc} (a link that moves; if its nominal inertia does not matter to you, "
                    "load the model with inertia='warn', or ?inertia=warn on the command line)"
                ) from None
            where_fixed = "" if link.get("name") in moving_links else " (fixed to the base)"
            warnings.warn(f"{exc}{where_fixed}", RplikWarning, stacklevel=3)


def _depth(root: ET.Element) -> int:
    """The deepest nesting of elements below ``root`` (counted without recursion)."""
    deepest, stack = 0, [(root, 1)]
    while stack:
        node, level = stack.pop()
        deepest = max(deepest, level)
        if level <= MAX_URDF_DEPTH:  # beyond it the answer is known: too deep
            stack.extend((child, level + 1) for child in node)
    return deepest


def _moving_links(root: ET.Element) -> set[str]:
    """The links below at least one revolute, continuous or prismatic joint."""
    children: dict[str, list[tuple[str, bool]]] = {}
    has_parent = set()
    for joint in root.iter("joint"):
        parent, child = joint.find("parent"), joint.find("child")
        if parent is None or child is None:
            continue
        moving = joint.get("type") in _MOVING
        children.setdefault(parent.get("link", ""), []).append((child.get("link", ""), moving))
        has_parent.add(child.get("link", ""))
    roots = [
        link.get("name", "") for link in root.iter("link") if link.get("name") not in has_parent
    ]
    out: set[str] = set()
    stack = [(r, False) for r in roots]
    while stack:
        name, below_moving = stack.pop()
        if below_moving:
            out.add(name)
        for child, moving in children.get(name, []):
            if child not in out:
                stack.append((child, below_moving or moving))
    return out


def check_pose(pose: Any, where: str) -> np.ndarray:
    """A 4x4 homogeneous pose: finite, a rotation block, last row ``0 0 0 1``.

    Examples
    --------
    >>> check_pose(np.eye(4), "base").shape
    (4, 4)
    """
    try:
        m = np.asarray(pose, dtype=float).reshape(4, 4)
    except (TypeError, ValueError):
        raise DataFormatError(f"{where}: not a 4x4 pose: {pose!r}") from None
    if not np.all(np.isfinite(m)):
        raise DataFormatError(f"{where}: the pose is not finite: {m.tolist()}")
    rot = m[:3, :3]
    if (
        np.abs(rot @ rot.T - np.eye(3)).max() > 1e-6
        or abs(np.linalg.det(rot) - 1.0) > 1e-6
        or np.abs(m[3] - [0.0, 0.0, 0.0, 1.0]).max() > 0.0
    ):
        raise DataFormatError(f"{where}: not a rigid pose (rotation and last row 0 0 0 1)")
    return m
