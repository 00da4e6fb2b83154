"""Regressors for inverse-kinematics identification: features of the Cartesian tip position.

The paper identifies, for each joint, a model linear in its parameters from the
tip position ``p = [Px, Py, Pz]`` to the joint value, with M = 4 regressors
(its 4x4 P matrices). It never says which four; rplik's default is the affine
row ``[Px, Py, Pz, 1]``. The IK map is not linear in ``p`` (``theta1`` is an
angle, ``d3`` a radius), so this regressor cannot reach R² = 1.

:func:`cylindrical` is the physically informed choice: the features
``[theta1(p), Pz, r(p), 1]`` of the arm's own closed-form inverse kinematics,
in which every joint is *exactly* linear (``theta1 = 1·f1``, ``d2 = f2 - h``,
``d3 = f3 - b``), so R² -> 1 without noise.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_trajectory, check_choice
from rplik.manipulator import CylindricalManipulator

__all__ = ["REGRESSORS", "affine", "cylindrical", "get_regressor"]

Regressor = Callable[[ArrayLike], NDArray[np.float64]]


def affine(p: ArrayLike) -> NDArray[np.float64]:
    """The paper-style affine regressor rows ``[Px, Py, Pz, 1]`` ``(n, 4)``.

    Parameters
    ----------
    p : array_like, shape (3,) or (n, 3)
        Tip positions, m.

    Returns
    -------
    numpy.ndarray, shape (n, 4)
        Rows ``[Px, Py, Pz, 1]`` (m, m, m, dimensionless).

    Examples
    --------
    >>> affine([[0.1, 0.2, 0.3]]).tolist()
    [[0.1, 0.2, 0.3, 1.0]]
    """
    pp, _ = as_trajectory(p, "p", owner="regressors.affine")
    return np.column_stack([pp, np.ones(len(pp))])


def cylindrical(arm: CylindricalManipulator | None = None) -> Regressor:
    """The physically informed regressor ``[theta1(p), Pz, r(p), 1]`` of ``arm``'s geometry.

    ``r = sqrt(Px² + Py² - a2²)`` and ``theta1 = atan2(Py, Px) - atan2(r, a2)``
    (no joint limits are applied, so noisy positions are fine).

    Parameters
    ----------
    arm : CylindricalManipulator, optional
        The arm whose geometry (``a2``) the features use. Default: the paper's.

    Returns
    -------
    callable
        ``rows(p)``: tip positions ``(n, 3)`` in m to rows ``(n, 4)``
        ``[theta1 (rad), Pz (m), r (m), 1]``.

    Examples
    --------
    >>> from rplik import CylindricalManipulator
    >>> arm = CylindricalManipulator()
    >>> rows = cylindrical(arm)(arm.fkine([[0.3, 0.2, 0.1]]))
    >>> rows.round(6).tolist()
    [[0.3, 0.445, 0.45, 1.0]]
    """
    arm = arm if arm is not None else CylindricalManipulator()
    a2 = arm.a2

    def rows(p: ArrayLike) -> NDArray[np.float64]:
        pp, _ = as_trajectory(p, "p", owner="regressors.cylindrical")
        r = np.sqrt(np.maximum(pp[:, 0] ** 2 + pp[:, 1] ** 2 - a2**2, 0.0))
        theta = np.arctan2(pp[:, 1], pp[:, 0]) - np.arctan2(r, a2)
        theta = np.mod(theta + np.pi, 2 * np.pi) - np.pi
        return np.column_stack([theta, pp[:, 2], r, np.ones(len(pp))])

    rows.__name__ = "cylindrical"
    return rows


#: Regressors by name; each entry builds the row function for an arm.
REGRESSORS: dict[str, Callable[[CylindricalManipulator], Regressor]] = {
    "affine": lambda arm: affine,
    "cylindrical": cylindrical,
}


def get_regressor(name: str, arm: CylindricalManipulator | None = None) -> Regressor:
    """The regressor called ``name`` (one of :data:`REGRESSORS`) for ``arm``.

    Parameters
    ----------
    name : {"affine", "cylindrical"}
        The regressor.
    arm : CylindricalManipulator, optional
        The arm (its geometry matters for ``"cylindrical"``). Default: the paper's.

    Returns
    -------
    callable
        ``rows(p)``: tip positions ``(n, 3)`` in m to regressor rows ``(n, 4)``.

    Raises
    ------
    ParameterError
        If ``name`` is not a known regressor.

    Examples
    --------
    >>> get_regressor("affine")([[0.1, 0.2, 0.3]]).tolist()
    [[0.1, 0.2, 0.3, 1.0]]
    """
    factory = REGRESSORS[check_choice(name, "regressor", sorted(REGRESSORS))]
    return factory(arm if arm is not None else CylindricalManipulator())
