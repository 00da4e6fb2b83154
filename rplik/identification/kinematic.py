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

from rplik.filters import make_estimator, pso_settings
from rplik.identification._common import check_signals
from rplik.manipulator import CylindricalManipulator
from rplik.metrics import r2_score, rmse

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
        R² (:func:`rplik.metrics.r2_score`, Eq. 29) and RMSE (rad, m, m) per joint on the
        identification log, of the method's own predictions: for ``rls`` and ``rlspso`` the
        one-step-ahead predictions ``h_kᵀ θ_{k-1}`` (the RLS R², as the paper's cost J and
        ``rplik reproduce`` score them), for ``ls`` the fit ``h_kᵀ θ``. NaN for a joint that
        does not move.
    r2_final : numpy.ndarray
        R² per joint of the final ``theta`` on the identification log (equal to ``r2`` for
        ``ls``), as :meth:`validate` scores another log.
    settings : dict
        Estimator settings.
    arm : CylindricalManipulator
        The arm whose geometry the regressor uses.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.manipulator import CylindricalManipulator
    >>> from rplik.identification import identify_kinematics
    >>> arm = CylindricalManipulator()
    >>> q = np.column_stack([np.linspace(-1, 1, 50), np.linspace(0.1, 0.5, 50),
    ...                      np.linspace(0.1, 0.6, 50) ** 2])  # rad, m, m
    >>> res = identify_kinematics(arm.fkine(q), q, regressor="cylindrical", arm=arm)
    >>> res.theta.shape, bool(np.allclose(res.predict(arm.fkine(q)), q))
    ((4, 3), True)
    """

    theta: NDArray[np.float64]
    regressor: str
    method: str
    r2: NDArray[np.float64]
    rmse: NDArray[np.float64]
    settings: dict[str, Any]
    arm: CylindricalManipulator
    r2_final: NDArray[np.float64]

    def predict(self, p: ArrayLike) -> NDArray[np.float64]:
        """Joint values ``(n, 3)`` predicted from tip positions ``p`` ``(n, 3)`` (m)."""
        from rplik.regressors import get_regressor

        return get_regressor(self.regressor, self.arm)(p) @ self.theta

    def validate(
        self, p: ArrayLike, q: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """R² (:func:`rplik.metrics.r2_score`) and RMSE per joint of ``theta`` on another log."""
        q_hat = self.predict(p)
        return r2_score(q, q_hat, constant="nan"), rmse(q, q_hat)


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
    method : {"ls", "rls", "rlspso", "rls-sqrt"}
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
    from rplik.regressors import get_regressor

    arm = arm if arm is not None else CylindricalManipulator()
    p, q = check_signals("identify_kinematics", 3, p=p, q=q)
    H = get_regressor(regressor, arm)(p)
    M = H.shape[1]
    est = make_estimator(method, M, 3, shared_regressor=True, lam=lam, P0=P0, pso=pso, seed=seed)
    settings: dict[str, Any] = {"method": method, "regressor": regressor}
    if method == "ls":
        est.fit(q, H)
    else:
        if method == "rlspso":
            tuning = est.tune(q, H)
            settings.update(lam=lam, P0_diag=tuning.P0_diag.tolist(), pso=pso_settings(pso))
        else:
            settings.update(lam=lam, P0=P0)
        q_ahead = est.batch_filter(q, H, store_covariance=False).z_pred
    theta = np.asarray(est.x, dtype=float).reshape(M, 3).copy()
    q_fit = H @ theta
    q_hat = q_fit if method == "ls" else q_ahead
    r2_final = r2_score(q, q_fit, constant="nan")
    return KinematicsResult(
        theta,
        regressor,
        method,
        r2_score(q, q_hat, constant="nan"),
        rmse(q, q_hat),
        settings,
        arm,
        r2_final,
    )
