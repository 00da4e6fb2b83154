"""Solve ``tau = W beta`` by LS, RLS or PSO-tuned RLS, with the classical statistics.

The robot-specific modules (:mod:`~rplik.identification.rigid`, :mod:`~rplik.identification.axis`)
build a stacked regressor ``W`` ``(n, r, p)`` (``r`` joints per sample, ``p`` parameters), the
measured efforts ``tau`` ``(n, r)`` and a mask of the rows to use; this module identifies
``beta`` with the estimators of :mod:`rplik.filters` and computes what an identification
report needs (Gautier's standard deviations, the condition number, relative errors).

Excluded rows (low-velocity samples, see :func:`friction_mask`) are zeroed in both ``W`` and
``tau`` before they reach an estimator: a zero row adds nothing to ``WᵀW`` or ``Wᵀτ`` and an RLS
step with a zero row leaves ``x`` unchanged, so zeroing is exactly exclusion while the
time axis stays intact for the recursive estimators.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rplik._reduce import sum_of_squares
from rplik._validation import check_choice
from rplik.exceptions import ParameterError, RplikError
from rplik.filters.factory import METHODS, make_estimator, pso_settings
from rplik.filters.forgetting_cov import forgetting_uncertainty

__all__ = ["METHODS", "IdentifiabilityError", "LinearFit", "fit_linear", "friction_mask"]

#: Relative singular-value threshold (column-normalised regressor) below which a direction of
#: the parameter space counts as not identified.
RANK_TOL = 1e-9


class IdentifiabilityError(RplikError, ValueError):
    """The log does not excite every parameter: the stacked regressor is rank deficient.

    The message names the parameter combination that the data cannot distinguish.

    Examples
    --------
    A joint that never reverses makes its Coulomb friction and its offset collinear:

    >>> import numpy as np
    >>> from rplik.identification import identify_axis
    >>> t = np.arange(0, 10, 0.01)  # s
    >>> q, qd, qdd = 2.0 * t + np.sin(t), 2.0 + np.cos(t), -np.sin(t)  # qd > 0 throughout
    >>> try:
    ...     identify_axis(q, qd, qdd, 3.0 * qdd + 2.0 * qd + 0.5, kind="revolute")
    ... except IdentifiabilityError as exc:
    ...     print(isinstance(exc, ValueError))
    True
    """


@dataclass(frozen=True)
class LinearFit:
    """What one linear identification found (internal; wrapped by the public result).

    Attributes
    ----------
    estimate, std : numpy.ndarray
        Parameters and their standard deviations ``(p,)``.
    covariance : numpy.ndarray
        Parameter covariance ``(p, p)``.
    sigma2 : float
        Residual variance ``||r||² / (N_rows - p)`` in the effort unit squared; with
        forgetting (``lam < 1``) the weighted estimate of
        :func:`rplik.filters.forgetting_uncertainty`, whose sandwich ``σ² P A P`` is then
        ``covariance``.
    condition_number, condition_number_scaled : float
        2-norm condition number of the stacked used rows of ``W``, as is and with unit-norm
        columns.
    n_rows : int
        Number of rows used.
    history : numpy.ndarray or None
        Estimate after every sample ``(n, p)`` (recursive methods only).
    pso : object or None
        The :class:`rplik.filters.PSOResult` of the tuning (``rlspso`` only).
    settings : dict
        Estimator settings actually used.
    """

    estimate: NDArray[np.float64]
    std: NDArray[np.float64]
    covariance: NDArray[np.float64]
    sigma2: float
    condition_number: float
    condition_number_scaled: float
    n_rows: int
    history: NDArray[np.float64] | None
    pso: Any
    settings: dict[str, Any]


def friction_mask(qd: NDArray[np.float64], threshold: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Rows usable with a Coulomb-friction model: ``|qd_j| >= threshold_j`` ``(n, r)``.

    ``sign(qd)`` is ill-defined near zero velocity (stiction, encoder noise flipping the sign),
    so those rows are left out of the regression; callers report how many.
    """
    return np.abs(qd) >= threshold


def _rank_check(
    A: NDArray[np.float64], names: tuple[str, ...]
) -> tuple[float, float, NDArray[np.float64]]:
    # Singular values of A are those of its triangular factor R (p x p): QR first is cheaper,
    # and the caller reuses R (the LS covariance).
    R = np.linalg.qr(A, mode="r")
    return (*factor_rank_check(R, np.linalg.norm(A, axis=0) == 0.0, names, A=A), R)


def factor_rank_check(
    R: NDArray[np.float64],
    dead: NDArray[np.bool_],
    names: tuple[str, ...],
    *,
    A: NDArray[np.float64] | None = None,
) -> tuple[float, float]:
    """Refuse a rank-deficient regressor from its QR factor; return its condition numbers.

    Parameters
    ----------
    R : numpy.ndarray, shape (p, p)
        Triangular factor of the used rows ``A = QR`` (same singular values, same column norms).
    dead : numpy.ndarray of bool, shape (p,)
        Columns of ``A`` that are zero on every used row.
    names : tuple of str
        Parameter names (for messages).
    A : numpy.ndarray, optional
        The rows themselves, for their column norms (the whole-log path); without it the
        norms of ``R``'s columns, equal up to rounding. The column-normalised factor is
        ``R / norms`` either way: ``A D = Q (R D)`` with ``R D`` still triangular, so it is the
        triangular factor of ``A / norms`` without a second QR of the tall ``A``.

    Returns
    -------
    float, float
        2-norm condition numbers of ``A`` and of ``A`` with unit-norm columns.
    """
    bad = [names[i] for i in np.flatnonzero(dead)]
    if bad:
        raise IdentifiabilityError(
            f"The log does not excite the parameter(s) {', '.join(bad)}: their regressor "
            "columns are zero on every used sample (no motion or all samples excluded)."
        )
    norms = np.linalg.norm(A if A is not None else R, axis=0)
    s_raw = np.linalg.svd(R, compute_uv=False)
    scaled = R / norms
    _, s, vt = np.linalg.svd(scaled)
    if s[-1] < RANK_TOL * s[0]:
        v = vt[-1] / norms  # null direction in the original parameter units
        v = v / np.max(np.abs(v))
        v = v * np.sign(v[np.flatnonzero(np.abs(v) > 1e-3)[0]])  # sign: first term positive
        terms = " ".join(f"{c:+.3g}*{n}" for c, n in zip(v, names, strict=True) if abs(c) > 1e-3)
        raise IdentifiabilityError(
            f"The log does not separate the parameters: the combination {terms} has no "
            f"effect on the efforts (regressor rank {int(np.sum(s >= RANK_TOL * s[0]))} < "
            f"{len(names)}). Excite the joints involved or drop a parameter (e.g. offsets)."
        )
    return float(s_raw[0] / s_raw[-1]), float(s[0] / s[-1])


def precheck(
    W: NDArray[np.float64], mask: NDArray[np.bool_], names: tuple[str, ...], method: str
) -> tuple[float, float, NDArray[np.float64]]:
    """Check the method, the number of used rows and the rank.

    Returns the two condition numbers of :func:`factor_rank_check` and the triangular factor
    ``R`` (p, p) of the used rows ``W[mask]``.
    """
    check_choice(method, "method", METHODS)
    p = W.shape[2]
    n_rows = int(mask.sum())
    if n_rows <= p:
        raise ParameterError(
            f"Identification needs more used rows than the {p} parameters; the log gives "
            f"{n_rows} (after excluding low-velocity samples)."
        )
    return _rank_check(W[mask], names)


def fit_linear(
    W: NDArray[np.float64],
    tau: NDArray[np.float64],
    mask: NDArray[np.bool_],
    names: tuple[str, ...],
    *,
    method: str = "ls",
    lam: float = 1.0,
    P0: float = 1e8,
    pso: dict[str, Any] | None = None,
    seed: int | None = 0,
) -> LinearFit:
    """Identify ``beta`` in ``tau = W beta`` on the rows selected by ``mask``.

    Parameters
    ----------
    W : numpy.ndarray, shape (n, r, p)
        Stacked regressor.
    tau : numpy.ndarray, shape (n, r)
        Measured efforts (N·m / N).
    mask : numpy.ndarray of bool, shape (n, r)
        Rows to use.
    names : tuple of str
        Parameter names (for messages).
    method : {"ls", "rls", "rlspso", "rls-sqrt"}
        Batch LS (:class:`rplik.filters.BatchLeastSquares`), RLS with forgetting factor ``lam``
        (:class:`rplik.filters.RecursiveLeastSquares`) or PSO-tuned RLS
        (:class:`rplik.filters.PSOTunedRLS`, tuning ``diag(P0)``).
    lam : float
        Forgetting factor of the recursive methods, in (0, 1].
    P0 : float
        Initial covariance ``P0 I`` of RLS (parameter units² per effort unit²).
    pso : dict, optional
        Swarm settings of ``rlspso`` over :data:`rplik.filters.PSO_DEFAULTS` (e.g.
        ``n_particles``, ``iters``, ``n_runs``, ``bounds``, ``preset``; see
        :func:`rplik.filters.make_estimator`).
    seed : int or None
        Seed of the swarm.

    Returns
    -------
    LinearFit

    Raises
    ------
    IdentifiabilityError
        If the used rows do not have full column rank.
    ParameterError
        If ``method`` is unknown or there are not more used rows than parameters.
    """
    _n, r, p = W.shape
    Wz = np.where(mask[:, :, None], W, 0.0)
    tz = np.where(mask, tau, 0.0)
    A = W[mask]  # (N_rows, p)
    b = tau[mask]
    n_rows = int(A.shape[0])
    cond, cond_scaled, R = precheck(W, mask, names, method)
    history = None
    pso_result = None
    settings: dict[str, Any] = {"method": method}
    est = make_estimator(method, p, r, lam=lam, P0=P0, pso=pso, seed=seed)
    if method == "ls":
        est.fit(tz, Wz)
        beta = np.asarray(est.x, dtype=float).copy()
        resid = b - A @ beta
        sigma2 = sum_of_squares(resid) / (n_rows - p)
        # Gautier: cov = sigma² (WᵀW)⁻¹, via the SVD of R (A = QR).
        _, s, vt = np.linalg.svd(R)
        cov = sigma2 * (vt.T / s**2) @ vt
    else:
        if method == "rlspso":
            pso_result = est.tune(tz, Wz)
            settings["pso"] = pso_settings(pso)
            settings["P0_diag"] = pso_result.P0_diag.tolist()
        res = est.batch_filter(tz, Wz, store_covariance=False)
        history = np.asarray(res.x)
        beta = np.asarray(est.x, dtype=float).copy()
        resid = b - A @ beta
        sigma2 = sum_of_squares(resid) / (n_rows - p)
        # with lam = 1 and a weak prior sigma² P is Gautier's sigma² (WᵀW)⁻¹; with forgetting
        # it overstates the scatter of beta: the sandwich sigma² P A P of the weighted fit
        # (rplik.filters.forgetting_cov states the formula; its coverage is tested)
        if lam < 1.0:
            unc = forgetting_uncertainty(Wz, tz, beta, est.P, lam, mask=mask)
            sigma2, cov = unc.sigma2, unc.covariance
            settings["sigma2_weighting"] = "forgetting"
        else:
            cov = sigma2 * np.asarray(est.P, dtype=float)
        settings["lam"] = lam
        settings["P0"] = settings["P0_diag"] if method == "rlspso" else P0
    cov = 0.5 * (cov + cov.T)
    std = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    return LinearFit(
        estimate=beta,
        std=std,
        covariance=cov,
        sigma2=sigma2,
        condition_number=cond,
        condition_number_scaled=cond_scaled,
        n_rows=n_rows,
        history=history,
        pso=pso_result,
        settings=settings,
    )


def relative_errors(
    tau: NDArray[np.float64], tau_hat: NDArray[np.float64], mask: NDArray[np.bool_]
) -> NDArray[np.float64]:
    """``||tau_j - tau_hat_j|| / ||tau_j||`` per joint over the masked rows ``(r,)``."""
    d = np.where(mask, tau - tau_hat, 0.0)
    t = np.where(mask, tau, 0.0)
    num = np.sqrt(np.sum(d**2, axis=0))
    den = np.sqrt(np.sum(t**2, axis=0))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / den, np.nan)
