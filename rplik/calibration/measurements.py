"""Calibration measurements: joint values with what an external sensor saw at each pose.

A :class:`Measurements` holds ``n`` poses of the robot (rows, in the order of the file they
came from) and, per pose, any of: the positions of marker points (a tracker, a laser, a
camera's pose translation), the orientation of the tool frame (a camera's pose rotation),
and the index of a plane the contact point lies on (planar constraints). Missing marker
positions are NaN.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik.exceptions import DataFormatError, ParameterError, ShapeError

__all__ = ["MEASURES", "Measurements"]

#: What a measurement set can hold; ``rplik calibrate --measure`` picks among them.
MEASURES: tuple[str, ...] = ("pose", "position", "plane")


@dataclass(frozen=True, eq=False)
class Measurements:
    """Poses of a robot with their external measurements.

    Parameters
    ----------
    q : array_like, shape (n, n_joints)
        Joint values (rad, m), one row per pose.
    joint_names : sequence of str
        The joints of ``q``'s columns (checked against the model).
    positions : array_like, shape (n, m, 3), optional
        Marker points in the measurement frame, m (NaN where a marker was not seen).
    rotations : array_like, shape (n, 3, 3), optional
        Orientation of the tool frame in the measurement frame.
    planes : array_like of int, shape (n,), optional
        Index (from 0) of the plane the contact point lies on at each pose, -1 for none.
    plane_marker : int, default 0
        Which marker point is the contact point of the planar constraints.
    source : str, default "data"
        Where the rows came from (a file name), for messages.
    rows : array_like of int, shape (n,), optional
        Each pose's line in ``source`` (default 1, 2, ...), for messages and reports.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.calibration import Measurements
    >>> m = Measurements(np.zeros((4, 2)), ("j1", "j2"), positions=np.zeros((4, 1, 3)))
    >>> m.n_poses, m.kinds, m.subset([0, 2]).rows.tolist()
    (4, ('position',), [1, 3])
    """

    q: NDArray[np.float64]
    joint_names: tuple[str, ...]
    positions: NDArray[np.float64] | None = None
    rotations: NDArray[np.float64] | None = None
    planes: NDArray[np.intp] | None = None
    plane_marker: int = 0
    source: str = "data"
    rows: NDArray[np.intp] = field(default=None)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        owner = "Measurements"
        q = np.asarray(self.q, dtype=float)
        if q.ndim != 2:
            raise ShapeError(f"The 'q' argument of {owner} must be (n, n_joints). Got {q.shape}.")
        n = q.shape[0]
        names = tuple(str(x) for x in self.joint_names)
        if len(names) != q.shape[1]:
            raise ShapeError(
                f"{self.source}: {q.shape[1]} joint columns but {len(names)} joint names."
            )
        if not np.all(np.isfinite(q)):
            r, c = np.argwhere(~np.isfinite(q))[0]
            raise DataFormatError(f"{self.source}: joint {names[c]!r} is not finite at row {r}.")
        object.__setattr__(self, "q", q)
        object.__setattr__(self, "joint_names", names)
        if self.positions is not None:
            pos = np.asarray(self.positions, dtype=float)
            if pos.ndim != 3 or pos.shape[0] != n or pos.shape[2] != 3:
                raise ShapeError(
                    f"The 'positions' argument of {owner} must have shape ({n}, m, 3). "
                    f"Got {pos.shape} instead."
                )
            if np.any(np.isinf(pos)):
                raise DataFormatError(f"{self.source}: a marker position is infinite.")
            object.__setattr__(self, "positions", pos)
        if self.rotations is not None:
            rot = np.asarray(self.rotations, dtype=float)
            if rot.shape != (n, 3, 3):
                raise ShapeError(
                    f"The 'rotations' argument of {owner} must have shape ({n}, 3, 3). "
                    f"Got {rot.shape} instead."
                )
            err = np.abs(np.einsum("nab,nac->nbc", rot, rot) - np.eye(3)).max(axis=(1, 2))
            if not np.all(err < 1e-6):
                bad = int(np.argmax(err))
                raise DataFormatError(
                    f"{self.source}: the orientation of row {bad} is not a rotation "
                    f"(|R^T R - I| = {err[bad]:.3g})."
                )
            object.__setattr__(self, "rotations", rot)
        if self.planes is not None:
            pl = np.asarray(self.planes)
            if pl.shape != (n,) or pl.dtype.kind not in "iu":
                raise ShapeError(
                    f"The 'planes' argument of {owner} must be {n} integers. Got {pl.shape}."
                )
            object.__setattr__(self, "planes", pl.astype(np.intp))
        if self.positions is None and self.rotations is None and self.planes is None:
            raise ParameterError(f"{self.source}: no positions, orientations or planes.")
        rows = np.arange(1, n + 1) if self.rows is None else np.asarray(self.rows, dtype=np.intp)
        if rows.shape != (n,):
            raise ShapeError(f"The 'rows' argument of {owner} must have {n} entries.")
        object.__setattr__(self, "rows", rows)

    @property
    def n_poses(self) -> int:
        """Number of poses."""
        return int(self.q.shape[0])

    @property
    def n_markers(self) -> int:
        """Number of marker points measured (0 without positions)."""
        return 0 if self.positions is None else int(self.positions.shape[1])

    @property
    def n_planes(self) -> int:
        """Number of distinct planes (``max index + 1``; 0 without planes)."""
        if self.planes is None or not np.any(self.planes >= 0):
            return 0
        return int(self.planes.max()) + 1

    @property
    def kinds(self) -> tuple[str, ...]:
        """Which of :data:`MEASURES` the set holds (``"pose"`` = positions and orientations)."""
        out = []
        if self.rotations is not None:
            out.append("pose")
        elif self.positions is not None:
            out.append("position")
        if self.planes is not None:
            out.append("plane")
        return tuple(out)

    def subset(self, index: ArrayLike) -> Measurements:
        """The poses ``index`` (integers or a boolean mask), in that order."""
        idx = np.arange(self.n_poses)[np.asarray(index)]

        def take(a: Any) -> Any:
            return None if a is None else a[idx]

        return Measurements(
            self.q[idx],
            self.joint_names,
            positions=take(self.positions),
            rotations=take(self.rotations),
            planes=take(self.planes),
            plane_marker=self.plane_marker,
            source=self.source,
            rows=self.rows[idx],
        )

    def only(self, measure: str) -> Measurements:
        """The same poses keeping one kind: ``"pose"``, ``"position"`` or ``"plane"``.

        ``"position"`` drops the orientations; ``"pose"`` needs both positions and
        orientations and keeps the first marker only (the tool origin of a pose sensor).

        Raises
        ------
        ParameterError
            If the set does not hold what ``measure`` needs (the message names the source).
        """
        if measure not in MEASURES:
            raise ParameterError(
                f"The 'measure' parameter must be one of {', '.join(MEASURES)}. Got {measure!r}."
            )
        need = {"pose": ("positions", "rotations"), "position": ("positions",)}
        for attr in need.get(measure, ("planes",)):
            if getattr(self, attr) is None:
                raise ParameterError(
                    f"{self.source}: measure={measure!r} needs {attr}, which the data lack."
                )
        return Measurements(
            self.q,
            self.joint_names,
            positions=(
                self.positions[:, :1]
                if measure == "pose" and self.positions is not None
                else self.positions
                if measure == "position"
                else None
            ),
            rotations=self.rotations if measure == "pose" else None,
            planes=self.planes if measure == "plane" else None,
            plane_marker=self.plane_marker if measure == "plane" else 0,
            source=self.source,
            rows=self.rows,
        )
