r"""Which calibration parameters the measurements determine: pivoted QR of the Jacobian.

The weighted Jacobian ``J`` of the residuals (:mod:`rplik.calibration.objective`) stacked
over many poses is factored as ``J P = Q R`` with column pivoting, on columns scaled to unit
norm (so metres and radians compare). The pivots are taken group by group, in the order of
:data:`rplik.calibration.model.GROUPS` after any parameter named explicitly (joint offsets,
then the base frame, markers, tool frame, planes, and the joints' geometry last), and within a
group the column with the largest part orthogonal to the columns already kept goes first
(a tie, to 1e-9, goes to the parameter that comes first in the model); a parameter named one
by one comes before every group, so it is refused only when it has no effect or duplicates
another named one. A column is kept when
that part, ``|R_kk|``, exceeds ``tolerance`` (default ``1e-8``, relative to the column's own
norm, stated in :attr:`Identifiability.tolerance`); every other column is a combination of the
kept ones, and the report says which (``tool.ry = 1 * wrist_3_joint.offset``: a turn of the
tool about the UR10's last axis and that joint's offset move the tool alike, only their sum is
seen), just as the
dynamic base parameters of :func:`rplik.robots.base_parameters` are regrouped. A column of
zeros is a parameter the measurements do not depend on at all (the tool's orientation when
only one point is measured).

The parameters asked for are named as :mod:`rplik.calibration.unknowns` says
(:func:`~rplik.calibration.unknowns.resolve_unknowns`,
:func:`~rplik.calibration.unknowns.default_unknowns`; both still import from here). The structural analysis
runs on ``n_random`` random configurations inside the joint limits
(seeded); :func:`check_pose_set` then asks whether a given pose set determines every
structurally identifiable parameter, and names the ones it does not.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rplik.calibration.measurements import Measurements
from rplik.calibration.model import GROUPS, CalibrationModel
from rplik.calibration.unknowns import default_unknowns, resolve_unknowns
from rplik.exceptions import DataFormatError, ParameterError

__all__ = [
    "Identifiability",
    "check_pose_set",
    "identifiable_parameters",
    "pivoted_selection",
    "structural_measurements",
]


@dataclass(frozen=True)
class Identifiability:
    """The identifiable calibration parameters and why the others are not.

    Attributes
    ----------
    kept : tuple of str
        The parameters estimated, in the model's order.
    dropped : dict of str to str
        Each parameter asked for but not estimated, with the reason.
    combinations : dict of str to dict of str to float
        For each dropped parameter whose column is a combination of kept ones, the
        coefficients (its column = sum of coefficient x kept column, each in its own unit).
    ratios : dict of str to float
        ``|R_kk|`` of each kept parameter: the share of its unit column orthogonal to the
        parameters kept before it (1 = independent of them; just above ``tolerance`` =
        barely determined).
    tolerance : float
        The threshold on ``|R_kk|``.
    n_rows : int
        Rows of the Jacobian analysed.

    Examples
    --------
    >>> ident = Identifiability(("a",), {"b": "no effect"}, {}, {"a": 1.0}, 1e-8, 10)
    >>> print(ident)
    kept (1, |R_kk| > 1e-08 of unit columns): a
    dropped b: no effect
    """

    kept: tuple[str, ...]
    dropped: dict[str, str]
    combinations: dict[str, dict[str, float]]
    ratios: dict[str, float]
    tolerance: float
    n_rows: int

    def __str__(self) -> str:
        lines = [
            f"kept ({len(self.kept)}, |R_kk| > {self.tolerance:g} of unit columns): "
            + ", ".join(self.kept)
        ]
        lines += [f"dropped {k}: {v}" for k, v in self.dropped.items()]
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (kept with their ``|R_kk|``, dropped with reasons, tolerance)."""
        return {
            "tolerance": self.tolerance,
            "rule": "pivoted QR of the unit-scaled Jacobian, group by group; kept if "
            "|R_kk| > tolerance",
            "rows": self.n_rows,
            "kept": {k: self.ratios[k] for k in self.kept},
            "dropped": dict(self.dropped),
            "combinations": {k: dict(v) for k, v in self.combinations.items()},
        }


def pivoted_selection(
    J: NDArray[np.float64],
    columns: Sequence[int],
    priority: Sequence[int],
    tolerance: float,
) -> tuple[list[int], dict[int, float], dict[int, float], set[int]]:
    """Group-ordered pivoted QR (Gram-Schmidt, twice) of the unit-scaled ``J[:, columns]``.

    Parameters
    ----------
    J : numpy.ndarray, shape (N, p)
        The Jacobian.
    columns : sequence of int
        Candidate columns.
    priority : sequence of int
        Group rank of each candidate (lower goes first).
    tolerance : float
        Keep a column while its orthogonal part exceeds this.

    Returns
    -------
    kept : list of int
        Kept columns, in pivot order.
    ratios : dict of int to float
        ``|R_kk|`` of each kept column.
    left : dict of int to float
        Each candidate not kept with the norm of its part orthogonal to the kept ones.
    zero : set of int
        The candidates whose column is zero (below ``tolerance`` times the largest column).

    Examples
    --------
    >>> import numpy as np
    >>> J = np.array([[1.0, 2.0, 0.0], [0.0, 0.0, 1.0], [1.0, 2.0, 1.0]])
    >>> kept, ratios, left, zero = pivoted_selection(J, [0, 1, 2], [0, 0, 1], 1e-8)
    >>> kept, sorted(left), zero
    ([0, 2], [1], set())
    """
    cols = list(columns)
    norms = np.linalg.norm(J[:, cols], axis=0)
    # a column below tolerance x the largest is round-off of an exact zero (a rotation about
    # an axis through the point seen): scaled to unit norm it would look like information
    norms = np.where(norms > tolerance * (norms.max() if norms.size else 0.0), norms, 0.0)
    scale = np.where(norms > 0, norms, 1.0)
    A = J[:, cols] / scale
    rank_of = np.asarray(priority)
    kept: list[int] = []
    ratios: dict[int, float] = {}
    active = np.array([norms[i] > 0 for i in range(len(cols))])
    residual = np.where(active, 1.0, 0.0)
    while True:
        live = active & (residual > tolerance)
        if not live.any():
            break
        level = rank_of[live].min()
        cand = np.flatnonzero(live & (rank_of == level))
        best = residual[cand].max()
        pick = int(cand[residual[cand] >= best * (1 - 1e-9)].min())
        qv = A[:, pick] / np.linalg.norm(A[:, pick])
        for _ in range(2):  # Gram-Schmidt twice: orthogonal to working precision
            A = A - np.outer(qv, qv @ A)
        kept.append(cols[pick])
        ratios[cols[pick]] = float(best)
        active[pick] = False
        residual = np.linalg.norm(A, axis=0)
    left = {cols[i]: float(residual[i]) for i in np.flatnonzero(active)}
    zero = {c for i, c in enumerate(cols) if norms[i] == 0}
    left.update(dict.fromkeys(zero, 0.0))
    return kept, ratios, left, zero


def structural_measurements(
    model: CalibrationModel,
    meas: Measurements,
    n_random: int,
    seed: int,
    delta: NDArray[np.float64] | None = None,
) -> Measurements:
    """Random configurations with the same kinds of measurement as ``meas`` (noise-free).

    Positions of the same markers and orientations where ``meas`` has them, and each random
    pose assigned to ``meas``'s planes in turn, one joint moved until its contact point lies on
    the plane (:func:`rplik.calibration.simulate.touch_plane`; those that cannot are left
    out); configurations uniform in the joint limits
    (``[-pi, pi]`` where unlimited), seeded; the measured values are the model's own at
    ``delta`` (default nominal).

    Parameters
    ----------
    model : CalibrationModel
        The model.
    meas : Measurements
        Whose kinds of measurement to copy.
    n_random : int
        Number of configurations.
    seed : int
        Their seed.
    delta : numpy.ndarray, optional
        Errors from the nominal values (default zeros).

    Returns
    -------
    Measurements

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.calibration import CalibrationModel, Measurements
    >>> ur10 = SerialManipulator.from_urdf("ur10")
    >>> meas = Measurements(np.zeros((1, 6)), ur10.joint_names, positions=np.zeros((1, 1, 3)))
    >>> structural_measurements(CalibrationModel(ur10), meas, 5, 0).positions.shape
    (5, 1, 3)
    """
    from rplik.calibration.simulate import touch_plane
    from rplik.robots.base import random_states

    q = random_states(model.robot, n_random, seed)[0]
    d = np.zeros(len(model.names)) if delta is None else delta
    planes = None
    if meas.planes is not None and meas.n_planes:
        # contacts lie on their planes (off them, the plane rows see more than real data can)
        planes = np.arange(n_random) % meas.n_planes
        normals = model.plane_normals / np.linalg.norm(model.plane_normals, axis=1)[:, None]
        offsets = model.nominal[model.plane_parameters[:, 2]] + d[model.plane_parameters[:, 2]]
        rows = [
            touch_plane(
                model, d, q[k], normals[planes[k]], offsets[planes[k]], 1, meas.plane_marker
            )
            for k in range(n_random)
        ]
        ok = np.array([r is not None for r in rows])
        q = np.array([r for r in rows if r is not None])
        planes = planes[ok]
    ev = model.evaluate(d, q, jacobian=False)
    m = meas.n_markers
    return Measurements(
        q,
        meas.joint_names,
        positions=ev.points[:, :m] if m else None,
        rotations=ev.tool[:, :3, :3] if meas.rotations is not None else None,
        planes=planes,
        plane_marker=meas.plane_marker,
        source=f"{len(q)} random configurations (seed {seed})",
    )


def identifiable_parameters(
    model: CalibrationModel,
    meas: Measurements,
    unknowns: Sequence[str] | None = None,
    *,
    sigma: dict[str, float] | None = None,
    n_random: int = 100,
    seed: int = 0,
    tolerance: float = 1e-8,
    delta: NDArray[np.float64] | None = None,
) -> Identifiability:
    """The parameters among ``unknowns`` that measurements of ``meas``'s kinds determine.

    Parameters
    ----------
    model : CalibrationModel
        The model.
    meas : Measurements
        Sets the kinds of measurement (markers, orientation, planes) and their weights.
    unknowns : sequence of str, optional
        What to estimate (:func:`resolve_unknowns`); default :func:`default_unknowns`.
    sigma : dict, optional
        Standard deviation per kind (the weights of the rows).
    n_random : int, default 100
        Random configurations of the structural analysis.
    seed : int, default 0
        Their seed.
    tolerance : float, default 1e-8
        Threshold on ``|R_kk|`` of the unit-scaled columns.
    delta : numpy.ndarray, optional
        Where to linearise (default: the nominal model).

    Returns
    -------
    Identifiability

    Raises
    ------
    ParameterError
        If a parameter named one by one in ``unknowns`` is not identifiable (the message
        names it and says with which parameters it is confounded).

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.calibration import CalibrationModel, Measurements
    >>> ur10 = SerialManipulator.from_urdf("ur10")
    >>> model = CalibrationModel(ur10)
    >>> poses = Measurements(np.zeros((1, 6)), ur10.joint_names,
    ...                      positions=np.zeros((1, 1, 3)), rotations=np.eye(3)[None])
    >>> ident = identifiable_parameters(model, poses)
    >>> len(ident.kept), ident.dropped["tool.ry"]
    (30, 'confounded: tool.ry = 1 * wrist_3_joint.offset')
    """
    from rplik.calibration.objective import residuals

    unknowns = default_unknowns(meas) if unknowns is None else unknowns
    selected, explicit = resolve_unknowns(model, unknowns)
    d = np.zeros(len(model.names)) if delta is None else np.asarray(delta, dtype=float)
    synth = structural_measurements(model, meas, n_random, seed, d)
    J = residuals(model, synth, d, sigma).J
    assert J is not None
    ident = _analyse(model, J, selected, explicit, tolerance)
    for i in explicit:
        name = model.names[i]
        if name in ident.dropped:
            raise ParameterError(
                f"The parameter {name!r} was asked for, but measurements of this kind cannot "
                f"determine it: {ident.dropped[name]} (tolerance |R_kk| > {tolerance:g}). "
                "Leave it out, or name a group or pattern (which keeps what it can)."
            )
    return ident


def _analyse(
    model: CalibrationModel,
    J: NDArray[np.float64],
    selected: list[int],
    explicit: list[int],
    tolerance: float,
) -> Identifiability:
    rank = {g: k + 1 for k, g in enumerate(GROUPS)}
    priority = [0 if i in explicit else rank[model.groups[i]] for i in selected]
    kept, ratios, left, zero = pivoted_selection(J, selected, priority, tolerance)
    kept_sorted = sorted(kept)
    dropped: dict[str, str] = {}
    combos: dict[str, dict[str, float]] = {}
    if left:
        coef, *_ = np.linalg.lstsq(J[:, kept_sorted], J[:, sorted(left)], rcond=None)
        for col, c in zip(sorted(left), coef.T, strict=True):
            name = model.names[col]
            if col in zero:
                dropped[name] = (
                    "no effect on these measurements (its Jacobian column is zero, below "
                    f"{tolerance:g} of the largest)"
                )
                continue
            big = np.abs(c) > 1e-6 * np.abs(c).max()
            terms = {model.names[kept_sorted[k]]: float(c[k]) for k in np.flatnonzero(big)}
            combos[name] = terms
            text = " + ".join(f"{v:.4g} * {k}" for k, v in terms.items()).replace("+ -", "- ")
            dropped[name] = f"confounded: {name} = {text}"
    return Identifiability(
        kept=tuple(model.names[i] for i in kept_sorted),
        dropped=dropped,
        combinations=combos,
        ratios={model.names[i]: ratios[i] for i in kept},
        tolerance=float(tolerance),
        n_rows=int(J.shape[0]),
    )


def check_pose_set(
    model: CalibrationModel,
    meas: Measurements,
    ident: Identifiability,
    *,
    sigma: dict[str, float] | None = None,
    delta: NDArray[np.float64] | None = None,
) -> None:
    """Raise if the poses of ``meas`` do not determine every parameter ``ident`` keeps.

    Parameters
    ----------
    model : CalibrationModel
        The model.
    meas : Measurements
        The pose set.
    ident : Identifiability
        The structurally identifiable parameters.
    sigma : dict, optional
        Weights of the rows.
    delta : numpy.ndarray, optional
        Where to linearise (default nominal).

    Raises
    ------
    DataFormatError
        Naming the source, the parameters the poses leave undetermined and the joint
        columns that hold one value in every row; or when there are fewer residuals than
        parameters.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.calibration import CalibrationModel, Measurements
    >>> ur10 = SerialManipulator.from_urdf("ur10")
    >>> model = CalibrationModel(ur10)
    >>> q = np.zeros((40, 6)); q[:, 0] = np.linspace(-1, 1, 40)  # only joint 1 moves
    >>> pts = model.marker_points(np.zeros(len(model.names)), q)
    >>> meas = Measurements(q, ur10.joint_names, positions=pts, source="poses.csv")
    >>> ident = identifiable_parameters(model, meas, ["offsets"])
    >>> try:
    ...     check_pose_set(model, meas, ident)
    ... except Exception as exc:
    ...     print(str(exc)[:62])
    poses.csv: these 40 poses do not determine 2 of the 5 paramete
    """
    from rplik.calibration.objective import residuals

    d = np.zeros(len(model.names)) if delta is None else np.asarray(delta, dtype=float)
    res = residuals(model, meas, d, sigma)
    assert res.J is not None
    idx = [model.names.index(n) for n in ident.kept]
    if res.r.size < len(idx):
        raise DataFormatError(
            f"{meas.source}: {meas.n_poses} poses give {res.r.size} residuals, fewer than the "
            f"{len(idx)} parameters to calibrate; add poses or calibrate fewer parameters."
        )
    rank = {g: k + 1 for k, g in enumerate(GROUPS)}
    _, _, left, _ = pivoted_selection(
        res.J, idx, [rank[model.groups[i]] for i in idx], ident.tolerance
    )
    if not left:
        return
    names = [model.names[i] for i in sorted(left)]
    constant = [
        f"{name} (always {meas.q[0, j]:.6g})"
        for j, name in enumerate(meas.joint_names)
        if np.ptp(meas.q[:, j]) == 0
    ]
    hint = (
        f"; the joint column(s) {', '.join(constant)} hold one value in every row"
        if constant
        else ""
    )
    raise DataFormatError(
        f"{meas.source}: these {meas.n_poses} poses do not determine {len(names)} of the "
        f"{len(idx)} parameters to calibrate (|R_kk| <= {ident.tolerance:g}): "
        f"{', '.join(names)}{hint}. Add poses that move those joints, or leave the "
        "parameters out."
    )
