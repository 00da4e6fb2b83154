"""Pinocchio models of serial robots from a URDF file or a Denavit-Hartenberg table.

Both builders return a Pinocchio ``Model`` whose joints are all one-degree-of-freedom
(revolute or prismatic) and a tool frame named ``"tool"``; :class:`SerialManipulator`
wraps them. Link inertial parameters are always expressed in the *joint* frames of the
Pinocchio model (for a modified-DH table these are the DH frames themselves; for a
standard-DH table joint ``i``'s frame is DH frame ``i - 1`` moved by joint ``i``).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from rplik.exceptions import DataFormatError, ParameterError
from rplik.robots._pin import require_pinocchio
from rplik.robots.checks import check_inertial, check_pose, check_urdf, read_model_text

__all__ = ["DH_KEYS", "dh_rows", "example_robot_urdf", "model_from_dh", "model_from_urdf"]

#: Keys of one row of a DH table (``type`` is ``"R"`` or ``"P"``; ``"F"`` marks a fixed row).
DH_KEYS = ("a", "alpha", "d", "theta", "type")

_ONE_DOF = {
    "JointModelRX",
    "JointModelRY",
    "JointModelRZ",
    "JointModelPX",
    "JointModelPY",
    "JointModelPZ",
    "JointModelRevoluteUnaligned",
    "JointModelPrismaticUnaligned",
}


def example_robot_urdf(name: str) -> Path:
    """Path of the URDF of a robot shipped by the ``example-robot-data`` package.

    ``name`` is the URDF's stem (``"panda"``, ``"ur5_robot"``, ``"ur10_robot"``,
    ``"tiago_no_hand"``, ...); ``"ur5"`` and ``"ur10"`` are accepted for ``"ur5_robot"`` and
    ``"ur10_robot"``. The package keeps most URDFs in ``<robot>/urdf/`` and some (TIAGo,
    TALOS, Solo, ...) in ``<robot>/robots/``; both are searched, ``urdf/`` first.

    Raises
    ------
    ParameterError
        If example-robot-data is not installed or ships no URDF of that name.
    """
    from importlib import metadata

    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError as exc:
        raise ParameterError(
            f"{name!r} is neither a URDF file nor usable as an example-robot-data robot: "
            "that package is not installed (pip install example-robot-data)."
        ) from exc
    root = Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))
    stems = [name, f"{name}_robot"]
    for folder in ("urdf", "robots"):
        for stem in stems:
            hits = sorted(root.glob(f"*/{folder}/{stem}.urdf"))
            if hits:
                return hits[0]
    known = sorted(
        {p.stem for folder in ("urdf", "robots") for p in root.glob(f"*/{folder}/*.urdf")}
    )
    raise ParameterError(
        f"{name!r} is neither an existing URDF file nor a robot of example-robot-data. "
        f"Its robots include: {', '.join(known[:40])}."
    )


def model_from_urdf(  # type: ignore[no-untyped-def]
    source: str | Path,
    locked_joints: Mapping[str, float] | None = None,
    inertia: str = "error",
):
    """Pinocchio model of a URDF file (or example-robot-data robot name), fixed base.

    Parameters
    ----------
    source : str or pathlib.Path
        A ``.urdf`` file, or the name of an example-robot-data robot.
    locked_joints : mapping of str to float, optional
        Joints to freeze at the given value (rad or m), e.g. a gripper's fingers; their
        links are merged into their parents.
    inertia : {"error", "warn"}
        A physically impossible inertia of a moving link: an error, or a warning
        (:func:`rplik.robots.checks.check_urdf`).

    Raises
    ------
    DataFormatError
        If the file does not parse as a URDF, naming the file.
    ParameterError
        If a joint has more than one degree of freedom (name it in ``locked_joints``) or
        a locked joint does not exist.
    """
    pin = require_pinocchio()
    path = Path(source)
    if not os.path.lexists(path):  # a name of example-robot-data, or a missing file
        if path.suffix.lower() == ".urdf" or len(path.parts) > 1:
            raise DataFormatError(f"The URDF file {str(path)!r} does not exist.")
        path = example_robot_urdf(str(source))
    text = read_model_text(path, "URDF file")
    check_urdf(text, path, inertia=inertia)  # before Pinocchio: physics, axes, no entities
    try:
        model = pin.buildModelFromXML(text)  # the bytes checked, not the path read again
    except (ValueError, RuntimeError) as exc:
        raise DataFormatError(f"The file {str(path)!r} is not a valid URDF: {exc}") from exc
    if model.njoints <= 1:
        raise DataFormatError(f"The URDF {str(path)!r} has no movable joint.")
    locked = dict(locked_joints or {})
    if locked:
        if set(locked) >= set(list(model.names)[1:]):
            raise ParameterError(
                f"The lock {','.join(locked)} freezes every joint of {str(path)!r}: nothing is "
                "left to move. Lock only the joints without a log column (a gripper's fingers)."
            )
        ids = []
        q0 = pin.neutral(model)
        for jname, value in locked.items():
            if not model.existJointName(jname):
                raise ParameterError(
                    f"The locked joint {jname!r} is not a joint of {str(path)!r}. Its joints: "
                    f"{', '.join(list(model.names)[1:])}."
                )
            jid = model.getJointId(jname)
            q0[model.idx_qs[jid]] = float(value)
            ids.append(jid)
        model = pin.buildReducedModel(model, ids, q0)
    for jid in range(1, model.njoints):
        kind = model.joints[jid].shortname()
        if kind not in _ONE_DOF:
            raise ParameterError(
                f"Joint {model.names[jid]!r} of {str(path)!r} is a {kind}; rplik handles "
                "revolute and prismatic joints only. Freeze it with locked_joints="
                f"{{{model.names[jid]!r}: 0.0}}."
            )
    # The tool frame: the last body frame of the deepest joint (the URDF's end link).
    last = model.njoints - 1
    placement = pin.SE3.Identity()
    for frame in model.frames:
        if frame.parentJoint == last and frame.type == pin.BODY:
            placement = frame.placement
    if not model.existFrame("tool"):
        model.addFrame(pin.Frame("tool", last, placement, pin.OP_FRAME))
    return model, path


def _rot(axis: int, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    r = np.eye(3)
    r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
    return r


def _se3(pin, rot: np.ndarray, trans: Sequence[float]):  # type: ignore[no-untyped-def]
    return pin.SE3(np.asarray(rot, dtype=float), np.asarray(trans, dtype=float))


def _dh_row(row: Mapping[str, Any] | Sequence[Any], k: int) -> dict[str, Any]:
    if isinstance(row, Mapping):
        unknown = set(row) - set(DH_KEYS) - {"name", "mass", "com", "inertia", "qlim", "link"}
        if unknown:
            raise ParameterError(f"Row {k} of the DH table has unknown keys {sorted(unknown)}.")
        out = {key: row.get(key, 0.0) for key in DH_KEYS[:4]}
        out.update({key: row[key] for key in row if key not in DH_KEYS[:4]})
    else:
        values = list(row)
        if len(values) not in (4, 5):
            raise ParameterError(
                f"Row {k} of the DH table must be [a, alpha, d, theta(, type)]. Got {values!r}."
            )
        out = dict(zip(DH_KEYS, values, strict=False))
    out.setdefault("type", "R")
    kind = str(out["type"]).upper()
    if kind not in ("R", "P", "F"):
        raise ParameterError(
            f"Row {k} of the DH table has type {out['type']!r}; use 'R' (revolute), "
            "'P' (prismatic) or 'F' (fixed)."
        )
    out["type"] = kind
    for key in DH_KEYS[:4]:
        value = float(out[key])
        if not math.isfinite(value):
            raise ParameterError(f"Row {k} of the DH table has {key} = {value!r}.")
        out[key] = value
    return out


def dh_rows(table: Sequence[Mapping[str, Any] | Sequence[Any]]) -> list[dict[str, Any]]:
    """The rows of a DH table as dicts with float ``a, alpha, d, theta`` and ``type`` R/P/F.

    Parameters
    ----------
    table : sequence of rows
        As in :func:`model_from_dh`.

    Returns
    -------
    list of dict
        One dict per row, the row's other keys (``name``, ``qlim``, ...) kept.

    Raises
    ------
    ParameterError
        If a row is malformed (the message names the row).

    Examples
    --------
    >>> dh_rows([[0.0, 1.5707963267948966, 0.333, 0.0]])[0]["type"]
    'R'
    """
    return [_dh_row(row, k) for k, row in enumerate(table)]


def model_from_dh(  # type: ignore[no-untyped-def]
    table: Sequence[Mapping[str, Any] | Sequence[Any]],
    convention: str = "standard",
    links: Sequence[Any] | None = None,
    base: np.ndarray | None = None,
    gravity: float = 9.81,
):
    """Pinocchio model of a DH table (revolute ``R``, prismatic ``P``, fixed ``F`` rows).

    Parameters
    ----------
    table : sequence of rows
        Each row ``[a, alpha, d, theta, type]`` (m, rad, m, rad) or a mapping with those
        keys; ``theta`` (revolute) or ``d`` (prismatic) is the joint's offset. A trailing
        fixed row (``"F"``) places the tool, e.g. the Panda's flange.
    convention : {"standard", "modified"}
        Standard DH (``Rz(theta) Tz(d) Tx(a) Rx(alpha)``, link ``i`` frame at its far end)
        or modified DH (Craig: ``Rx(alpha) Tx(a) Rz(theta) Tz(d)``).
    links : sequence, optional
        Inertial data per moving row: objects with ``mass``, ``com`` and ``inertia``
        (about the centre of mass) or mappings with those keys, in the link's DH frame
        (kg, m, kg·m²). Default: 1 kg point masses at the DH frame origins.
    base : array_like, shape (4, 4), optional
        Pose of the first frame in the world frame. Default: identity.
    gravity : float
        Gravitational acceleration along the world's -z, m/s².

    Returns
    -------
    pinocchio.Model
    """
    pin = require_pinocchio()
    if convention not in ("standard", "modified"):
        raise ParameterError(
            f"The 'convention' parameter of from_dh must be 'standard' or 'modified'. "
            f"Got {convention!r} instead."
        )
    rows = dh_rows(table)
    moving = [r for r in rows if r["type"] != "F"]
    if not moving:
        raise ParameterError("The DH table has no revolute or prismatic row.")
    if links is not None and len(links) != len(moving):
        raise ParameterError(
            f"The 'links' argument must give one link per moving DH row ({len(moving)}). "
            f"Got {len(links)}."
        )
    if not math.isfinite(float(gravity)):
        raise ParameterError(f"The gravity of the DH model must be finite. Got {gravity!r}.")
    model = pin.Model()
    model.gravity = pin.Motion(np.array([0, 0, -float(gravity), 0, 0, 0]))
    base_m = np.eye(4) if base is None else check_pose(base, "the DH model's base")
    placement = _se3(pin, base_m[:3, :3], base_m[:3, 3])  # next joint frame in the parent's
    parent = 0
    k_link = 0
    tool = pin.SE3.Identity()
    for k, row in enumerate(rows):
        a, alpha, d, theta, kind = (row[key] for key in DH_KEYS)
        fixed_z = _se3(pin, _rot(2, theta), [0, 0, d])
        fixed_x = _se3(pin, _rot(0, alpha), [a, 0, 0])
        if kind == "F":
            if k != len(rows) - 1:
                raise ParameterError(f"Row {k} is fixed ('F'); only the last row may be.")
            tool = placement * (
                fixed_x * fixed_z if convention == "modified" else fixed_z * fixed_x
            )
            continue
        joint = pin.JointModelRZ() if kind == "R" else pin.JointModelPZ()
        name = str(row.get("name", f"joint{k_link + 1}"))
        if convention == "modified":
            jplace, body = placement * fixed_x * fixed_z, pin.SE3.Identity()
            placement = pin.SE3.Identity()
        else:
            jplace, body = placement, fixed_z * fixed_x
            placement = body
        jid = model.addJoint(parent, joint, jplace, name)
        if "qlim" in row:
            lo, hi = (float(v) for v in row["qlim"])
            model.lowerPositionLimit[jid - 1], model.upperPositionLimit[jid - 1] = lo, hi
        link = links[k_link] if links is not None else row.get("link")
        model.appendBodyToJoint(
            jid, _inertia(pin, link, k_link).se3Action(body), pin.SE3.Identity()
        )
        model.addFrame(pin.Frame(f"link{k_link + 1}", jid, body, pin.BODY))
        parent, k_link = jid, k_link + 1
        tool = placement if convention == "standard" else pin.SE3.Identity()
    model.addFrame(pin.Frame("tool", parent, tool, pin.OP_FRAME))
    return model


def _inertia(pin, link: Any, k: int):  # type: ignore[no-untyped-def]
    if link is None:
        return pin.Inertia(1.0, np.zeros(3), np.zeros((3, 3)))
    get = (lambda key: link[key]) if isinstance(link, Mapping) else (lambda key: getattr(link, key))
    try:
        mass = float(get("mass"))
        com = np.asarray(get("com"), dtype=float).reshape(3)
        inertia = np.asarray(get("inertia"), dtype=float).reshape(3, 3)
    except (KeyError, AttributeError, ValueError, TypeError) as exc:
        raise ParameterError(
            f"Link {k + 1} must give 'mass' (kg), 'com' (3, m) and 'inertia' (3x3, kg·m²): {exc}"
        ) from exc
    if not np.all(np.isfinite(com)):
        raise ParameterError(
            f"Link {k + 1} has a centre of mass that is not finite: {com.tolist()}."
        )
    try:
        check_inertial(mass, inertia, f"link {k + 1} of the DH table")
    except DataFormatError as exc:
        raise ParameterError(str(exc)) from None
    return pin.Inertia(mass, com, 0.5 * (inertia + inertia.T))
