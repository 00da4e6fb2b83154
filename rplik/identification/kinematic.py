"""The paper's inverse-kinematics identification of a log: joint values linear in tip features.

Each joint value is modelled as ``q_j = h(p)ᵀ θ_j`` with the regressor rows ``h(p)`` of
:mod:`rplik.regressors` (``affine``: ``[Px, Py, Pz, 1]``; ``cylindrical``: the arm's exact
features) and identified with the same estimators as the dynamics (the three joints share one
regressor row, ``shared_regressor=True``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik.exceptions import ParameterError
from rplik.identification._common import check_signals
from rplik.identification._linear import METHODS
from rplik.manipulator import CylindricalManipulator

__all__ = ["KinematicsResult", "identify_kinematics"]


@dataclass(frozen=True)
class KinematicsResult:
    """Identified inverse-kinematics map.

    Attributes
    ----------
    theta : numpy.ndarray
        Parameters ``(M, 3)``, one column per joint.
    regressor : str
        Regressor name.
    method : str
        Estimator.
    r2, rmse : numpy.ndarray
        R² and RMSE (rad, m, m) per joint on the identification log.
    settings : dict
        Estimator settings.
    """

    theta: NDArray[np.float64]
    regressor: str
    method: str
    r2: NDArray[np.float64]
    rmse: NDArray[np.float64]
    settings: dict[str, Any]
    arm: CylindricalManipulator

    def predict(self, p: ArrayLike) -> NDArray[np.float64]:
        """Joint values ``(n, 3)`` predicted from tip positions ``p`` ``(n, 3)`` (m)."""
        from rplik.regressors import get_regressor

        return get_regressor(self.regressor, self.arm)(p) @ self.theta

    def validate(
        self, p: ArrayLike, q: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """R² and RMSE per joint on another log."""
        q = np.asarray(q, dtype=float)
        return _scores(q, self.predict(p))


def _scores(q: NDArray[np.float64], q_hat: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    sse = np.sum((q - q_hat) ** 2, axis=0)
    sst = np.sum((q - q.mean(axis=0)) ** 2, axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        r2 = np.where(sst > 0, 1.0 - sse / sst, np.nan)
    return r2, np.sqrt(sse / q.shape[0])


def identify_kinematics(
    p: ArrayLike,
    q: ArrayLike,
    *,
    regressor: str = "affine",
    method: str = "ls",
    arm: CylindricalManipulator | None = None,
    lam: float = 1.0,
    P0: float = 1000.0,
    pso: dict[str, Any] | None = None,
    seed: int | None = 0,
) -> KinematicsResult:
    """Identify ``q = h(p) θ`` from tip positions and joint values (the paper's Section 5).

    Parameters
    ----------
    p : array_like (n, 3)
        Tip positions, m.
    q : array_like (n, 3)
        Joint values (rad, m, m).
    regressor : {"affine", "cylindrical"}
        Regressor rows (see :mod:`rplik.regressors`).
    method : {"ls", "rls", "rlspso"}
        Estimator.
    arm : CylindricalManipulator, optional
        Geometry of the ``cylindrical`` regressor.
    lam, P0, pso, seed
        Estimator settings, as in :func:`~rplik.identification.identify_rpp`.

    Returns
    -------
    KinematicsResult

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.manipulator import CylindricalManipulator
    >>> arm = CylindricalManipulator()
    >>> q = np.column_stack([np.linspace(-1, 1, 50), np.linspace(0.1, 0.5, 50),
    ...                      np.linspace(0.1, 0.6, 50) ** 2])
    >>> res = identify_kinematics(arm.fkine(q), q, regressor="cylindrical", arm=arm)
    >>> bool(np.all(res.r2 > 1 - 1e-12))
    True
    """
    from rplik.filters import BatchLeastSquares, PSOTunedRLS, RecursiveLeastSquares
    from rplik.regressors import get_regressor

    if method not in METHODS:
        raise ParameterError(
            f"The 'method' parameter must be one of {list(METHODS)}. Got {method!r} instead."
        )
    arm = arm if arm is not None else CylindricalManipulator()
    p, q = check_signals("identify_kinematics", 3, p=p, q=q)
    H = get_regressor(regressor, arm)(p)
    M = H.shape[1]
    settings: dict[str, Any] = {"method": method, "regressor": regressor}
    if method == "ls":
        est = BatchLeastSquares(dim_x=M, dim_z=3, shared_regressor=True).fit(q, H)
    elif method == "rls":
        est = RecursiveLeastSquares(M, 3, lam=lam, P0=P0, shared_regressor=True)
        est.batch_filter(q, H, store_covariance=False)
        settings.update(lam=lam, P0=P0)
    else:
        kwargs = {"n_particles": 20, "iters": 10, "n_runs": 1, **(pso or {})}
        est = PSOTunedRLS(M, 3, lam=lam, shared_regressor=True, seed=seed, **kwargs)
        tuning = est.tune(q, H)
        est.batch_filter(q, H, store_covariance=False)
        settings.update(lam=lam, P0_diag=tuning.P0_diag.tolist(), pso=kwargs)
    theta = np.asarray(est.x, dtype=float).reshape(M, 3).copy()
    r2, rmse = _scores(q, H @ theta)
    return KinematicsResult(theta, regressor, method, r2, rmse, settings, arm)
