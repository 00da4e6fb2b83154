"""One way to build an estimator by name: batch LS, RLS or PSO-tuned RLS.

Every part of rplik that lets its user choose the method (``identify_rpp`` and the axis models,
``identify_kinematics``, ``rplik reproduce``) builds it here, so a method name means the same
estimator, with the same PSO settings, everywhere.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rplik._validation import check_choice
from rplik.exceptions import ParameterError
from rplik.filters.batch import BatchLeastSquares
from rplik.filters.directional import DirectionalForgettingRLS
from rplik.filters.gradient import GradientEstimator, NormalizedGradient
from rplik.filters.kalman import RandomWalkKalman
from rplik.filters.pso import PSOTunedRLS
from rplik.filters.rls import RecursiveLeastSquares
from rplik.filters.sqrt_rls import SquareRootRLS
from rplik.filters.window import SlidingWindowLS

__all__ = ["METHODS", "PSO_DEFAULTS", "ROW_METHODS", "make_estimator", "pso_settings"]

#: Method names: batch least squares, recursive least squares, PSO-tuned RLS, square-root RLS.
METHODS: tuple[str, ...] = ("ls", "rls", "rlspso", "rls-sqrt")

#: Recursive methods with one regressor row per sample (MATLAB recursiveLS's other modes):
#: random-walk Kalman filter, normalized gradient, gradient, sliding window, directional
#: forgetting. ``make_estimator`` builds them too; their settings go in ``options``.
ROW_METHODS: tuple[str, ...] = ("kf", "nlms", "gradient", "window", "rls-df")

#: Swarm settings of ``make_estimator("rlspso")`` unless ``pso`` names a preset: the ``"stable"``
#: coefficients with a small swarm (20 particles, 10 iterations, 1 run: a few hundred filter
#: passes), ``P0`` searched in log space up to ``1e8`` (the weak prior of plain RLS is inside
#: the bounds) and scored on the second half of the data (``holdout=0.5``), so that the swarm
#: is not paid for a ridge prior that shortens the transient but biases the estimate.
PSO_DEFAULTS: dict[str, Any] = {
    "n_particles": 20,
    "iters": 10,
    "n_runs": 1,
    "bounds": (1e-2, 1e8),
    "space": "log",
    "holdout": 0.5,
}


def make_estimator(
    method: str,
    dim_x: int,
    dim_z: int = 1,
    *,
    shared_regressor: bool = False,
    lam: float = 1.0,
    P0: ArrayLike = 1000.0,
    x0: ArrayLike | None = None,
    max_trace: float | None = None,
    pso: dict[str, Any] | None = None,
    seed: int | np.random.Generator | None = 0,
    options: dict[str, Any] | None = None,
) -> Any:
    """The estimator that ``method`` names, not yet fitted.

    Parameters
    ----------
    method : {"ls", "rls", "rlspso", "rls-sqrt", "kf", "nlms", "gradient", "window", "rls-df"}
        :class:`BatchLeastSquares` (no prior: ``lam``, ``P0``, ``x0``, ``max_trace`` and ``pso``
        are not used), :class:`RecursiveLeastSquares`, :class:`PSOTunedRLS` (call its
        ``tune`` before filtering), or :class:`SquareRootRLS` (``P0`` may be ``"diffuse"``).
    dim_x, dim_z, shared_regressor
        Problem size and layout, as in :class:`RecursiveLeastSquares`.
    lam, P0, x0, max_trace
        Settings of the recursive methods (in ``rlspso`` the filter runs with the tuned
        ``P0_`` once ``tune`` has run; ``P0`` stays as given).
    pso : dict, optional
        Settings of :class:`PSOTunedRLS` (``preset``, ``n_particles``, ``iters``, ``n_runs``,
        ``bounds``, ...). Without a ``preset`` key they override :data:`PSO_DEFAULTS`; with one,
        they override that preset. A value of None keeps the preset's setting.
    seed : int, numpy.random.Generator or None, default 0
        Seed of the swarm (``rlspso``).
    options : dict, optional
        Settings of a :data:`ROW_METHODS` estimator beyond ``x0``: ``Q``, ``R`` (``"kf"``, with
        ``P0``), ``mu``, ``bias`` (``"nlms"``), ``mu`` (``"gradient"``), ``window``
        (``"window"``); ``"rls-df"`` takes ``lam`` and ``P0``.

    Returns
    -------
    BatchLeastSquares, RecursiveLeastSquares, PSOTunedRLS, SquareRootRLS, or the
    :data:`ROW_METHODS` estimator named

    Raises
    ------
    ParameterError
        If ``method`` is not one of :data:`METHODS` or :data:`ROW_METHODS`, a setting is
        invalid, or a row method is given a ``lam``, ``P0``, ``max_trace`` or ``pso`` it does
        not use.

    Examples
    --------
    >>> from rplik.filters import make_estimator
    >>> make_estimator("rls", 4, 3, shared_regressor=True, P0=5.0)
    RecursiveLeastSquares(dim_x=4, dim_z=3, shared_regressor=True, lam=1.0, P0=5.0, x0=None, max_trace=None)
    >>> s = make_estimator("rlspso", 4).settings
    >>> s.n_particles, s.iters, s.n_runs, s.bounds, s.space
    (20, 10, 1, (0.01, 100000000.0), 'log')
    >>> make_estimator("rlspso", 4, pso={"preset": "paper"}).settings.n_particles
    60
    >>> make_estimator("window", 3, options={"window": 50})
    SlidingWindowLS(dim_x=3, dim_z=1, shared_regressor=False, window=50, x0=None)
    """
    check_choice(method, "method", METHODS + ROW_METHODS, "make_estimator")
    if method in ROW_METHODS:
        unused = {"max_trace": max_trace is not None, "pso": pso is not None}
        unused["lam"] = lam != 1.0 and method != "rls-df"
        unused["P0"] = not _is_default_p0(P0) and method not in ("kf", "rls-df")
        for name, given in unused.items():
            if given:  # a setting the method does not have is refused, not dropped
                raise ParameterError(
                    f"make_estimator({method!r}) does not use the {name!r} argument."
                )
        return _row_estimator(method, dim_x, dim_z, shared_regressor, lam, P0, x0, options)
    if method == "ls":
        return BatchLeastSquares(dim_x, dim_z, shared_regressor=shared_regressor)
    common = {"lam": lam, "P0": P0, "x0": x0, "shared_regressor": shared_regressor}
    if method == "rls":
        return RecursiveLeastSquares(dim_x, dim_z, max_trace=max_trace, **common)
    if method == "rls-sqrt":
        return SquareRootRLS(dim_x, dim_z, max_trace=max_trace, **common)
    return PSOTunedRLS(dim_x, dim_z, max_trace=max_trace, seed=seed, **common, **pso_settings(pso))


def _is_default_p0(P0: ArrayLike) -> bool:
    """Whether ``P0`` is make_estimator's default (a string such as "diffuse" is not)."""
    return isinstance(P0, (int, float, np.integer, np.floating)) and float(P0) == 1000.0


def _row_estimator(
    method: str,
    dim_x: int,
    dim_z: int,
    shared: bool,
    lam: float,
    P0: ArrayLike,
    x0: ArrayLike | None,
    options: dict[str, Any] | None,
) -> Any:
    """The :data:`ROW_METHODS` estimator ``method`` names (see :func:`make_estimator`)."""
    kw = {"x0": x0, "shared_regressor": shared, **(options or {})}
    if method == "kf":
        return RandomWalkKalman(dim_x, dim_z, P0=P0, **kw)
    if method == "nlms":
        return NormalizedGradient(dim_x, dim_z, **kw)
    if method == "gradient":
        return GradientEstimator(dim_x, dim_z, **kw)
    if method == "window":
        return SlidingWindowLS(dim_x, dim_z, **kw)
    return DirectionalForgettingRLS(dim_x, dim_z, lam=lam, P0=P0, **kw)


def pso_settings(pso: dict[str, Any] | None = None) -> dict[str, Any]:
    """The :class:`PSOTunedRLS` keyword arguments that ``make_estimator("rlspso", pso=pso)`` uses.

    Parameters
    ----------
    pso : dict, optional
        Settings given by the caller (see :func:`make_estimator`).

    Returns
    -------
    dict
        :data:`PSO_DEFAULTS` updated by ``pso`` (or ``pso`` alone when it names a preset),
        without the entries that are None.

    Examples
    --------
    >>> pso_settings({"n_runs": 3})  # doctest: +NORMALIZE_WHITESPACE
    {'n_particles': 20, 'iters': 10, 'n_runs': 3, 'bounds': (0.01, 100000000.0),
     'space': 'log', 'holdout': 0.5}
    >>> pso_settings({"preset": "paper", "n_particles": None})
    {'preset': 'paper'}
    """
    given = dict(pso or {})
    merged = given if "preset" in given else {**PSO_DEFAULTS, **given}
    return {k: v for k, v in merged.items() if v is not None}
