"""Write a :class:`SerialManipulator` as a URDF file (kinematics, limits, its inertials).

The file has one link per joint frame (``<robot>_link0`` the base, then the child link of
each joint, named after the joint) so that the link frames are the joint frames in which
:attr:`SerialManipulator.link_parameters` are expressed; Pinocchio reads it back to the same
dynamics. Visual and collision geometry are not written. Drive terms (friction, rotor
inertia) have no place in URDF's ``<inertial>`` and are listed in a comment. The tool frame
becomes a link ``tool`` on a fixed joint.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np

from rplik._atomic import atomic_write
from rplik.robots._pin import require_pinocchio

__all__ = ["urdf_element", "write_urdf"]


def _fmt(values: Any) -> str:
    return " ".join(f"{float(v):.17g}" for v in np.ravel(values))


def write_urdf(
    robot: Any, path: str | Path, name: str | None = None, *, overwrite: bool = False
) -> Path:
    """Write ``robot`` with its current inertial parameters to ``path`` (returns the path).

    Parameters
    ----------
    robot : SerialManipulator
        The model (e.g. ``consistent.robot`` from a consistent identification).
    path : str or pathlib.Path
        Output ``.urdf`` file.
    name : str, optional
        The URDF robot name (default the model's name or ``"robot"``).
    overwrite : bool, default False
        Replace an existing file (written atomically either way: :mod:`rplik._atomic`).
    """
    root = urdf_element(robot, name)
    return atomic_write(
        Path(path), ET.tostring(root, encoding="unicode") + "\n", overwrite=overwrite
    )


def urdf_element(robot: Any, name: str | None = None) -> ET.Element:
    """The ``<robot>`` element :func:`write_urdf` writes (to add links to before writing).

    Parameters
    ----------
    robot : SerialManipulator
        The model.
    name : str, optional
        The URDF robot name (default the model's name or ``"robot"``).

    Returns
    -------
    xml.etree.ElementTree.Element
        Indented; the tool frame is the link ``tool``.
    """
    pin = require_pinocchio()
    model = robot.model
    rname = name or robot.name or "robot"
    root = ET.Element("robot", name=rname)
    drive = ", ".join(
        f"{n}={v:.6g}"
        for n, v in zip(
            robot.drive_parameter_names,
            robot.dynamic_parameters[10 * robot.n_joints :],
            strict=True,
        )
    )
    root.append(ET.Comment(f" written by rplik; drive terms (not in URDF): {drive or 'none'} "))
    links = [f"{rname}_link0"]
    ET.SubElement(root, "link", name=links[0])
    for jid in range(1, model.njoints):
        jname = model.names[jid]
        child = f"{jname}_link"
        links.append(child)
        link = ET.SubElement(root, "link", name=child)
        inertia = model.inertias[jid]
        if inertia.mass > 0:
            inertial = ET.SubElement(link, "inertial")
            ET.SubElement(inertial, "origin", xyz=_fmt(inertia.lever), rpy="0 0 0")
            ET.SubElement(inertial, "mass", value=f"{float(inertia.mass):.17g}")
            i = np.array(inertia.inertia)
            ET.SubElement(
                inertial,
                "inertia",
                ixx=f"{i[0, 0]:.17g}",
                ixy=f"{i[0, 1]:.17g}",
                ixz=f"{i[0, 2]:.17g}",
                iyy=f"{i[1, 1]:.17g}",
                iyz=f"{i[1, 2]:.17g}",
                izz=f"{i[2, 2]:.17g}",
            )
        k = jid - 1
        kind = "revolute" if robot.chain.revolute[k] else "prismatic"
        joint = ET.SubElement(root, "joint", name=jname, type=kind)
        placement = model.jointPlacements[jid]
        ET.SubElement(
            joint,
            "origin",
            xyz=_fmt(placement.translation),
            rpy=_fmt(pin.rpy.matrixToRpy(placement.rotation)),
        )
        ET.SubElement(joint, "parent", link=links[model.parents[jid]])
        ET.SubElement(joint, "child", link=child)
        ET.SubElement(joint, "axis", xyz=_fmt(robot.chain.axes[k]))
        lo, hi = np.clip(robot.joint_limits[k], -1e6, 1e6)
        ET.SubElement(
            joint,
            "limit",
            lower=f"{lo:.17g}",
            upper=f"{hi:.17g}",
            effort=f"{min(float(robot.effort_limits[k]), 1e9):.17g}",
            velocity=f"{min(float(robot.velocity_limits[k]), 1e9):.17g}",
        )
    tool = model.frames[robot.tool_frame_id]
    ET.SubElement(root, "link", name="tool")
    fixed = ET.SubElement(root, "joint", name="tool_joint", type="fixed")
    ET.SubElement(
        fixed,
        "origin",
        xyz=_fmt(tool.placement.translation),
        rpy=_fmt(pin.rpy.matrixToRpy(tool.placement.rotation)),
    )
    ET.SubElement(fixed, "parent", link=links[tool.parentJoint])
    ET.SubElement(fixed, "child", link="tool")
    ET.indent(root)
    return root
