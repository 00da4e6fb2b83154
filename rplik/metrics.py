"""Goodness of fit (R², RMSE, NRMSE fit) and per-sample operation counts of the estimators (Table 5).

Examples
--------
>>> import numpy as np
>>> from rplik.metrics import r2_score, rmse
>>> y = np.array([1.0, 2.0, 3.0, 4.0])
>>> float(r2_score(y, y + np.array([0.1, -0.1, 0.1, -0.1])))
0.992
>>> float(rmse(y, y + 0.5))
0.5
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._reduce import sum_of_squares
from rplik._validation import as_finite_array, check_choice, check_int
from rplik.exceptions import ParameterError, ShapeError

__all__ = [
    "OperationCount",
    "nrmse_fit",
    "operation_counts",
    "paper_operation_counts",
    "r2_score",
    "rls_operation_counts",
    "rmse",
]


def _pair(y_true: ArrayLike, y_pred: ArrayLike, owner: str) -> tuple[NDArray, NDArray]:
    a = as_finite_array(y_true, "y_true", owner=owner)
    b = as_finite_array(y_pred, "y_pred", owner=owner)
    if a.shape != b.shape or a.ndim not in (1, 2) or a.shape[0] == 0:
        raise ShapeError(
            f"The 'y_true' and 'y_pred' arguments of {owner} must have the same shape (n,) or "
            f"(n, n_outputs) with n >= 1. Got {a.shape} and {b.shape} instead."
        )
    return a, b


def r2_score(
    y_true: ArrayLike, y_pred: ArrayLike, *, constant: str = "raise"
) -> float | NDArray[np.float64]:
    """Coefficient of determination per output (Eq. 29 of the RLSPSO paper).

    ``R² = 1 - Σ (y - ŷ)² / Σ (y - ȳ)²``, computed per column. rplik has this one definition;
    what differs between methods is which predictions ``ŷ`` are scored. For the recursive
    estimators "the RLS R²" (the paper's cost J, ``PSOTunedRLS``, ``search_scalar_p0``, the
    tables of ``rplik reproduce``, ``identify_kinematics(...).r2``) scores the one-step-ahead
    predictions ``ŷ_k = H_k x_{k-1}`` (``FilterResult.z_pred``); the fit of the final estimate,
    ``H_k x_n``, is reported under its own name (``r2_final``).

    Parameters
    ----------
    y_true : array_like, shape (n,) or (n, n_outputs)
        Observed values, any unit.
    y_pred : array_like, same shape
        Predicted values, same unit.
    constant : {"raise", "nan"}, default "raise"
        What a constant output of ``y_true`` (R² undefined) gives: a ``ParameterError`` or NaN.

    Returns
    -------
    float or numpy.ndarray
        Dimensionless; a float for 1-D input, an array ``(n_outputs,)`` otherwise. At most 1;
        negative when the prediction is worse than the mean.

    Raises
    ------
    ShapeError, NonFiniteError
        On mismatched shapes or NaN/inf.
    ParameterError
        If an output of ``y_true`` is constant (R² undefined).

    Examples
    --------
    >>> import numpy as np
    >>> y = np.array([0.0, 1.0, 2.0, 3.0])
    >>> r2_score(y, y)
    1.0
    >>> r2_score(y, np.full(4, y.mean()))  # predicting the mean scores 0
    0.0
    >>> r2_score(np.column_stack([y, 2 * y]), np.column_stack([y, 2 * y + 1])).round(3).tolist()
    [1.0, 0.8]
    """
    check_choice(constant, "constant", ("raise", "nan"), "r2_score")
    a, b = _pair(y_true, y_pred, "r2_score")
    sst = np.sum((a - a.mean(axis=0)) ** 2, axis=0)
    if np.any(sst <= 0) and constant == "raise":
        raise ParameterError("r2_score: an output of 'y_true' is constant, so R² is undefined.")
    with np.errstate(divide="ignore", invalid="ignore"):
        r2 = np.where(sst > 0, 1.0 - np.sum((a - b) ** 2, axis=0) / sst, np.nan)
    return float(r2) if a.ndim == 1 else r2


def rmse(y_true: ArrayLike, y_pred: ArrayLike) -> float | NDArray[np.float64]:
    """Root-mean-square error per output, in the unit of ``y_true``.

    Parameters
    ----------
    y_true, y_pred : array_like, shape (n,) or (n, n_outputs)
        Observed and predicted values, in the same unit.

    Returns
    -------
    float or numpy.ndarray
        A float for 1-D input, an array ``(n_outputs,)`` otherwise, in the unit of ``y_true``.

    Examples
    --------
    >>> rmse([0.0, 0.0, 0.0, 0.0], [1.0, -1.0, 1.0, -1.0])  # e.g. rad
    1.0
    """
    a, b = _pair(y_true, y_pred, "rmse")
    e = np.sqrt(np.mean((a - b) ** 2, axis=0))
    return float(e) if a.ndim == 1 else e


def nrmse_fit(y_true: ArrayLike, y_pred: ArrayLike) -> float | NDArray[np.float64]:
    """Normalised-RMSE fit per output, in percent: MATLAB ``compare``'s "fit".

    ``fit = 100 (1 - ‖y - ŷ‖ / ‖y - ȳ‖)``, computed per column: 100 for a perfect prediction,
    0 for predicting the mean, negative (without bound) for worse. The sums of squares are
    correctly rounded (:mod:`rplik._reduce`), so the value does not move with the thread count.

    Parameters
    ----------
    y_true : array_like, shape (n,) or (n, n_outputs)
        Observed values, any unit.
    y_pred : array_like, same shape
        Predicted or simulated values, same unit.

    Returns
    -------
    float or numpy.ndarray
        Percent; a float for 1-D input, an array ``(n_outputs,)`` otherwise.

    Raises
    ------
    ShapeError, NonFiniteError
        On mismatched shapes or NaN/inf.
    ParameterError
        If an output of ``y_true`` is constant (the fit is undefined).

    Examples
    --------
    >>> from rplik.metrics import nrmse_fit
    >>> nrmse_fit([1.0, -1.0, 1.0, -1.0], [0.5, -0.5, 0.5, -0.5])
    50.0
    """
    a, b = _pair(y_true, y_pred, "nrmse_fit")
    a2 = a.reshape(a.shape[0], -1)
    b2 = b.reshape(a2.shape)
    out = np.empty(a2.shape[1])
    for j in range(a2.shape[1]):
        spread = sum_of_squares(a2[:, j] - a2[:, j].mean())
        if spread <= 0.0:
            raise ParameterError(
                "nrmse_fit: an output of 'y_true' is constant, so the fit is undefined."
            )
        out[j] = 100.0 * (1.0 - np.sqrt(sum_of_squares(a2[:, j] - b2[:, j]) / spread))
    return float(out[0]) if a.ndim == 1 else out


@dataclass(frozen=True)
class OperationCount:
    """Floating-point operations per input sample.

    Attributes
    ----------
    additions, multiplications, divisions : int
        Subtractions count as additions.

    Examples
    --------
    >>> OperationCount(additions=38, multiplications=56, divisions=2).total
    96
    """

    additions: int
    multiplications: int
    divisions: int

    @property
    def total(self) -> int:
        """Sum of the three counts."""
        return self.additions + self.multiplications + self.divisions


def _check_m(M: int, name: str = "M") -> int:
    return check_int(M, name)


def rls_operation_counts(M: int, n_outputs: int = 1) -> OperationCount:
    """Operations of one rplik RLS update with one regressor row, counted from its code.

    The kernel (``rplik.filters._kernels.step.step_r1``) does, per sample, with ``q = n_outputs``:
    ``P h`` (M² mult, M² add, accumulating from 0), ``P h / λ`` (M mult),
    ``s = λ + hᵀ(P h)`` (M, M), ``1/s`` and ``1/λ`` (2 div), the innovations (qM, qM), the
    gains (M mult), the estimate update (qM, qM) and the upper triangle of ``P``
    (M(M+1) mult, M(M+1)/2 add).

    Parameters
    ----------
    M : int
        Number of regressors.
    n_outputs : int, default 1
        Outputs sharing the regressor row (one covariance for all).

    Returns
    -------
    OperationCount
        ``additions = (3M² + 3M)/2 + 2qM``, ``multiplications = 2M² + 4M + 2qM``,
        ``divisions = 2``. Bookkeeping (history, log-likelihood) is not counted.

    Examples
    --------
    >>> from rplik.metrics import rls_operation_counts
    >>> rls_operation_counts(4)
    OperationCount(additions=38, multiplications=56, divisions=2)
    """
    M = _check_m(M)
    q = _check_m(n_outputs, "n_outputs")
    return OperationCount(
        additions=(3 * M * M + 3 * M) // 2 + 2 * q * M,
        multiplications=2 * M * M + 4 * M + 2 * q * M,
        divisions=2,
    )


def paper_operation_counts(M: int) -> dict[str, OperationCount]:
    """Table 5 of the RLSPSO paper, as printed, for ``M`` regressors.

    Parameters
    ----------
    M : int
        Number of regressors (length of one regressor row), >= 1.

    Returns
    -------
    dict of str to OperationCount
        Per-sample counts of ``"LS"``, ``"RLS"`` and ``"RLSPSO"``.

    Examples
    --------
    >>> from rplik.metrics import paper_operation_counts
    >>> paper_operation_counts(4)["RLS"]
    OperationCount(additions=63, multiplications=141, divisions=1)
    """
    M = _check_m(M)
    return {
        "LS": OperationCount(2 * M * M + 2 * M, 4 * M * M + 6 * M + 1, 1),
        "RLS": OperationCount(3 * M * M + 4 * M - 1, 6 * M * M + 11 * M + 1, 1),
        "RLSPSO": OperationCount(2 * M * M + 3 * M - 1, 4 * M * M + 8 * M + 1, 1),
    }


def operation_counts(M: int, n_outputs: int = 1) -> dict[str, dict[str, OperationCount]]:
    """rplik's per-sample counts next to the paper's Table 5.

    ``PSOTunedRLS`` runs the same update as ``RecursiveLeastSquares`` once tuned (the swarm
    only chooses ``P0``), so both have the same per-sample count; tuning costs
    ``n_particles × iters × n_runs`` filter passes on top.

    Parameters
    ----------
    M : int
        Number of regressors, >= 1.
    n_outputs : int, default 1
        Outputs sharing the regressor row.

    Returns
    -------
    dict
        ``{"rplik": {"RLS": ..., "RLSPSO": ...}, "paper": {"LS": ..., "RLS": ..., "RLSPSO": ...}}``

    Examples
    --------
    >>> from rplik.metrics import operation_counts
    >>> operation_counts(4)["rplik"]["RLSPSO"].multiplications
    56
    """
    ours = rls_operation_counts(M, n_outputs)
    return {"rplik": {"RLS": ours, "RLSPSO": ours}, "paper": paper_operation_counts(M)}
