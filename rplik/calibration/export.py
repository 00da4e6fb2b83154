r"""The calibrated robot as a URDF file that Pinocchio loads back to the same kinematics.

From a URDF robot, the source file is copied with the ``<origin>`` of every calibrated joint
replaced: with ``M_j`` the nominal placement of joint ``j`` in its parent joint's frame (the
fixed joints before it merged in), ``O_j`` its URDF origin and ``M'_j`` the calibrated
placement with the joint offset folded in (``M'_j X_j(offset)``, so that the controller's
``q`` is right as it is), the new origin is ``O'_j = O_j M_j^-1 M'_j``; everything else
(links, visuals, limits, other joints) is kept. Three things are added: a root link
``measurement_frame`` holding the original root at the calibrated base frame, a link ``tool``
(``calibrated_tool`` if the URDF has a ``tool`` already) at the calibrated tool frame on the
last joint's link, and a link ``marker<k>`` at each marker point.

From a DH robot the file is written anew (:func:`rplik.robots.urdf.urdf_element`) from the
calibrated model (the base folded into the first joint's placement), with the marker links
added. Files are written atomically and never overwrite unless told.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rplik._atomic import atomic_write, check_output_file
from rplik.exceptions import DataFormatError

__all__ = ["calibrated_urdf", "write_calibrated_urdf"]


def _fmt(values: Any) -> str:
    return " ".join(f"{float(v):.17g}" for v in np.ravel(values))


def _origin_matrix(pin: Any, joint: ET.Element) -> NDArray[np.float64]:
    out = np.eye(4)
    origin = joint.find("origin")
    if origin is None:
        return out
    xyz = [float(v) for v in origin.get("xyz", "0 0 0").split()]
    rpy = [float(v) for v in origin.get("rpy", "0 0 0").split()]
    out[:3, :3] = pin.rpy.rpyToMatrix(*rpy)
    out[:3, 3] = xyz
    return out


def _set_origin(pin: Any, joint: ET.Element, m: NDArray[np.float64]) -> None:
    origin = joint.find("origin")
    if origin is None:
        origin = ET.SubElement(joint, "origin")
    origin.set("xyz", _fmt(m[:3, 3]))
    origin.set("rpy", _fmt(pin.rpy.matrixToRpy(m[:3, :3])))


def _fixed(
    root: ET.Element, pin: Any, name: str, parent: str, child: str, m: NDArray[np.float64]
) -> None:
    joint = ET.SubElement(root, "joint", name=name, type="fixed")
    ET.SubElement(joint, "origin", xyz=_fmt(m[:3, 3]), rpy=_fmt(pin.rpy.matrixToRpy(m[:3, :3])))
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link=child)


def _free_name(taken: set[str], wanted: str, fallback: str) -> str:
    name = wanted if wanted not in taken else fallback
    k = 2
    while name in taken:
        name, k = f"{fallback}{k}", k + 1
    return name


def _add_markers(root: ET.Element, pin: Any, tool: str, markers: NDArray[np.float64]) -> None:
    taken = {e.get("name", "") for e in root.iter("link")}
    for k, point in enumerate(markers):
        name = _free_name(taken, f"marker{k + 1}", f"calibrated_marker{k + 1}_")
        ET.SubElement(root, "link", name=name)
        m = np.eye(4)
        m[:3, 3] = point
        _fixed(root, pin, f"{name}_joint", tool, name, m)
        taken.add(name)


def calibrated_urdf(result: Any) -> str:
    """The calibrated robot of ``result`` as URDF text (module docstring).

    Parameters
    ----------
    result : CalibrationResult
        A calibration.

    Returns
    -------
    str

    Raises
    ------
    DataFormatError
        If the robot's URDF cannot be read again or lacks a calibrated joint.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.calibration import CalibrationModel, calibrate, simulate_measurements
    >>> ur10 = SerialManipulator.from_urdf("ur10")
    >>> model = CalibrationModel(ur10)
    >>> truth = np.zeros(len(model.names)); truth[model.index("elbow_joint.offset")] = 0.01
    >>> q = np.random.default_rng(1).uniform(-2, 2, (20, 6))
    >>> res = calibrate(ur10, simulate_measurements(model, truth, q, "pose"))
    >>> '<link name="measurement_frame"' in calibrated_urdf(res)
    True
    """
    from rplik.robots._pin import require_pinocchio

    pin = require_pinocchio()
    model = result.model
    robot = model.robot
    calibrated = model.placements(result.delta)
    if robot.urdf_path is None:
        return _from_model(pin, result, calibrated)
    path = Path(robot.urdf_path)
    try:
        parser = ET.XMLParser(target=ET.TreeBuilder(insert_comments=True))
        tree = ET.parse(path, parser=parser)
    except (OSError, ET.ParseError) as exc:
        raise DataFormatError(f"Cannot read the URDF {str(path)!r} again: {exc}") from exc
    root = tree.getroot()
    joints = {j.get("name"): j for j in root.findall("joint")}  # not <transmission>s
    nominal = model.placements(np.zeros(len(model.names)))
    for name in model.joint_names:
        if name not in joints:
            raise DataFormatError(f"The URDF {str(path)!r} has no joint {name!r}.")
        element = joints[name]
        o = _origin_matrix(pin, element)
        _set_origin(pin, element, o @ np.linalg.inv(nominal[name]) @ calibrated[name])
    links = {e.get("name", "") for e in root.findall("link")}
    children = {c.get("link") for j in root.findall("joint") for c in j.findall("child")}
    roots = [n for n in links if n not in children]
    frame = _free_name(links, "measurement_frame", "calibration_measurement_frame")
    ET.SubElement(root, "link", name=frame)
    for top in sorted(roots):
        _fixed(root, pin, f"{frame}_to_{top}", frame, top, calibrated["base"])
    last = joints[model.joint_names[-1]]
    child = last.find("child")
    parent_link = child.get("link", "") if child is not None else ""
    tool = _free_name(links | {frame}, "tool", "calibrated_tool")
    ET.SubElement(root, "link", name=tool)
    _fixed(root, pin, f"{tool}_joint", parent_link, tool, calibrated["tool"])
    _add_markers(root, pin, tool, calibrated["markers"])
    root.insert(0, ET.Comment(" calibrated by rplik.calibration: joint origins replaced "))
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


def _from_model(pin: Any, result: Any, calibrated: dict[str, NDArray[np.float64]]) -> str:
    from rplik.robots import SerialManipulator
    from rplik.robots.urdf import urdf_element

    model = result.model
    robot = model.robot
    pm = robot.model.copy()
    for j, name in enumerate(model.joint_names):
        m = calibrated[name]
        if j == 0:
            m = calibrated["base"] @ m
        pm.jointPlacements[j + 1] = pin.SE3(m[:3, :3].copy(), m[:3, 3].copy())
    t = calibrated["tool"]
    pm.frames[robot.tool_frame_id].placement = pin.SE3(t[:3, :3].copy(), t[:3, 3].copy())
    calibrated_robot = SerialManipulator(pm, name=robot.name or "robot")
    root = urdf_element(calibrated_robot, name=robot.name or "robot")
    _add_markers(root, pin, "tool", calibrated["markers"])
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


def write_calibrated_urdf(result: Any, path: str | Path, *, overwrite: bool = False) -> Path:
    """Write :func:`calibrated_urdf` to ``path`` atomically (refused if it exists, unless told).

    Parameters
    ----------
    result : CalibrationResult
        A calibration.
    path : str or pathlib.Path
        The ``.urdf`` file.
    overwrite : bool, default False
        Replace an existing file.

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> import numpy as np, tempfile, pathlib
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.calibration import CalibrationModel, calibrate, simulate_measurements
    >>> ur10 = SerialManipulator.from_urdf("ur10")
    >>> model = CalibrationModel(ur10)
    >>> truth = np.zeros(len(model.names)); truth[model.index("base.z")] = 0.9
    >>> q = np.random.default_rng(1).uniform(-2, 2, (20, 6))
    >>> res = calibrate(ur10, simulate_measurements(model, truth, q, "pose"))
    >>> out = write_calibrated_urdf(res, pathlib.Path(tempfile.mkdtemp()) / "ur10.urdf")
    >>> back = SerialManipulator.from_urdf(out)
    >>> bool(np.allclose(back.pose(q), model.tool_pose(truth, q), atol=1e-9))
    True
    """
    out = check_output_file(path, overwrite=overwrite)
    return atomic_write(out, calibrated_urdf(result), overwrite=overwrite)
