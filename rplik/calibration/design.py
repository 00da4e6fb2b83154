r"""Experiment design: how well a pose set determines the parameters, and which poses to take.

**Observability indices** of a pose set (Sun and Hollerbach, "Observability index selection
for robot calibration", ICRA 2008), from the singular values ``σ_1 >= ... >= σ_L`` of the
weighted Jacobian of the ``L`` identifiable parameters (rows divided by their sigmas, the
parameters in m and rad) over ``m`` poses:

========  ==========================================  =====================================
index     definition                                  source
========  ==========================================  =====================================
``O1``    ``(σ_1 σ_2 ... σ_L)^(1/L) / sqrt(m)``       Borm and Menq (1991): D-optimality
``O2``    ``σ_L / σ_1``                               Driels and Pathre (1990): inverse
                                                      condition number
``O3``    ``σ_L``                                     Nahvi et al. (1994): E-optimality
``O4``    ``σ_L² / σ_1``                              Nahvi and Hollerbach (1996): noise
                                                      amplification
``O5``    ``1 / (1/σ_1 + ... + 1/σ_L)``               Sun and Hollerbach (2008):
                                                      A-optimality
========  ==========================================  =====================================

**Pose selection** from candidates (each candidate a pose with its Jacobian block ``J_k``),
maximising ``log det(Σ_S J_kᵀ J_k)`` (D-optimality):

* ``"greedy"``: add, one at a time, the candidate with the largest gain
  ``log det(I + J_k A⁻¹ J_kᵀ)`` (``A`` the information so far plus ``ε I``, ``ε`` = 1e-9 of
  the candidates' mean information, so the first poses can be compared);
* ``"detmax"``: Mitchell's DETMAX exchange (1974) from seeded random starts (``restarts``,
  the best kept): add the best candidate, remove the pose whose loss
  ``-log det(I - J_k A⁻¹ J_kᵀ)`` is smallest, until the pose removed is the one just added;
* ``"ranking"``: information ranking by backward elimination: from all the candidates, drop
  the pose with the smallest information contribution (its loss above) until ``n`` remain.

Ties are broken by a seeded random order of the candidates.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import check_choice, check_int
from rplik.calibration.measurements import Measurements
from rplik.calibration.model import CalibrationModel
from rplik.calibration.objective import residuals
from rplik.exceptions import ParameterError

__all__ = [
    "SELECTION_METHODS",
    "PoseSelection",
    "observability_indices",
    "pose_blocks",
    "select_poses",
]

#: Pose selection methods (module docstring).
SELECTION_METHODS: tuple[str, ...] = ("detmax", "greedy", "ranking")


def pose_blocks(
    model: CalibrationModel,
    meas: Measurements,
    kept: Sequence[str],
    *,
    sigma: Mapping[str, float] | None = None,
    delta: ArrayLike | None = None,
) -> list[NDArray[np.float64]]:
    """The weighted Jacobian block ``J_k`` (rows, kept parameters) of each pose.

    Parameters
    ----------
    model : CalibrationModel
        The model.
    meas : Measurements
        The poses (their measured values set the orientation rows' linearisation only).
    kept : sequence of str
        The identifiable parameters.
    sigma : mapping, optional
        Weights of the rows.
    delta : array_like, optional
        Where to linearise (default nominal).

    Returns
    -------
    list of numpy.ndarray
        One ``(rows_k, len(kept))`` array per pose.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.calibration import CalibrationModel, simulate_measurements
    >>> ur10 = SerialManipulator.from_urdf("ur10")
    >>> model = CalibrationModel(ur10)
    >>> meas = simulate_measurements(model, np.zeros(len(model.names)), np.zeros((2, 6)))
    >>> [b.shape for b in pose_blocks(model, meas, ["base.x", "elbow_joint.offset"])]
    [(6, 2), (6, 2)]
    """
    d = np.zeros(len(model.names)) if delta is None else np.asarray(delta, dtype=float)
    res = residuals(model, meas, d, sigma)
    assert res.J is not None
    cols = [model.index(n) for n in kept]
    return [res.J[res.pose == k][:, cols] for k in range(meas.n_poses)]


def observability_indices(blocks: Sequence[NDArray[np.float64]]) -> dict[str, float]:
    """The observability indices O1-O5 of the poses whose Jacobian blocks are ``blocks``.

    Parameters
    ----------
    blocks : sequence of numpy.ndarray
        ``J_k`` of each pose (:func:`pose_blocks`).

    Returns
    -------
    dict
        ``O1`` ... ``O5`` (0 where the set does not determine every parameter) and
        ``condition`` (``σ_1 / σ_L``).

    Examples
    --------
    >>> import numpy as np
    >>> ind = observability_indices([np.diag([2.0, 1.0])])
    >>> round(ind["O1"], 12), ind["O2"], ind["O3"], ind["O4"]
    (1.414213562373, 0.5, 1.0, 0.5)
    """
    J = np.vstack(list(blocks))
    m, L = len(blocks), J.shape[1]
    sv = np.linalg.svd(J, compute_uv=False)
    if sv.size < L or sv[-1] <= 1e-12 * sv[0]:
        return {"O1": 0.0, "O2": 0.0, "O3": 0.0, "O4": 0.0, "O5": 0.0, "condition": np.inf}
    return {
        "O1": float(np.exp(np.mean(np.log(sv))) / np.sqrt(m)),
        "O2": float(sv[-1] / sv[0]),
        "O3": float(sv[-1]),
        "O4": float(sv[-1] ** 2 / sv[0]),
        "O5": float(1.0 / np.sum(1.0 / sv)),
        "condition": float(sv[0] / sv[-1]),
    }


@dataclass(frozen=True)
class PoseSelection:
    """Poses chosen from candidates.

    Attributes
    ----------
    indices : numpy.ndarray of int
        The candidates chosen (sorted).
    method : str
        One of :data:`SELECTION_METHODS`.
    seed : int
        Seed of the random start and of the tie-breaking order.
    log_det : float
        ``log det`` of the chosen poses' information matrix.
    indices_O : dict
        :func:`observability_indices` of the chosen poses.
    exchanges : int
        Exchange or elimination steps made.

    Examples
    --------
    >>> import numpy as np
    >>> PoseSelection(np.array([0, 3]), "greedy", 0, 1.5, {}, 0).indices.tolist()
    [0, 3]
    """

    indices: NDArray[np.intp]
    method: str
    seed: int
    log_det: float
    indices_O: dict[str, float]
    exchanges: int


def _logdet(a: NDArray[np.float64]) -> float:
    sign, value = np.linalg.slogdet(a)
    return float(value) if sign > 0 else -np.inf


def _gain(block: NDArray[np.float64], ainv: NDArray[np.float64], sign: float) -> float:
    r = block.shape[0]
    return _logdet(np.eye(r) + sign * block @ ainv @ block.T)


def select_poses(
    blocks: Sequence[NDArray[np.float64]],
    n: int,
    *,
    method: str = "detmax",
    seed: int = 0,
    max_exchanges: int | None = None,
    restarts: int = 5,
) -> PoseSelection:
    """Choose ``n`` of the candidate poses that best determine the parameters (D-optimal).

    Parameters
    ----------
    blocks : sequence of numpy.ndarray
        Jacobian block of each candidate (:func:`pose_blocks`).
    n : int
        Poses to choose.
    method : {"detmax", "greedy", "ranking"}, default "detmax"
        Algorithm (module docstring).
    seed : int, default 0
        Seed of DETMAX's random start and of the tie-breaking order.
    max_exchanges : int, optional
        Cap on DETMAX's exchanges per start (default ``20 n``).
    restarts : int, default 5
        DETMAX's random starts (drawn from ``seed``); the best design is kept.

    Returns
    -------
    PoseSelection

    Raises
    ------
    ParameterError
        If ``n`` is not between 1 and the number of candidates.

    Examples
    --------
    >>> import numpy as np
    >>> blocks = [np.array([[1.0, 0.0]]), np.array([[0.5, 0.5]]), np.array([[0.0, 1.0]])]
    >>> select_poses(blocks, 2, method="greedy").indices.tolist()
    [0, 2]
    """
    check_choice(method, "method", SELECTION_METHODS, "select_poses")
    n = check_int(n, "n", "select_poses")
    N = len(blocks)
    if not 1 <= n <= N:
        raise ParameterError(f"select_poses needs 1 <= n <= {N} candidates. Got n = {n}.")
    blocks = [np.asarray(b, dtype=float) for b in blocks]
    L = blocks[0].shape[1]
    info = [b.T @ b for b in blocks]
    eps = 1e-9 * float(np.trace(sum(info))) / (N * L)
    reg = eps * np.eye(L)
    rng = np.random.default_rng(seed)
    order = rng.permutation(N)  # tie-breaking order: first in this order wins a tie

    def best(cands: Sequence[int], ainv: NDArray[np.float64], sign: float) -> int:
        """The candidate adding the most (sign +1) or removing the least (sign -1)."""
        vals = np.array([_gain(blocks[c], ainv, sign) for c in cands])
        target = vals.max()  # removal: log det(I - J A^-1 J^T) <= 0, nearest 0 loses least
        tied = [
            c
            for c, v in zip(cands, vals, strict=True)
            if abs(v - target) <= 1e-12 * max(1.0, abs(target))
        ]
        rank = {int(c): k for k, c in enumerate(order)}
        return min(tied, key=lambda c: rank[c])

    exchanges = 0
    if method == "greedy":
        chosen: list[int] = []
        a = reg.copy()
        while len(chosen) < n:
            cands = [c for c in range(N) if c not in chosen]
            c = best(cands, np.linalg.inv(a), 1.0)
            chosen.append(c)
            a = a + info[c]
    elif method == "ranking":
        chosen = list(range(N))
        a = reg + sum(info)
        while len(chosen) > n:
            c = best(chosen, np.linalg.inv(a), -1.0)
            chosen.remove(c)
            a = a - info[c]
            exchanges += 1
    else:
        limit = 20 * n if max_exchanges is None else int(max_exchanges)
        best_design: list[int] = []
        best_value = -np.inf
        for _ in range(max(1, int(restarts))):
            design = [int(c) for c in rng.choice(N, size=n, replace=False)]
            a = reg + sum(info[c] for c in design)
            steps = 0
            while steps < limit and n < N:
                cands = [c for c in range(N) if c not in design]
                add = best(cands, np.linalg.inv(a), 1.0)
                a_plus = a + info[add]
                drop = best([*design, add], np.linalg.inv(a_plus), -1.0)
                if drop == add:
                    break
                design.remove(drop)
                design.append(add)
                a = a_plus - info[drop]
                steps += 1
            exchanges += steps
            value = _logdet(a)
            if value > best_value + 1e-12:
                best_design, best_value = design, value
        chosen = best_design
    idx = np.array(sorted(chosen), dtype=np.intp)
    return PoseSelection(
        indices=idx,
        method=method,
        seed=int(seed),
        log_det=_logdet(sum(info[c] for c in idx)),
        indices_O=observability_indices([blocks[c] for c in idx]),
        exchanges=exchanges,
    )
