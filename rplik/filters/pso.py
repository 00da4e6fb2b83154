"""RLS with its initial covariance (and optionally λ) tuned by particle swarm: the RLSPSO."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import check_choice, check_in_interval, check_int
from rplik.exceptions import ParameterError
from rplik.filters._params import HyperParameter, check_bool
from rplik.filters._swarm import (  # noqa: F401 - re-exported: rplik.filters.pso's names
    _BH_STRATEGIES,
    PSO_PRESETS,
    ProgressCallback,
    PSOResult,
    PSOSettings,
    SwarmRuns,
    _global_best_pso,
    _interval,
    _legacy_seeds,
    _quiet_pyswarms,
    isolated_global_rng,
    run_swarms,
)
from rplik.filters.base import covariance_from
from rplik.filters.rls import RecursiveLeastSquares
from rplik.filters.search import PredictionCost

__all__ = ["PSO_PRESETS", "PSOResult", "PSOSettings", "PSOTunedRLS"]


class PSOTunedRLS(RecursiveLeastSquares):
    """RLS with ``P0 = diag(p)`` (and optionally λ) chosen by global-best PSO (the paper's RLSPSO).

    Before :meth:`tune` it is a :class:`RecursiveLeastSquares` with the given ``P0``; ``tune``
    searches ``p`` in ``bounds`` to minimise ``J = 1 - mean(R²)`` of the filter's one-step-ahead
    predictions over the data (Eq. 28-29), keeps the result in ``P0_`` (and ``lam_``), and from
    then on the filter starts from ``diag(P0_)`` with ``lam_``. ``P0`` and ``lam`` stay what
    the user set (the scikit-learn contract); :meth:`set_params` discards the tuning.

    Parameters
    ----------
    dim_x, dim_z, lam, P0, x0, shared_regressor, max_trace
        As in :class:`RecursiveLeastSquares`.
    preset : {"stable", "paper"}, default "stable"
        Base PSO settings, see :data:`PSO_PRESETS`.
    n_particles, iters, n_runs, c1, c2, w, bounds, bh_strategy, velocity_clamp : optional
        Override one setting of the preset (see :class:`PSOSettings`).
    space : {"linear", "log"}, optional
        How the swarm moves the ``P0`` entries (default: the preset's, ``"linear"``); see
        :class:`PSOSettings`.
    holdout : float in (0, 1), optional
        Score only the predictions of the last ``holdout`` fraction of the data (the filters
        still run from the first sample). The full-data J is dominated by the start-up
        transient, which a strong prior (small ``P0``) shortens, so the swarm buys a slightly
        lower J with a ridge bias that the final estimate keeps (at λ = 1 it decays only like
        1/k); scored on a later tail, a prior pays for the bias it leaves there. None
        (default) scores every prediction, as the paper does.
    tune_lam : bool, default False
        Also search λ within ``lam_bounds``.
    lam_bounds : (float, float), default (0.9, 1.0)
        Search interval of λ, inside (0, 1].
    seed : int, numpy.random.Generator or None
        Seed of the swarm; the same seed gives bit-identical results.

    Attributes
    ----------
    P0_ : numpy.ndarray or None
        Tuned diagonal of ``P0`` ``(M,)``, set by :meth:`tune` (None before).
    lam_ : float or None
        Tuned forgetting factor (the user's ``lam`` when λ is not searched; None before).
    tuning_ : PSOResult or None
        Everything :meth:`tune` found.

    Notes
    -----
    Each swarm evaluation runs all particles as one compiled bank of filters. pyswarms draws
    from numpy's global generator, so each run is seeded with its own seed and the caller's
    global state is restored afterwards (see :func:`isolated_global_rng`).

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.filters import PSOTunedRLS
    >>> rng = np.random.default_rng(2)
    >>> Hs = rng.normal(size=(300, 2))
    >>> zs = Hs @ np.array([1.0, 3.0]) + 0.1 * rng.normal(size=300)
    >>> est = PSOTunedRLS(dim_x=2, seed=0, n_particles=10, iters=5, n_runs=1)
    >>> res = est.tune(zs, Hs)
    >>> bool(res.best_cost < 0.05)
    True
    """

    preset = HyperParameter("Base PSO settings: 'stable' or 'paper'.")
    n_particles = HyperParameter("Swarm size (None: the preset's).")
    iters = HyperParameter("Iterations per run (None: the preset's).")
    n_runs = HyperParameter("Independent runs (None: the preset's).")
    c1 = HyperParameter("Cognitive coefficient (None: the preset's).")
    c2 = HyperParameter("Social coefficient (None: the preset's).")
    w = HyperParameter("Inertia weight (None: the preset's).")
    bounds = HyperParameter("Search interval of each P0 entry (None: the preset's).")
    bh_strategy = HyperParameter("pyswarms boundary handling (None: the preset's).")
    velocity_clamp = HyperParameter("pyswarms velocity clamp (None: unclamped).")
    space = HyperParameter("'linear' or 'log': how the swarm moves P0 (None: the preset's).")
    holdout = HyperParameter("Fraction of the data whose predictions the swarm scores (None: all).")
    tune_lam = HyperParameter("Whether λ is searched too.")
    lam_bounds = HyperParameter("Search interval of λ.")
    seed = HyperParameter("Seed of the swarm.")

    def __init__(
        self,
        dim_x: int,
        dim_z: int = 1,
        *,
        lam: float = 1.0,
        P0: ArrayLike = 1000.0,
        x0: ArrayLike | None = None,
        shared_regressor: bool = False,
        max_trace: float | None = None,
        preset: str = "stable",
        n_particles: int | None = None,
        iters: int | None = None,
        n_runs: int | None = None,
        c1: float | None = None,
        c2: float | None = None,
        w: float | None = None,
        bounds: tuple[float, float] | None = None,
        bh_strategy: str | None = None,
        velocity_clamp: tuple[float, float] | None = None,
        space: str | None = None,
        holdout: float | None = None,
        tune_lam: bool = False,
        lam_bounds: tuple[float, float] = (0.9, 1.0),
        seed: int | np.random.Generator | None = None,
    ) -> None:
        self._adapt = True
        self._clear_tuning()
        self._init_params(
            dim_x=dim_x,
            dim_z=dim_z,
            lam=lam,
            P0=P0,
            x0=x0,
            shared_regressor=shared_regressor,
            max_trace=max_trace,
            preset=preset,
            n_particles=n_particles,
            iters=iters,
            n_runs=n_runs,
            c1=c1,
            c2=c2,
            w=w,
            bounds=bounds,
            bh_strategy=bh_strategy,
            velocity_clamp=velocity_clamp,
            space=space,
            holdout=holdout,
            tune_lam=tune_lam,
            lam_bounds=lam_bounds,
            seed=seed,
        )

    def _clear_tuning(self) -> None:
        self.P0_: NDArray[np.float64] | None = None
        self.lam_: float | None = None
        self.tuning_: PSOResult | None = None

    def _apply_params(self, changed: frozenset[str]) -> None:
        """Validate everything; a changed setting discards the tuning (it no longer answers
        to the settings), so the filter runs with the user's ``P0`` and ``lam`` again."""
        settings = self._settings()  # raises before anything changes
        saved = (self.P0_, self.lam_, self.tuning_)
        tuned = saved[0] is not None
        self._clear_tuning()
        if tuned:  # the filter ran with the tuned P0_: restart from the user's prior
            self._applied = None
        try:
            super()._apply_params(changed | ({"P0"} if tuned else set()))
        except BaseException:
            self.P0_, self.lam_, self.tuning_ = saved
            raise
        self.settings = settings

    def _restore_params(self, changed: frozenset[str]) -> None:
        self.settings = self._settings()
        super()._restore_params(changed)

    def _run_lam(self) -> float:
        """The tuned ``lam_`` once :meth:`tune` has run, else the user's ``lam``."""
        return self.lam if self.lam_ is None else self.lam_

    def _run_P0(self) -> ArrayLike:
        """The tuned ``diag(P0_)`` once :meth:`tune` has run, else the user's ``P0``."""
        return self.P0 if self.P0_ is None else self.P0_

    def _settings(self) -> PSOSettings:
        owner = type(self).__name__
        s = PSO_PRESETS[check_choice(self.preset, "preset", sorted(PSO_PRESETS), owner)]
        over = {
            k: getattr(self, k)
            for k in (
                "n_particles", "iters", "n_runs", "c1", "c2", "w", "bounds", "bh_strategy",
                "space",
            )
            if getattr(self, k) is not None
        }  # fmt: skip
        if self.velocity_clamp is not None:
            over["velocity_clamp"] = tuple(float(v) for v in self.velocity_clamp)
        s = replace(s, **over)
        for name in ("n_particles", "iters", "n_runs"):
            check_int(getattr(s, name), name, owner)
        for name in ("c1", "c2", "w"):
            v = getattr(s, name)
            if not isinstance(v, (int, float, np.floating)) or not np.isfinite(v) or v < 0:
                raise ParameterError(
                    f"The '{name}' parameter of {owner} must be a non-negative float. "
                    f"Got {v!r} instead."
                )
        lo, hi = _interval(s.bounds, "bounds", owner)
        if lo <= 0:
            raise ParameterError(
                f"The 'bounds' parameter of {owner} must lie above 0 (P0 entries are "
                f"variances). Got {s.bounds!r} instead."
            )
        s = replace(s, bounds=(lo, hi))
        check_choice(s.bh_strategy, "bh_strategy", _BH_STRATEGIES, owner)
        check_choice(s.space, "space", ("linear", "log"), owner)
        check_bool(self.tune_lam, "tune_lam", owner)
        if self.holdout is not None:
            check_in_interval(self.holdout, "holdout", 0.0, 1.0, owner, closed="neither")
        llo, lhi = _interval(self.lam_bounds, "lam_bounds", owner)
        check_in_interval(llo, "lam_bounds", 0.0, 1.0, owner, closed="right")
        check_in_interval(lhi, "lam_bounds", 0.0, 1.0, owner, closed="right")
        _legacy_seeds(self.seed if not isinstance(self.seed, np.random.Generator) else None, 1)
        return s

    def tune(
        self,
        zs: ArrayLike,
        Hs: ArrayLike,
        *,
        validation: tuple[ArrayLike, ArrayLike] | None = None,
        progress: ProgressCallback | None = None,
    ) -> PSOResult:
        """Search ``diag(P0)`` (and λ) on ``zs``, ``Hs``; keep them as ``P0_``, ``lam_``.

        The user's ``P0`` and ``lam`` are never changed: the tuned values are ``P0_`` (the
        diagonal, shape ``(M,)``) and ``lam_``, and from now on the filter starts from
        ``diag(P0_)`` and forgets with ``lam_`` (the filter is reset). A later
        :meth:`set_params` discards the tuning.

        Parameters
        ----------
        zs, Hs : array_like
            Training data in the shapes of :meth:`batch_filter`.
        validation : (zs, Hs), optional
            Data the swarm never sees (another record of the same system, or a fresh noise
            draw): the tuned setting and the untuned one (the user's ``P0``, ``lam``) are each
            run from a fresh start on it and scored as the swarm scores (the same ``holdout``
            fraction); the costs are the result's ``validation_cost`` and
            ``baseline_validation_cost``. This is the honest comparison: the cost the swarm
            minimised is biased low, as it was fitted to that noise realisation.
        progress : callable, optional
            ``progress(done, total, best_cost)`` after every swarm evaluation (``total`` is
            ``n_runs * iters``); e.g. to drive a progress bar. Library code never prints.

        Returns
        -------
        PSOResult
            Also kept as ``self.tuning_``.

        Raises
        ------
        ParameterError
            If ``validation`` is not a pair ``(zs, Hs)`` or a cost is undefined (constant
            output); ShapeError and NonFiniteError as :meth:`batch_filter`.
        """
        s = self.settings
        owner = type(self).__name__
        cost = self._cost(zs, Hs, owner)
        val_cost = None
        if validation is not None:
            if not isinstance(validation, (tuple, list)) or len(validation) != 2:
                raise ParameterError(
                    f"The 'validation' argument of {owner}.tune must be a pair (zs, Hs). "
                    f"Got {type(validation).__name__} instead."
                )
            val_cost = self._cost(
                validation[0], validation[1], owner, ("validation[0]", "validation[1]")
            )
        M = cost.layout.M
        lb, ub = self._search_bounds(M)
        total = s.n_runs * s.iters
        done = 0
        best_so_far = np.inf

        # Particles held on the bounds by the boundary handling come back to the same positions
        # (the paper preset's diverging swarm: 3 of 4 evaluations); each filter runs
        # independently, so a position's cost is computed once per tune and reused bit for bit.
        known: dict[bytes, float] = {}

        def objective(pos: NDArray[np.float64]) -> NDArray[np.float64]:
            nonlocal done, best_so_far
            keys = [row.tobytes() for row in pos]
            first: dict[bytes, int] = {}
            for i, k in enumerate(keys):
                if k not in known:
                    first.setdefault(k, i)
            new = list(first.values())
            if new:
                known.update(zip(first, cost(*self._decode(pos[new])).tolist(), strict=True))
            J = np.array([known[k] for k in keys])
            done += 1
            best_so_far = min(best_so_far, float(np.min(J)))
            if progress is not None:
                progress(done, total, best_so_far)
            return J

        runs = run_swarms(objective, s, self.seed, lb, ub)
        result = self._result(cost, runs, cost.n_evaluations, val_cost)
        self.P0_ = result.P0_diag.copy()
        self.lam_ = result.lam
        self.tuning_ = result
        self._configure()
        self.reset()
        return result

    def _cost(
        self, zs: ArrayLike, Hs: ArrayLike, owner: str, names: tuple[str, str] = ("zs", "Hs")
    ) -> PredictionCost:
        """The swarm's cost on ``zs``, ``Hs``: J of every prediction, or of the ``holdout`` tail.

        ``names`` are the arguments' names in error messages.
        """
        lay = self._layout
        Zs = lay.zs_internal(zs, names[0])
        n = Zs.shape[0]
        lay.hs_internal(Hs, n, names[1])
        k0 = 0 if self.holdout is None else round(n * (1.0 - self.holdout))
        if self.holdout is not None and (k0 < 1 or n - k0 < 2):
            raise ParameterError(
                f"The 'holdout' parameter of {type(self).__name__} ({self.holdout}) leaves "
                f"{k0} of {n} samples before the scored tail and {n - k0} in it; both need "
                "some (at least 1 and 2)."
            )
        return PredictionCost(
            lay.z_public(Zs), Hs, self.dim_x, self.dim_z, self.shared_regressor, self.x0,
            self.max_trace, owner, score_from=k0,
        )  # fmt: skip

    def _decode(self, pos: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Swarm positions ``(B, dims)`` -> ``(diag(P0) (B, M), λ (B,))``."""
        M = self._layout.M
        p = np.ascontiguousarray(pos[:, :M])
        if self.settings.space == "log":
            p = 10.0**p
        lams = pos[:, M].copy() if self.tune_lam else np.full(pos.shape[0], float(self.lam))
        return p, lams

    def _search_bounds(self, M: int) -> tuple[list[float], list[float]]:
        """Lower and upper bounds of the swarm: ``M`` entries of P0 (their log10 in the log
        space), then λ if tuned."""
        s = self.settings
        lo, hi = s.bounds
        if s.space == "log":
            lo, hi = float(np.log10(lo)), float(np.log10(hi))
        lb, ub = [lo] * M, [hi] * M
        if self.tune_lam:
            lb.append(float(self.lam_bounds[0]))
            ub.append(float(self.lam_bounds[1]))
        return lb, ub

    def _result(
        self,
        cost: PredictionCost,
        runs: SwarmRuns,
        searched: int,
        validation: PredictionCost | None = None,
    ) -> PSOResult:
        """The :class:`PSOResult` of the best of ``runs``, its R² scored on ``cost``'s data.

        ``searched`` filters were run by the swarms; scoring the R² runs one more (and the
        validation two more).
        """
        best = int(np.argmin(runs.costs))
        pos = runs.positions[best]
        p0, lams = self._decode(pos[None])
        lam = float(lams[0])
        val = base = None
        if validation is not None:
            user_p0 = np.diag(covariance_from(self.P0, self._layout.M, type(self).__name__))
            both = validation(np.vstack([p0, user_p0[None]]), [lam, float(self.lam)])
            val, base = float(both[0]), float(both[1])
        return PSOResult(
            best_cost=float(runs.costs[best]),
            best_pos=pos.copy(),
            P0_diag=p0[0].copy(),
            lam=lam,
            r2=cost.r2(p0, [lam])[0],
            cost_history=runs.histories[best].copy(),
            run_costs=runs.costs,
            run_histories=runs.histories,
            run_positions=runs.positions,
            best_run=best,
            run_seeds=runs.seeds,
            settings=self.settings,
            n_evaluations=searched + 1 + (2 if validation is not None else 0),
            validation_cost=val,
            baseline_validation_cost=base,
        )
