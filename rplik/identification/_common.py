"""The identification workflow shared by the arm and the single-axis models."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._reduce import sum_of_squares
from rplik._validation import as_finite_array, check_choice
from rplik.exceptions import ParameterError, ShapeError
from rplik.identification._chunked import LogChunks, fit_ls_chunked
from rplik.identification._linear import (
    METHODS,
    LinearFit,
    _rank_check,
    fit_linear,
    friction_mask,
    precheck,
)
from rplik.identification.results import IdentificationResult, evaluate

__all__ = ["WEIGHTINGS", "check_signals", "check_threshold", "joint_weights", "run_identification"]

#: Row weightings: none, or Gautier's per-joint inverse noise standard deviation.
WEIGHTINGS: tuple[str, ...] = ("none", "joint")


def joint_weights(
    W: NDArray[np.float64],
    tau: NDArray[np.float64],
    mask: NDArray[np.bool_],
    names: tuple[str, ...],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per-joint noise standard deviations and row weights (Gautier's weighted LS).

    A first ordinary LS fit on all used rows gives residuals ``r_j`` per joint;
    ``sigma_j² = ||r_j||² / (N_j - p_j)`` with ``N_j`` the used rows of joint ``j`` and ``p_j``
    the parameters that appear in them. The weights ``sigma_max / sigma_j`` (at least 1) whiten
    the rows up to one common factor ``sigma_max``, which the weighted fit's residual variance
    then estimates.
    ``sigma_j`` is floored at ``1e-9`` of the joint's RMS effort (noise-free logs).
    """
    A, b = W[mask], tau[mask]
    _rank_check(A, names)
    beta = np.linalg.lstsq(A, b, rcond=None)[0]
    r = tau.shape[1]
    sigma = np.empty(r)
    for j in range(r):
        rows = W[mask[:, j], j, :]
        n_j = rows.shape[0]
        p_j = int(np.sum(np.any(rows != 0.0, axis=0)))
        if n_j <= p_j:
            raise ParameterError(
                f"Joint {j + 1} has {n_j} used rows for its {p_j} parameters: too few to "
                "estimate its noise level for weighting='joint'. Use weighting='none'."
            )
        res = tau[mask[:, j], j] - rows @ beta
        rms = float(np.sqrt(np.mean(tau[mask[:, j], j] ** 2)))
        sigma[j] = max(float(np.sqrt(sum_of_squares(res) / (n_j - p_j))), 1e-9 * rms, 1e-300)
    return sigma, sigma.max() / sigma


def check_signals(owner: str, width: int, **arrays: ArrayLike) -> list[NDArray[np.float64]]:
    """Finite float arrays ``(n, width)`` of equal length (``(n,)`` accepted for width 1)."""
    out = []
    for name, value in arrays.items():
        arr = np.asarray(value, dtype=float) if not isinstance(value, np.ndarray) else value
        if width == 1 and np.ndim(arr) == 1:
            arr = np.asarray(arr, dtype=float)[:, None]
        out.append(as_finite_array(arr, name, (None, width), owner))
    lengths = {a.shape[0] for a in out}
    if len(lengths) != 1:
        described = ", ".join(f"{n} {a.shape}" for n, a in zip(arrays, out, strict=True))
        raise ShapeError(f"The signals of {owner} must have the same length. Got {described}.")
    return out


def check_threshold(value: ArrayLike, width: int, owner: str) -> NDArray[np.float64]:
    """A non-negative velocity threshold per joint ``(width,)``."""
    arr = np.broadcast_to(
        as_finite_array(value, "velocity_threshold", None, owner), (width,)
    ).copy()
    if np.any(arr < 0):
        raise ParameterError(
            f"The 'velocity_threshold' parameter of {owner} must be non-negative. "
            f"Got {arr.tolist()} instead."
        )
    return arr


def _fit_whole(
    regressor: Callable[..., NDArray[np.float64]],
    q: NDArray[np.float64],
    qd: NDArray[np.float64],
    qdd: NDArray[np.float64],
    tau: NDArray[np.float64],
    mask: NDArray[np.bool_],
    names: tuple[str, ...],
    method: str,
    lam: float,
    P0: float,
    pso: dict[str, Any] | None,
    seed: int | None,
    weighting: str,
) -> tuple[LinearFit, dict[str, Any]]:
    """The recursive methods: the whole stacked regressor ``W`` at once."""
    W = regressor(q, qd, qdd)
    precheck(W, mask, names, method)
    extra: dict[str, Any] = {"weighting": weighting}
    common = {"method": method, "lam": lam, "P0": P0, "pso": pso, "seed": seed}
    if weighting == "joint" and tau.shape[1] > 1:
        noise_std, w = joint_weights(W, tau, mask, names)
        extra["noise_std"] = noise_std.tolist()
        extra["row_weights"] = w.tolist()
        W *= w[None, :, None]
        return fit_linear(W, tau * w, mask, names, **common), extra
    return fit_linear(W, tau, mask, names, **common), extra


def run_identification(
    regressor: Callable[..., NDArray[np.float64]],
    make_model: Callable[[NDArray[np.float64]], Any],
    names: tuple[str, ...],
    units: tuple[str, ...],
    q: NDArray[np.float64],
    qd: NDArray[np.float64],
    qdd: NDArray[np.float64],
    tau: NDArray[np.float64],
    threshold: NDArray[np.float64],
    *,
    method: str,
    lam: float,
    P0: float,
    pso: dict[str, Any] | None,
    seed: int | None,
    settings: dict[str, Any],
    weighting: str = "none",
) -> IdentificationResult:
    """Fit, wrap the identified model and its statistics.

    ``method="ls"`` never holds the stacked regressor: it is built and folded into a QR factor
    chunk by chunk (:mod:`rplik.identification._chunked`, ``O(p²)`` memory beyond the log). The
    recursive methods run over the whole log and hold ``W`` ``(n, r, p)`` (and the estimate
    history ``(n, p)``). ``regressor(q, qd, qdd, start=0)`` takes the log index of its first
    sample (for error messages; :func:`rplik.identification.rigid.finite_regressor` wraps one).
    """
    check_choice(weighting, "weighting", WEIGHTINGS)
    check_choice(method, "method", METHODS)
    mask = friction_mask(qd, threshold)
    if method == "ls":
        log = LogChunks(regressor, q, qd, qdd, tau, mask)
        fit, extra = fit_ls_chunked(log, names, weighting=weighting)
    else:
        fit, extra = _fit_whole(
            regressor, q, qd, qdd, tau, mask, names, method, lam, P0, pso, seed, weighting
        )
    model = make_model(fit.estimate)
    return IdentificationResult.from_fit(
        fit,
        model=model,
        method=method,
        names=names,
        units=units,
        identification=evaluate(model, q, qd, qdd, tau, threshold),
        velocity_threshold=threshold,
        settings={**settings, **extra, **fit.settings},
    )
