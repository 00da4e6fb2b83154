"""The covariance of an RLS estimate with exponential forgetting (``lam < 1``): a sandwich.

With forgetting factor ``λ`` the RLS estimate after ``n`` samples is the weighted least-squares
solution with weights ``w_k = λ^(n-1-k)`` (the prior's weight ``λⁿ P0⁻¹`` aside)::

    x̂_n = P_n Σ_k w_k H_kᵀ z_k ,   P_n = (λⁿ P0⁻¹ + Σ_k w_k H_kᵀ H_k)⁻¹

With ``z_k = H_k x + v_k``, ``v_k`` white with variance ``σ²``, its covariance is not ``σ² P_n``
(that would need weights equal to the inverse noise variance, which ``λᵏ`` is not) but::

    Cov(x̂_n) = σ² P_n A_n P_n ,   A_n = Σ_k w_k² H_kᵀ H_k = λ² A_{n-1} + H_nᵀ H_n

(``A_n`` is the recursion that an online loop carries, ``O(M²)`` per sample: see
:class:`ForgettingCovarianceTracker`). For stationary
regressors ``P_n ≈ (1 - λ) E[HᵀH]⁻¹`` and ``A_n ≈ E[HᵀH] / (1 - λ²)``, so
``P A P ≈ P / (1 + λ)``: ``σ² P`` overstates the variance by ``1 + λ`` (the standard deviation by
``√(1 + λ) ≈ 1.41``), more where the excitation varies along the log.

``σ²`` is estimated from the weighted residuals of the final estimate, with the effective number
of samples::

    σ̂² = Σ_k w_k ‖z_k - H_k x̂_n‖² / (N_eff - tr(P_n A_n)),   N_eff = Σ_k w_k r_k

(``r_k`` the rows used at sample ``k``), which is unbiased for weighted least squares:
``E[Σ w e²] = σ² (Σ w - tr(P A))``. At ``λ = 1`` both reduce to the ordinary
``σ² (HᵀH)⁻¹`` and ``Σ e² / (N - M)``.

The coverage of the 95 % intervals this gives is tested over seeded repetitions in
``tests/filters/test_forgetting_cov.py``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._reduce import weighted_gram, weighted_sum
from rplik._validation import check_in_interval, check_int
from rplik.exceptions import ParameterError, ShapeError

__all__ = ["ForgettingCovarianceTracker", "ForgettingUncertainty", "forgetting_uncertainty"]


class ForgettingUncertainty:
    """Result of :func:`forgetting_uncertainty`.

    Attributes
    ----------
    covariance : numpy.ndarray
        ``σ̂² P A P`` ``(M, M)`` (parameter units²).
    std : numpy.ndarray
        Its standard deviations ``(M,)``.
    sigma2 : float
        Weighted noise-variance estimate ``σ̂²`` (output units²).
    n_eff : float
        Effective number of rows ``Σ w_k r_k``.
    dof : float
        ``n_eff - tr(P A)``, the divisor of ``σ̂²``.

    Examples
    --------
    >>> import numpy as np
    >>> u = ForgettingUncertainty(np.diag([4.0, 9.0]), sigma2=1.0, n_eff=50.0, dof=49.0)
    >>> u.std
    array([2., 3.])
    """

    def __init__(
        self, covariance: NDArray[np.float64], sigma2: float, n_eff: float, dof: float
    ) -> None:
        self.covariance = covariance
        self.std = np.sqrt(np.clip(np.diag(covariance), 0.0, None))
        self.sigma2 = sigma2
        self.n_eff = n_eff
        self.dof = dof

    def __repr__(self) -> str:
        return (
            f"ForgettingUncertainty(sigma2={self.sigma2:.6g}, n_eff={self.n_eff:.6g}, "
            f"dof={self.dof:.6g})"
        )


def forgetting_uncertainty(
    Hs: ArrayLike,
    zs: ArrayLike,
    x: ArrayLike,
    P: ArrayLike,
    lam: float,
    *,
    mask: ArrayLike | None = None,
) -> ForgettingUncertainty:
    """Covariance of the RLS estimate ``x`` after the run over ``(zs, Hs)`` with forgetting ``lam``.

    Parameters
    ----------
    Hs : array_like
        Regressors ``(n, M)`` (one row per sample) or ``(n, r, M)``.
    zs : array_like
        Measurements ``(n,)`` or ``(n, r)`` (output units).
    x : array_like
        The final estimate ``(M,)``.
    P : array_like
        The estimator's final ``P`` ``(M, M)``.
    lam : float
        Forgetting factor in (0, 1] that the run used (a constant one: not ``max_trace``).
    mask : array_like of bool, optional
        Rows used, ``(n,)`` or ``(n, r)`` (all by default). Unused rows must have been given to
        the estimator as zeros (as :func:`rplik.identification.fit_linear` does) and are left out
        of ``N_eff``.

    Returns
    -------
    ForgettingUncertainty

    Raises
    ------
    ShapeError
        If the shapes do not agree.
    ParameterError
        If ``lam`` is not in (0, 1] or the effective number of rows does not exceed
        ``tr(P A)`` (too short a memory to estimate ``σ²``).

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.filters import RecursiveLeastSquares, forgetting_uncertainty
    >>> rng = np.random.default_rng(0)
    >>> Hs = rng.normal(size=(3000, 2))
    >>> zs = Hs @ np.array([1.0, -1.0]) + 0.1 * rng.normal(size=3000)
    >>> rls = RecursiveLeastSquares(2, lam=0.98, P0=1e6)
    >>> _ = rls.batch_filter(zs, Hs)
    >>> u = forgetting_uncertainty(Hs, zs, rls.x, rls.P, 0.98)
    >>> bool(0.007 < u.sigma2 < 0.013)  # the noise variance is 0.01 (about 50 samples' memory)
    True
    >>> ratio = np.sqrt(0.01 * np.diag(rls.P)) / u.std  # what sigma² P overstates, ≈ √(1 + λ)
    >>> bool(np.all((ratio > 1.3) & (ratio < 1.55)))
    True
    """
    lam = check_in_interval(lam, "lam", 0.0, 1.0, "forgetting_uncertainty", closed="right")
    H = np.asarray(Hs, dtype=float)
    z = np.asarray(zs, dtype=float)
    if H.ndim == 2:
        H = H[:, None, :]
    if H.ndim != 3:
        raise ShapeError(f"The 'Hs' argument must have shape (n, M) or (n, r, M). Got {H.shape}.")
    n, r, M = H.shape
    z = z.reshape(n, r) if z.size == n * r else z
    if z.shape != (n, r):
        raise ShapeError(f"The 'zs' argument must have {n * r} values (n, r). Got {np.shape(zs)}.")
    xv = np.asarray(x, dtype=float).reshape(-1)
    Pm = np.asarray(P, dtype=float)
    if xv.shape != (M,) or Pm.shape != (M, M):
        raise ShapeError(
            f"The 'x' and 'P' arguments must have shapes ({M},) and ({M}, {M}). Got "
            f"{np.shape(x)} and {Pm.shape}."
        )
    used = np.ones((n, r), dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    if used.size == n * r:
        used = used.reshape(n, r)
    if used.shape != (n, r):
        raise ShapeError(f"The 'mask' argument must have shape ({n}, {r}). Got {used.shape}.")
    # w_k = λ^(n-1-k), computed in logs (λ^k underflows harmlessly to 0 for old samples)
    w = np.exp((n - 1 - np.arange(n)) * np.log(lam)) if lam < 1.0 else np.ones(n)
    Hu = np.where(used[:, :, None], H, 0.0).reshape(n * r, M)
    wr = np.repeat(w, r)
    A = weighted_gram(Hu, wr * wr)  # summed over the rows without threaded BLAS (_reduce)
    PAP = Pm @ A @ Pm
    PAP = 0.5 * (PAP + PAP.T)
    e = np.where(used, z - H @ xv, 0.0)
    n_eff = weighted_sum(w, used.sum(axis=1))
    dof = n_eff - float(np.trace(Pm @ A))
    if not dof > 0.0:
        raise ParameterError(
            f"The effective number of rows ({n_eff:.3g}) does not exceed tr(P A) "
            f"({n_eff - dof:.3g}): lam={lam} remembers too few samples to estimate sigma²."
        )
    sigma2 = weighted_sum(w, (e * e).sum(axis=1)) / dof
    return ForgettingUncertainty(sigma2 * PAP, sigma2, n_eff, dof)


class ForgettingCovarianceTracker:
    """The same uncertainty, carried along an online RLS loop in ``O(M² r)`` per sample.

    Feed it each sample's regressor and the RLS step's innovation ``y`` and ``S`` (the
    estimator's attributes after ``update``); ask for :meth:`uncertainty` with the current ``P``
    whenever a controller needs it. It carries::

        A_k = λ² A_{k-1} + H_kᵀ H_k
        J_k = λ J_{k-1} + y_kᵀ S_k⁻¹ y_k          (= Σ w ‖z - H x̂_k‖², the RLS identity)
        N_k = λ N_{k-1} + r_k                     (r_k: rows of H_k that are not all zero)

    and returns ``σ̂² = J / (N - tr(P A))`` and ``σ̂² P A P``: the figures of
    :func:`forgetting_uncertainty` (``J`` also holds the prior's term ``λᵏ‖x̂ - x0‖²_{P0⁻¹}``,
    negligible once the prior is forgotten; tested to agree to 1e-8).

    Parameters
    ----------
    dim_x : int
        Number of parameters ``M``.
    lam : float
        The RLS forgetting factor in (0, 1].

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.filters import RecursiveLeastSquares, ForgettingCovarianceTracker
    >>> rng = np.random.default_rng(1)
    >>> rls, track = RecursiveLeastSquares(2, lam=0.98, P0=1e6), ForgettingCovarianceTracker(2, 0.98)
    >>> for k in range(2000):
    ...     h = rng.normal(size=2)
    ...     _ = rls.update(h @ [1.0, 2.0] + 0.1 * rng.normal(), h)  # returns the prediction
    ...     track.update(h, rls.y, rls.S)
    >>> bool(0.006 < track.uncertainty(rls.P).sigma2 < 0.014)
    True
    """

    def __init__(self, dim_x: int, lam: float) -> None:
        owner = "ForgettingCovarianceTracker"
        self.dim_x = check_int(dim_x, "dim_x", owner)
        self.lam = check_in_interval(lam, "lam", 0.0, 1.0, owner, closed="right")
        self.reset()

    def reset(self) -> None:
        """Forget every sample."""
        self.A = np.zeros((self.dim_x, self.dim_x))
        self.J = 0.0
        self.n_eff = 0.0

    def update(self, H: ArrayLike, y: ArrayLike, S: ArrayLike) -> None:
        """Add one sample: regressor ``H`` (M,) or (r, M), innovation ``y`` (r,), ``S`` (r, r).

        Raises
        ------
        ShapeError
            If the shapes do not agree.
        """
        Hm = np.atleast_2d(np.asarray(H, dtype=float))
        yv = np.asarray(y, dtype=float).reshape(-1)
        Sm = np.atleast_2d(np.asarray(S, dtype=float))
        r = Hm.shape[0]
        if Hm.shape[1] != self.dim_x or yv.shape != (r,) or Sm.shape != (r, r):
            raise ShapeError(
                f"ForgettingCovarianceTracker.update needs H ({r}, {self.dim_x}), y ({r},) and "
                f"S ({r}, {r}). Got {Hm.shape}, {yv.shape} and {Sm.shape}."
            )
        lam = self.lam
        self.A = lam * lam * self.A + Hm.T @ Hm
        quad = float(yv @ np.linalg.solve(Sm, yv)) if r > 1 else float(yv[0] ** 2 / Sm[0, 0])
        self.J = lam * self.J + quad
        self.n_eff = lam * self.n_eff + float(np.any(Hm != 0.0, axis=1).sum())

    def uncertainty(self, P: ArrayLike) -> ForgettingUncertainty:
        """``σ̂² P A P`` and ``σ̂²`` with the estimator's current ``P`` (M, M).

        Returns
        -------
        ForgettingUncertainty

        Raises
        ------
        ParameterError
            If the effective number of rows does not exceed ``tr(P A)`` yet.
        """
        Pm = np.asarray(P, dtype=float)
        if Pm.shape != (self.dim_x, self.dim_x):
            raise ShapeError(f"The 'P' argument must have shape ({self.dim_x}, {self.dim_x}).")
        dof = self.n_eff - float(np.sum(Pm * self.A))  # tr(P A), both symmetric
        if not dof > 0.0:
            raise ParameterError(
                f"The effective number of rows ({self.n_eff:.3g}) does not exceed tr(P A) yet."
            )
        sigma2 = self.J / dof
        PAP = Pm @ self.A @ Pm
        return ForgettingUncertainty(sigma2 * 0.5 * (PAP + PAP.T), sigma2, self.n_eff, dof)
