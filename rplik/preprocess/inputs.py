"""Estimator inputs from a log: inverse-kinematics regressors and dynamic regressor rows.

* :func:`kinematic_regressors` -- the reproduction's identification of the inverse kinematics:
  each joint value is fitted as a linear function of regressor rows built from the Cartesian tip
  position (``q_j ~= phi(p) theta_j``), by default :func:`rplik.regressors.affine`
  ``[Px, Py, Pz, 1]``, or any of :data:`rplik.regressors.REGRESSORS`.
* :func:`dynamic_regressors` -- the IDIM-LS rows of ``tau = Y(q, qd, qdd) pi``: positions are
  low-pass filtered and differentiated (:func:`~rplik.preprocess.joint_derivatives`), the
  regressor ``Y`` is evaluated by the arm model, and then ``Y`` and the measured efforts are
  decimated in parallel by the same filter (:func:`~rplik.preprocess.decimate_array`).

The arm is any object with ``base_regressor(q, qd, qdd) -> (n, n_joints, p)`` (and
``regressor`` with the same shape) such as :class:`rplik.manipulator.CylindricalManipulator`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from rplik.datasets.schema import SchemaProblem, parse_column
from rplik.exceptions import ParameterError
from rplik.preprocess.decimation import decimate_array
from rplik.preprocess.differentiation import joint_derivatives
from rplik.regressors import affine, get_regressor

__all__ = ["DynamicRows", "dynamic_regressors", "kinematic_regressors"]


def _joint_columns(df: pd.DataFrame, quantity: str, tag: str | None = None) -> dict[int, str]:
    found: dict[int, str] = {}
    for c in df.columns:
        try:
            spec = parse_column(str(c))
        except SchemaProblem:
            continue
        if spec.quantity == quantity and spec.tag == tag and spec.joint is not None:
            found[spec.joint] = spec.name
    return found


def kinematic_regressors(
    df: pd.DataFrame,
    regressor: str | Callable[[NDArray[np.float64]], NDArray[np.float64]] = affine,
    joints: tuple[int, ...] = (1, 2, 3),
    arm: Any = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Regressor rows of the tip position and the joint targets of an inverse-kinematics fit.

    Parameters
    ----------
    df : pandas.DataFrame
        A log with ``px_m, py_m, pz_m`` [m] and the joint positions ``q{j}_rad`` / ``q{j}_m``.
    regressor : str or callable, optional
        ``phi(p)`` mapping positions ``(n, 3)`` [m] to rows ``(n, k)``, or a name of
        :data:`rplik.regressors.REGRESSORS` (``"affine"``, ``"cylindrical"``); default
        :func:`rplik.regressors.affine` (``[Px, Py, Pz, 1]``).
    joints : tuple of int, optional
        Joints whose positions are the targets, in this column order.
    arm : CylindricalManipulator, optional
        The arm a named regressor is built for (default arm when omitted).

    Returns
    -------
    phi : numpy.ndarray, shape (n, k)
        Regressor rows.
    q : numpy.ndarray, shape (n, len(joints))
        Joint targets [rad or m].

    Raises
    ------
    ParameterError
        If a Cartesian or joint column is missing or the regressor returns the wrong shape.

    Examples
    --------
    >>> df = pd.DataFrame({"px_m": [0.5, 0.6], "py_m": [0.0, 0.1], "pz_m": [0.3, 0.3],
    ...                    "q1_rad": [0.0, 0.16], "q2_m": [0.3, 0.3], "q3_m": [0.5, 0.6]},
    ...                   index=pd.Index([0.0, 0.01], name="t_s"))
    >>> phi, q = kinematic_regressors(df)
    >>> phi.shape, q.shape
    ((2, 4), (2, 3))
    """
    missing = [c for c in ("px_m", "py_m", "pz_m") if c not in df.columns]
    qcols = _joint_columns(df, "q")
    missing += [f"q{j}_rad / q{j}_m" for j in joints if j not in qcols]
    if missing:
        raise ParameterError(f"kinematic_regressors needs the columns {missing}.")
    p = df[["px_m", "py_m", "pz_m"]].to_numpy(dtype=np.float64)
    if isinstance(regressor, str):
        regressor = get_regressor(regressor, arm)
    phi = np.asarray(regressor(p), dtype=np.float64)
    if phi.ndim != 2 or phi.shape[0] != p.shape[0]:
        raise ParameterError(
            f"The 'regressor' of kinematic_regressors must return shape (n, k) = "
            f"({p.shape[0]}, k). Got shape {phi.shape} instead."
        )
    q = df[[qcols[j] for j in joints]].to_numpy(dtype=np.float64)
    return phi, q


@dataclass(frozen=True)
class DynamicRows:
    """Stacked rows of ``tau = Y pi`` from a log.

    Attributes
    ----------
    Y : numpy.ndarray, shape (m * n_joints, p)
        Regressor rows, time major (sample 0: joints 1..n_joints, then sample 1, ...).
    tau : numpy.ndarray, shape (m * n_joints,)
        Measured efforts [N m for revolute, N for prismatic joints], same order.
    t : numpy.ndarray, shape (m,)
        Time of each (decimated) sample [s].
    q, qd, qdd : numpy.ndarray, shape (m, n_joints)
        The filtered, decimated joint motion the rows were evaluated on.
    settings : dict
        Derivative and decimation settings used.
    """

    Y: NDArray[np.float64]
    tau: NDArray[np.float64]
    t: NDArray[np.float64]
    q: NDArray[np.float64]
    qd: NDArray[np.float64]
    qdd: NDArray[np.float64]
    settings: dict[str, Any]


def dynamic_regressors(
    df: pd.DataFrame,
    arm: Any,
    *,
    cutoff_hz: float | None = None,
    decimation: int = 1,
    method: str = "butterworth",
    base: bool = True,
    window: int | None = None,
    polyorder: int = 3,
    order: int = 4,
    trim: int = 0,
) -> DynamicRows:
    """IDIM-LS rows: filtered positions -> ``qd``, ``qdd`` -> ``Y``; ``Y`` and efforts decimated.

    Parameters
    ----------
    df : pandas.DataFrame
        Uniformly sampled log with joint positions ``q{j}_rad`` / ``q{j}_m`` and efforts
        ``tau{j}_Nm`` (revolute) or ``f{j}_N`` (prismatic) for every joint ``1..n``.
    arm : object
        Provides ``base_regressor(q, qd, qdd)`` and ``regressor(q, qd, qdd)`` returning
        ``(n, n_joints, p)``, e.g. :class:`rplik.manipulator.CylindricalManipulator`.
    cutoff_hz : float, optional
        Butterworth cut-off [Hz] (``method="butterworth"``).
    decimation : int, optional
        Parallel decimation factor of ``Y`` and ``tau`` (1: none).
    method : {"butterworth", "savgol"}, optional
        Differentiation recipe (see :func:`~rplik.preprocess.joint_derivatives`).
    base : bool, optional
        Use the base (identifiable) regressor (default) or the full one.
    window, polyorder, order : optional
        Savitzky-Golay window / degree, Butterworth order.
    trim : int, optional
        Samples dropped at each end after decimation, where the zero-phase filters have edge
        transients (default 0: keep all). The dropped range is recorded in ``settings``.

    Returns
    -------
    DynamicRows

    Raises
    ------
    ParameterError
        If joints or efforts are missing, the log is not uniformly sampled, or a setting is bad.

    Examples
    --------
    >>> from rplik.manipulator import CylindricalManipulator
    >>> from rplik.trajectory import helix
    >>> arm = CylindricalManipulator()
    >>> traj = helix(arm, duration=4.0, ramp=0.5, rate_hz=200.0)
    >>> tau = arm.inverse_dynamics(traj.q, traj.qd, traj.qdd)
    >>> df = traj.to_frame().assign(tau1_Nm=tau[:, 0], f2_N=tau[:, 1], f3_N=tau[:, 2])
    >>> rows = dynamic_regressors(df, arm, cutoff_hz=20.0, decimation=2)
    >>> rows.Y.shape[1], rows.Y.shape[0] == 3 * len(rows.t)
    (11, True)
    """
    owner = "dynamic_regressors"
    if isinstance(trim, bool) or int(trim) != trim or trim < 0:
        raise ParameterError(f"The 'trim' parameter of {owner} must be a non-negative integer.")
    deriv = joint_derivatives(
        df, method=method, cutoff_hz=cutoff_hz, order=order, window=window, polyorder=polyorder
    )
    qcols = _joint_columns(deriv, "q")
    n_joints = max(qcols)
    if sorted(qcols) != list(range(1, n_joints + 1)):
        raise ParameterError(f"{owner} needs joint positions 1..n, found joints {sorted(qcols)}.")
    efforts_t, efforts_f = _joint_columns(df, "tau"), _joint_columns(df, "f")
    effort_cols, missing = [], []
    for j in range(1, n_joints + 1):
        revolute = qcols[j].endswith("_rad")
        col = (efforts_t if revolute else efforts_f).get(j)
        if col is None:
            missing.append(f"tau{j}_Nm" if revolute else f"f{j}_N")
        effort_cols.append(col)
    if missing:
        raise ParameterError(f"{owner} needs the effort columns {missing}.")
    names = list(deriv.columns)
    q = deriv[names[:n_joints]].to_numpy()
    qd = deriv[names[n_joints : 2 * n_joints]].to_numpy()
    qdd = deriv[names[2 * n_joints :]].to_numpy()
    fn = arm.base_regressor if base else arm.regressor
    y = np.asarray(fn(q, qd, qdd), dtype=np.float64)
    if y.ndim != 3 or y.shape[:2] != (len(q), n_joints):
        raise ParameterError(
            f"The arm's regressor must return shape (n, {n_joints}, p). Got {y.shape} instead."
        )
    p = y.shape[2]
    tau = df[effort_cols].to_numpy(dtype=np.float64)
    t = np.asarray(df.index, dtype=np.float64)
    # Parallel decimation: one filter for Y's columns, the efforts and the motion.
    stacked = np.concatenate([y.reshape(len(q), -1), tau, q, qd, qdd], axis=1)
    dec = decimate_array(stacked, decimation)
    t = t[::decimation]
    if trim:
        if 2 * trim >= len(t):
            raise ParameterError(f"{owner}: trim={trim} leaves no samples of {len(t)}.")
        dec, t = dec[trim:-trim], t[trim:-trim]
    m = len(t)
    k = n_joints * p
    y_d = dec[:, :k].reshape(m * n_joints, p)
    tau_d = dec[:, k : k + n_joints].reshape(-1)
    rest = dec[:, k + n_joints :]
    settings = dict(deriv.attrs["rplik"]["derivatives"])
    settings.update(
        {
            "decimation": int(decimation),
            "trim": int(trim),
            "base": bool(base),
            "effort_columns": effort_cols,
        }
    )
    return DynamicRows(
        Y=y_d,
        tau=tau_d,
        t=t,
        q=rest[:, :n_joints],
        qd=rest[:, n_joints : 2 * n_joints],
        qdd=rest[:, 2 * n_joints :],
        settings=settings,
    )
