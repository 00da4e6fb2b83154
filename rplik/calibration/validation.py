"""k-fold cross-validation of a calibration: held-out position and orientation errors.

The poses are shuffled with a seeded permutation and split into ``folds`` nearly equal
folds (:func:`numpy.array_split`); each fold is held out in turn while the others calibrate
two models:

* **before**: the nominal joints with the frames fitted (the base, tool, markers and planes
  of the unknowns: the registration every calibration starts from, refined by the same
  solver);
* **after**: every unknown.

Each model is scored on the held-out poses: the 3-D distance of every measured point and the
angle of the orientation error. Several seeds repeat the split; the summaries are over every
held-out error of every seed (each pose counts once per seed). The identifiability analysis
is made once, on all the poses, and reused by every fold; a fold whose poses do not determine
a parameter raises, naming it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rplik._reduce import exact_sum, sum_of_squares
from rplik._validation import check_int
from rplik.calibration.measurements import Measurements
from rplik.calibration.result import CalibrationResult
from rplik.calibration.solve import calibrate
from rplik.calibration.unknowns import default_unknowns, frame_unknowns
from rplik.exceptions import ParameterError

__all__ = ["CrossValidation", "cross_validate", "error_summary"]


def error_summary(values: NDArray[np.float64], scale: float = 1.0) -> dict[str, float]:
    """Mean, RMS, median and maximum of the finite ``values`` times ``scale``.

    Parameters
    ----------
    values : numpy.ndarray
        Errors (NaN entries are left out).
    scale : float, default 1.0
        Unit factor (``1e3`` for mm from m).

    Returns
    -------
    dict
        ``mean``, ``rms``, ``median``, ``max``, ``n``.

    Examples
    --------
    >>> import numpy as np
    >>> error_summary(np.array([3.0, 4.0, np.nan]))
    {'mean': 3.5, 'rms': 3.5355339059327378, 'median': 3.5, 'max': 4.0, 'n': 2}
    """
    v = np.asarray(values, dtype=float).ravel()
    v = v[np.isfinite(v)] * scale
    if v.size == 0:
        return {
            "mean": float("nan"),
            "rms": float("nan"),
            "median": float("nan"),
            "max": float("nan"),
            "n": 0,
        }
    return {
        "mean": exact_sum(v) / v.size,
        "rms": float(np.sqrt(sum_of_squares(v) / v.size)),
        "median": float(np.median(v)),
        "max": float(v.max()),
        "n": int(v.size),
    }


@dataclass(frozen=True, eq=False)
class CrossValidation:
    """Held-out errors of a calibration before and after, over folds and seeds.

    Attributes
    ----------
    folds : int
        Number of folds.
    seeds : tuple of int
        Seeds of the splits.
    splits : list of list of numpy.ndarray
        For each seed, the held-out pose indices of each fold.
    position : dict of str to numpy.ndarray
        ``"before"`` and ``"after"``: held-out 3-D point errors (m), shape
        ``(len(seeds), n_poses, n_markers)`` (NaN where a marker was not seen).
    orientation : dict of str to numpy.ndarray or None
        ``"before"`` and ``"after"``: held-out orientation errors (rad),
        ``(len(seeds), n_poses)``; None without orientations.
    weights : numpy.ndarray, shape (len(seeds), n_poses)
        Robust weight each pose had in the "after" fits that trained on it (the mean over
        those fits); ones for the linear loss.
    rows : numpy.ndarray of int, shape (n_poses,)
        Each pose's row in the measurements' source.
    flagged : tuple of int
        Rows (in the measurements' source) that the robust loss flagged in any fit.
    unknowns : tuple of str
        The "after" model's unknowns (the "before" model's are their frames).
    results : list of CalibrationResult
        The "after" fit of every fold of every seed.
    settings : dict
        The calibration settings.

    Examples
    --------
    >>> import numpy as np
    >>> cv = CrossValidation(2, (0,), [[np.array([0]), np.array([1])]],
    ...                      {"before": np.ones((1, 2, 1)), "after": np.zeros((1, 2, 1))},
    ...                      None, np.ones((1, 2)), np.array([1, 2]), (), ("joints",), [], {})
    >>> cv.summary()["position_error_mm"]["before"]["mean"]
    1000.0
    """

    folds: int
    seeds: tuple[int, ...]
    splits: list[list[NDArray[np.intp]]]
    position: dict[str, NDArray[np.float64]]
    orientation: dict[str, NDArray[np.float64]] | None
    weights: NDArray[np.float64]
    rows: NDArray[np.intp]
    flagged: tuple[int, ...]
    unknowns: tuple[str, ...]
    results: list[CalibrationResult]
    settings: dict[str, Any]

    def summary(self) -> dict[str, Any]:
        """``position_error_mm`` and ``orientation_error_deg``, each ``before`` / ``after``.

        Each entry is :func:`error_summary` over every held-out error of every seed, plus
        ``per_seed`` (the same per seed).
        """
        out: dict[str, Any] = {
            "folds": self.folds,
            "seeds": list(self.seeds),
            "unknowns": list(self.unknowns),
        }
        kinds = [("position_error_mm", self.position, 1e3)]
        if self.orientation is not None:
            kinds.append(("orientation_error_deg", self.orientation, 180 / np.pi))
        for key, data, scale in kinds:
            out[key] = {}
            for when in ("before", "after"):
                entry = error_summary(data[when], scale)
                entry["per_seed"] = [error_summary(d, scale) for d in data[when]]
                out[key][when] = entry
        return out

    def pose_table(self) -> list[dict[str, Any]]:
        """Per pose: its row, the held-out errors before and after (mean over seeds), weight."""
        out = []
        for k, row in enumerate(self.rows):
            entry: dict[str, Any] = {"row": int(row)}
            for when in ("before", "after"):
                entry[f"position_{when}_mm"] = float(1e3 * np.nanmean(self.position[when][:, k]))
                if self.orientation is not None:
                    entry[f"orientation_{when}_deg"] = float(
                        np.degrees(np.mean(self.orientation[when][:, k]))
                    )
            entry["weight"] = float(np.mean(self.weights[:, k]))
            out.append(entry)
        return out


def cross_validate(
    robot: Any,
    meas: Measurements,
    *,
    folds: int = 5,
    seeds: Sequence[int] = (0,),
    unknowns: Sequence[str] | None = None,
    **options: Any,
) -> CrossValidation:
    """k-fold cross-validated errors of ``calibrate(robot, ...)`` before and after.

    Parameters
    ----------
    robot : SerialManipulator
        The nominal robot.
    meas : Measurements
        All the poses.
    folds : int, default 5
        Number of folds (at least 2, at most the number of poses).
    seeds : sequence of int, default (0,)
        Seeds of the shuffles; one split per seed.
    unknowns : sequence of str, optional
        The calibration's unknowns (default :func:`rplik.calibration.default_unknowns`).
    **options
        Passed to :func:`rplik.calibration.calibrate` (``method``, ``sigma``, ``loss``, ...).

    Returns
    -------
    CrossValidation

    Raises
    ------
    ParameterError
        If ``folds`` is out of range or ``seeds`` is empty.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.calibration import CalibrationModel, random_configurations
    >>> from rplik.calibration import simulate_measurements
    >>> ur10 = SerialManipulator.from_urdf("ur10")
    >>> model = CalibrationModel(ur10)
    >>> truth = np.zeros(len(model.names)); truth[model.index("elbow_joint.offset")] = 0.005
    >>> meas = simulate_measurements(model, truth, random_configurations(ur10, 25, 1), "pose")
    >>> s = cross_validate(ur10, meas, folds=5).summary()["position_error_mm"]
    >>> bool(s["before"]["mean"] > 1.0), bool(s["after"]["mean"] < 1e-6)
    (True, True)
    """
    from rplik.calibration.identifiability import identifiable_parameters
    from rplik.calibration.model import CalibrationModel
    from rplik.calibration.register import register_frames

    folds = check_int(folds, "folds", "cross_validate")
    if not 2 <= folds <= meas.n_poses:
        raise ParameterError(
            f"The 'folds' parameter of cross_validate must be in [2, {meas.n_poses}] for "
            f"{meas.n_poses} poses. Got {folds}."
        )
    seeds = tuple(int(s) for s in seeds)
    if not seeds:
        raise ParameterError("The 'seeds' parameter of cross_validate must name a seed.")
    words = tuple(default_unknowns(meas) if unknowns is None else unknowns)
    before_words = frame_unknowns(words)
    if not before_words:
        raise ParameterError(
            f"cross_validate's 'before' model fits the frames among the unknowns {words}; "
            "there are none (add base, tool or markers)."
        )
    # one identifiability analysis for every fold (made on the registered model of all poses)
    probe = CalibrationModel(
        robot,
        convention=options.get("convention", "auto"),
        markers=max(meas.n_markers, 1),
        planes=meas.n_planes,
    )
    fr = register_frames(probe, meas)
    start = CalibrationModel(
        robot,
        convention=probe.convention,
        base=fr.base,
        tool=fr.tool,
        markers=fr.markers,
        planes=fr.planes if len(fr.planes) else None,
    )
    common = {k: v for k, v in options.items() if k in ("sigma", "tolerance", "n_random", "seed")}
    ident_after = identifiable_parameters(start, meas, words, **common)
    ident_before = identifiable_parameters(start, meas, before_words, **common)
    n, m = meas.n_poses, max(meas.n_markers, 1)
    pos = {w: np.full((len(seeds), n, m), np.nan) for w in ("before", "after")}
    ori = (
        None
        if meas.rotations is None
        else {w: np.full((len(seeds), n), np.nan) for w in ("before", "after")}
    )
    wsum = np.zeros((len(seeds), n))
    wcnt = np.zeros((len(seeds), n))
    splits: list[list[NDArray[np.intp]]] = []
    flagged: set[int] = set()
    results: list[CalibrationResult] = []
    for si, seed in enumerate(seeds):
        perm = np.random.default_rng(seed).permutation(n)
        parts = [np.sort(p) for p in np.array_split(perm, folds)]
        splits.append(parts)
        for test in parts:
            train = np.setdiff1d(np.arange(n), test)
            tr, te = meas.subset(train), meas.subset(test)
            for when, words_w, ident in (
                ("before", before_words, ident_before),
                ("after", words, ident_after),
            ):
                res = calibrate(robot, tr, unknowns=words_w, identifiability=ident, **options)
                p, o = res.errors(te)
                if p is not None:
                    pos[when][si, test, : p.shape[1]] = p
                if ori is not None and o is not None:
                    ori[when][si, test] = o
                if when == "after":
                    results.append(res)
                    wsum[si, train] += res.pose_weights
                    wcnt[si, train] += 1
                    flagged.update(res.outliers)
    return CrossValidation(
        folds=folds,
        seeds=seeds,
        splits=splits,
        position=pos,
        orientation=ori,
        weights=wsum / np.maximum(wcnt, 1),
        rows=meas.rows.copy(),
        flagged=tuple(sorted(flagged)),
        unknowns=words,
        results=results,
        settings={k: v for k, v in options.items() if k != "pso"},
    )
