"""Calibration measurement files: rplik's columns, or a foreign file read through a column map.

rplik's own layout (one row per pose; column names carry their unit):

* one joint column per model joint, named ``<joint>_rad`` (revolute) or ``<joint>_m``
  (prismatic) after the model's joint names;
* marker ``k`` (from 1): ``p<k>x_m, p<k>y_m, p<k>z_m`` (the point in the measurement frame);
* the tool frame's orientation: ``roll_rad, pitch_rad, yaw_rad`` (``R = Rz(yaw) Ry(pitch)
  Rx(roll)``, the URDF convention);
* planar contacts: ``plane`` (the plane's number from 1; empty or 0 for none).

A :class:`PoseColumns` map reads another layout: which columns are the joints (by the model's
joint names), the markers, the orientation, and which columns are deliberately left out and
why (:mod:`rplik.calibration.maps` has the FIGAROH examples' UR10 and TIAGo files). Every
problem names the file, the line and the column; files are data (read with :mod:`csv`).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from rplik.calibration.measurements import Measurements
from rplik.exceptions import DataFormatError

__all__ = ["PoseColumns", "load_measurements", "save_measurements"]


@dataclass(frozen=True)
class PoseColumns:
    """How the columns of a foreign measurement file map onto a calibration's data.

    Parameters
    ----------
    joints : mapping of str to str, or "names"
        File column -> model joint name; ``"names"``: the file names its joint columns
        after the model's joints (no unit suffix).
    markers : sequence of (str, str, str)
        The x, y, z columns of each marker point, in order.
    orientation : (str, str, str), optional
        Roll, pitch, yaw columns of the tool frame (``R = Rz(yaw) Ry(pitch) Rx(roll)``).
    plane : str, optional
        The plane-number column.
    length_scale : float, default 1.0
        Factor from the file's length unit to metres (``1e-3`` for mm).
    angle_scale : float, default 1.0
        Factor from the file's angle unit to radians (``pi / 180`` for degrees).
    ignore : mapping of str to str, optional
        Columns left out, each with the reason (printed by ``rplik calibrate``).
    duplicates : mapping of str to str, optional
        Column -> the column it must equal in every row (checked on load, then ignored):
        e.g. a fourth marker that a rigid-body export fills with the third's values.
    name : str
        A label.

    Examples
    --------
    >>> cmap = PoseColumns(joints="names", markers=[("x", "y", "z")], length_scale=1e-3)
    >>> cmap.describe()["x"]
    'marker 1 x (x 0.001 to m)'
    """

    joints: Mapping[str, str] | str = "names"
    markers: Sequence[tuple[str, str, str]] = ()
    orientation: tuple[str, str, str] | None = None
    plane: str | None = None
    length_scale: float = 1.0
    angle_scale: float = 1.0
    ignore: Mapping[str, str] = field(default_factory=dict)
    duplicates: Mapping[str, str] = field(default_factory=dict)
    name: str = ""

    def describe(self) -> dict[str, str]:
        """What each named column becomes (markers, orientation, plane, ignored)."""
        out: dict[str, str] = {}
        for k, cols in enumerate(self.markers):
            for axis, col in zip("xyz", cols, strict=True):
                out[col] = f"marker {k + 1} {axis} (x {self.length_scale:g} to m)"
        if self.orientation:
            for what, col in zip(("roll", "pitch", "yaw"), self.orientation, strict=True):
                out[col] = f"tool {what} (x {self.angle_scale:g} to rad)"
        if self.plane:
            out[self.plane] = "plane number"
        for col, why in self.ignore.items():
            out[col] = f"ignored: {why}"
        for col, other in self.duplicates.items():
            out[col] = f"ignored: equals {other} in every row (checked)"
        return out


def _native(joint_names: Sequence[str], header: Sequence[str]) -> PoseColumns:
    """The layout of rplik's own files: the markers and joints the header holds."""
    markers = []
    k = 1
    while f"p{k}x_m" in header:
        markers.append((f"p{k}x_m", f"p{k}y_m", f"p{k}z_m"))
        k += 1
    orient = ("roll_rad", "pitch_rad", "yaw_rad")
    has_orient = all(c in header for c in orient)
    joints = {}
    for name in joint_names:
        for suffix in ("_rad", "_m"):
            if f"{name}{suffix}" in header:
                joints[f"{name}{suffix}"] = name
    return PoseColumns(
        joints=joints,
        markers=markers,
        orientation=orient if has_orient else None,
        plane="plane" if "plane" in header else None,
        name="rplik",
    )


def _read(path: Path) -> tuple[list[str], list[list[str]]]:
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except OSError as exc:
        raise DataFormatError(f"Cannot read the measurement file {str(path)!r}: {exc}") from exc
    except (UnicodeDecodeError, csv.Error) as exc:
        raise DataFormatError(f"{path}: not a CSV text file ({exc}).") from exc
    rows = [r for r in rows if r and not r[0].startswith("#")]
    if not rows:
        raise DataFormatError(f"{path}: the file is empty (no header line).")
    return [h.strip() for h in rows[0]], rows[1:]


def load_measurements(
    path: str | Path,
    robot: Any,
    *,
    columns: PoseColumns | None = None,
    measure: str | None = None,
) -> Measurements:
    """Read a measurement file for ``robot`` (rplik's layout, or through ``columns``).

    Parameters
    ----------
    path : str or pathlib.Path
        The CSV file.
    robot : SerialManipulator
        The model whose joints the file must hold.
    columns : PoseColumns, optional
        A foreign layout (:mod:`rplik.calibration.maps`); default rplik's.
    measure : {"pose", "position", "plane"}, optional
        Keep one kind (:meth:`Measurements.only`); default everything the file holds.

    Returns
    -------
    Measurements

    Raises
    ------
    DataFormatError
        If the file is unreadable, a joint of the model has no column, a column of the
        layout is missing, the joint columns do not match the model's joints (their count or
        names), a value is not a finite number (naming the line and the column), or a
        duplicate column differs from its original.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.robots.tables import rpp_dh
    >>> from rplik import CylindricalManipulator
    >>> rows, links = rpp_dh(CylindricalManipulator())
    >>> rpp = SerialManipulator.from_dh(rows, links=links)
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "m.csv"
    >>> _ = f.write_text("theta1_rad,d2_m,d3_m,p1x_m,p1y_m,p1z_m\\n0.1,0.2,0.3,0.5,0.1,0.4\\n")
    >>> load_measurements(f, rpp).positions.shape
    (1, 1, 3)
    """
    p = Path(path)
    header, rows = _read(p)
    names = tuple(robot.joint_names)
    cmap = _native(names, header) if columns is None else columns
    where = str(p)
    dup_h = [h for h in header if header.count(h) > 1]
    if dup_h:
        raise DataFormatError(f"{where}: the header repeats the column(s) {sorted(set(dup_h))}.")
    if isinstance(cmap.joints, str):
        joint_cols = {n: n for n in names if n in header}
        wanted = {n: n for n in names}
    else:
        joint_cols = {c: j for c, j in cmap.joints.items() if c in header}
        wanted = dict(cmap.joints)
    used = set(cmap.describe())
    other = [h for h in header if h not in used and h not in joint_cols]
    missing = [j for j in names if j not in joint_cols.values()]
    label = f" {robot.name!r}" if getattr(robot, "name", "") else ""
    if missing or other:
        file_joints = [*joint_cols, *other]
        if missing and other:
            raise DataFormatError(
                f"{where}: its joint columns do not match the model{label}: the "
                f"file has {len(file_joints)} ({', '.join(file_joints)}), the model "
                f"{len(names)} joints ({', '.join(names)}); no column for "
                f"{', '.join(missing)}."
            )
        if missing:
            expect = ", ".join(c for c, j in wanted.items() if j in missing) or ", ".join(missing)
            raise DataFormatError(
                f"{where}: no column for the model's joint(s) {', '.join(missing)} "
                f"(expected {expect}); the file's columns: {', '.join(header)}."
            )
        raise DataFormatError(
            f"{where}: unknown column(s) {', '.join(other)}: not a joint of the model "
            f"({', '.join(names)}) nor a measurement of the layout {cmap.name or 'given'!r}. "
            "Name the joints as the model does, or list the column as ignored."
        )
    need = [c for cols in cmap.markers for c in cols]
    need += list(cmap.orientation or ()) + ([cmap.plane] if cmap.plane else [])
    need += list(cmap.duplicates) + list(cmap.duplicates.values())
    absent = [c for c in need if c not in header]
    if absent:
        raise DataFormatError(
            f"{where}: the layout {cmap.name or 'given'!r} needs the column(s) "
            f"{', '.join(absent)}, which the file lacks; its columns: {', '.join(header)}."
        )
    col = {h: i for i, h in enumerate(header)}
    problems: list[str] = []

    def number(row: list[str], line: int, name: str, allow_empty: bool = False) -> float:
        i = col[name]
        text = row[i].strip() if i < len(row) else ""
        if text == "" and allow_empty:
            return math.nan
        try:
            value = float(text)
        except ValueError:
            problems.append(f"{where}, line {line}, column {name!r}: {text!r} is not a number")
            return math.nan
        if not math.isfinite(value):
            problems.append(f"{where}, line {line}, column {name!r}: {text!r} is not finite")
        return value

    n = len(rows)
    order = [next(c for c, j in joint_cols.items() if j == name) for name in names]
    q = np.empty((n, len(names)))
    pos = np.empty((n, len(cmap.markers), 3)) if cmap.markers else None
    rpy = np.empty((n, 3)) if cmap.orientation else None
    plane = np.full(n, -1, dtype=np.intp) if cmap.plane else None
    lines = np.arange(2, n + 2)
    for k, row in enumerate(rows):
        line = int(lines[k])
        if len(row) != len(header):
            problems.append(
                f"{where}, line {line}: {len(row)} fields, the header has {len(header)}"
            )
            continue
        q[k] = [number(row, line, c) for c in order]
        if pos is not None:
            for m, cols in enumerate(cmap.markers):
                pos[k, m] = [cmap.length_scale * number(row, line, c, True) for c in cols]
        if rpy is not None and cmap.orientation:
            rpy[k] = [cmap.angle_scale * number(row, line, c) for c in cmap.orientation]
        if plane is not None and cmap.plane:
            v = number(row, line, cmap.plane, True)
            plane[k] = -1 if math.isnan(v) or v == 0 else int(v) - 1
        for dcol, orig in cmap.duplicates.items():
            a, b = number(row, line, dcol, True), number(row, line, orig, True)
            if not (a == b or (math.isnan(a) and math.isnan(b))):
                problems.append(
                    f"{where}, line {line}: column {dcol!r} ({a!r}) differs from {orig!r} "
                    f"({b!r}); the layout {cmap.name!r} reads it as a copy"
                )
    if problems:
        raise DataFormatError(f"{where}: {len(problems)} problem(s)", problems[:20])
    if n == 0:
        raise DataFormatError(f"{where}: the file has a header but no rows.")
    rot = None
    if rpy is not None:
        from rplik.calibration._factors import elementary

        rot = np.array(
            [
                (elementary("rz", y) @ elementary("ry", pp) @ elementary("rx", r))[:3, :3]
                for r, pp, y in rpy
            ]
        )
    meas = Measurements(
        q, names, positions=pos, rotations=rot, planes=plane, source=where, rows=lines
    )
    return meas if measure is None else meas.only(measure)


def save_measurements(
    meas: Measurements, path: str | Path, robot: Any = None, *, overwrite: bool = False
) -> Path:
    """Write ``meas`` in rplik's layout (atomically; refuses an existing file unless told).

    Parameters
    ----------
    meas : Measurements
        The data (its joint names become the joint columns' names).
    path : str or pathlib.Path
        The CSV file.
    robot : SerialManipulator, optional
        Gives each joint its unit (``_m`` for a prismatic joint); default every joint ``_rad``.
    overwrite : bool, default False
        Replace an existing file.

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> import tempfile, pathlib, numpy as np
    >>> m = Measurements(np.zeros((2, 1)), ("j1",), positions=np.ones((2, 1, 3)))
    >>> out = save_measurements(m, pathlib.Path(tempfile.mkdtemp()) / "m.csv")
    >>> out.read_text().splitlines()[0]
    'j1_rad,p1x_m,p1y_m,p1z_m'
    """
    import pinocchio as pin

    from rplik._atomic import atomic_open

    revolute = [True] * len(meas.joint_names) if robot is None else list(robot.chain.revolute)
    header = [f"{n}_{'rad' if r else 'm'}" for n, r in zip(meas.joint_names, revolute, strict=True)]
    for k in range(meas.n_markers):
        header += [f"p{k + 1}x_m", f"p{k + 1}y_m", f"p{k + 1}z_m"]
    if meas.rotations is not None:
        header += ["roll_rad", "pitch_rad", "yaw_rad"]
    if meas.planes is not None:
        header.append("plane")
    with atomic_open(Path(path), "w", overwrite=overwrite, newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        for k in range(meas.n_poses):
            row = [repr(float(v)) for v in meas.q[k]]
            if meas.positions is not None:
                row += ["" if math.isnan(v) else repr(float(v)) for v in meas.positions[k].ravel()]
            if meas.rotations is not None:
                row += [repr(float(v)) for v in pin.rpy.matrixToRpy(meas.rotations[k])]
            if meas.planes is not None:
                row.append(str(int(meas.planes[k]) + 1) if meas.planes[k] >= 0 else "")
            writer.writerow(row)
    return Path(path)
