"""The loop every recursive polynomial model runs, behind the estimators' protocol.

A :class:`RecursivePolynomialModel` owns a linear-in-parameters estimator of
:mod:`rplik.filters`, built by :func:`rplik.filters.make_estimator` from its ``method``, and a
law of :mod:`rplik.polynomial.laws`. Per sample ``(y(t), u(t))``:

1. the law forms the prediction ``ŷ(t)`` and the regressor ``ψ(t)`` from its registers;
2. the estimator takes ``update(z, ψ)`` with ``z = y`` (AR, ARX, ARMA, ARMAX) or the
   pseudo-measurement ``z = y - ŷ + ψᵀθ`` (OE, BJ), so its innovation is the prediction error;
3. OE and BJ: if the new ``C`` or ``F`` is unstable, ``θ`` is projected into the stability
   region (:func:`~rplik.polynomial.stability.project_stable`) and a
   :class:`~rplik.exceptions.StabilityWarning` names the sample (once per run; every projection
   is counted in ``n_projections_``);
4. the law pushes the sample's signals into its registers with the new estimate.

So the methods are the estimators' own, not copies: ``"rls"`` (forgetting factor ``lam``,
anti-windup ``max_trace``; MATLAB's ``'ForgettingFactor'``), ``"rls-sqrt"`` (the same, as a
square-root filter with an exact diffuse start ``P0="diffuse"``), ``"rls-df"`` (directional
forgetting), ``"kf"`` (random-walk Kalman filter, ``options={"Q": ..., "R": ...}``; MATLAB's
``'KalmanFilter'``), ``"nlms"`` (normalised gradient, ``options={"mu": ..., "bias": ...}``;
``'NormalizedGradient'``), ``"gradient"`` (``'Gradient'``) and ``"window"`` (exact finite
history, ``options={"window": L}``; MATLAB's ``History='Finite'``).

With a forgetting method, ``lam_profile=(λ_start, ρ)`` runs Ljung's forgetting profile
``λ(t+1) = ρ λ(t) + (1 - ρ) lam`` from ``λ(0) = λ_start``: the first samples, predicted with
poor estimates (and, in OE and BJ, filtered with poor ``C`` and ``F``), are forgotten as the
estimate settles, instead of staying in ``P`` for good. ``(0.95, 0.99)`` (Ljung &
Söderström, 1983) is the usual choice for a cold start of OE and BJ; with ``lam = 1`` and
``λ(0) = 0.95`` the profile is within 10⁻⁶ of 1 after about 1,000 samples.
"""

from __future__ import annotations

import copy
import math
import warnings
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import check_choice, check_positive
from rplik.exceptions import NonFiniteError, ParameterError, StabilityWarning
from rplik.filters import FilterResult, make_estimator
from rplik.filters._params import HyperParameter, HyperParameters, check_bool
from rplik.polynomial._kernels import schur_cohn
from rplik.polynomial.checks import check_record
from rplik.polynomial.laws import LAWS, LeastSquaresLaw
from rplik.polynomial.model import PolynomialModel, polynomials_of
from rplik.polynomial.orders import FAMILIES, PolynomialOrders
from rplik.polynomial.registers import Registers
from rplik.polynomial.regressors import lagged_regressor
from rplik.polynomial.stability import project_stable

__all__ = ["RECURSIVE_METHODS", "RecursivePolynomialModel"]

#: The estimation methods a recursive polynomial model accepts (``make_estimator``'s names).
RECURSIVE_METHODS: tuple[str, ...] = (
    "rls",
    "rls-sqrt",
    "rls-df",
    "kf",
    "nlms",
    "gradient",
    "window",
)

_FORGETTING = ("rls", "rls-sqrt", "rls-df")
_NO_COVARIANCE = ("nlms", "gradient")


class RecursivePolynomialModel(HyperParameters):
    """Base of the recursive AR, ARX, ARMA, ARMAX, OE and BJ models (see the module).

    Subclasses set :attr:`family` and declare their orders as hyper-parameters.
    """

    family: ClassVar[str] = ""

    method = HyperParameter("Estimation method (one of RECURSIVE_METHODS).")
    lam = HyperParameter("Forgetting factor in (0, 1] (methods rls, rls-sqrt, rls-df).")
    P0 = HyperParameter("Initial covariance of θ, (units of θ)², or 'diffuse' (rls-sqrt).")
    x0 = HyperParameter("Initial parameters θ (None: zeros).")
    max_trace = HyperParameter("Anti-windup bound on trace(P) (rls, rls-sqrt; None: off).")
    options = HyperParameter("Settings of the kf, nlms, gradient and window methods.")
    lam_profile = HyperParameter("(λ_start, ρ) of a forgetting profile rising to lam, or None.")
    dt = HyperParameter("Sample time, s (True: not known).")

    #: Hyper-parameters whose change keeps the estimate (they retune the running estimator).
    _RETUNE = frozenset({"lam", "max_trace", "options", "dt", "lam_profile"})

    def __init__(self, **params: Any) -> None:
        self._adapt = True
        self._init_params(**params)

    # -- hyper-parameters -----------------------------------------------------------------------
    def _apply_params(self, changed: frozenset[str]) -> None:
        owner = type(self).__name__
        p = self._hyper
        orders = PolynomialOrders(self.family, **{n: p[n] for n in FAMILIES[self.family]})
        method = check_choice(p["method"], "method", RECURSIVE_METHODS, owner)
        dt = True if p["dt"] is True else check_positive(p["dt"], "dt", owner)
        options = p["options"]
        if options is not None and not isinstance(options, dict):
            raise ParameterError(
                f"The 'options' parameter of {owner} must be a dict or None. Got {options!r} instead."
            )
        profile = _profile(p["lam_profile"], method, owner)
        try:
            fresh = make_estimator(
                method,
                orders.n_params,
                lam=p["lam"],
                P0=p["P0"],
                x0=p["x0"],
                max_trace=p["max_trace"],
                options=options,
            )
        except (ParameterError, TypeError) as exc:
            raise ParameterError(f"{owner}: {exc}") from None
        # everything is valid: only now is the object changed
        self._dt = dt
        self._profile = profile
        if hasattr(self, "_est") and changed <= self._RETUNE:
            retune: dict[str, Any] = dict(options or {})
            if method in _FORGETTING:
                retune["lam"] = p["lam"]
            if method in ("rls", "rls-sqrt"):
                retune["max_trace"] = p["max_trace"]
            if self._lam_t is not None:
                retune["lam"] = self._lam_t  # the profile goes on, towards the new lam
            if "lam_profile" in changed:
                self._lam_t = None if profile is None else profile[0]
            self._est.set_params(**retune)
            return
        self._orders = orders
        self._law = LAWS[self.family](orders)
        self._est = fresh
        self._est.enable_adaptation = self._adapt
        self._reg = Registers(self._law.lengths)
        self._work = np.empty(max(1, orders.n_params))
        self._r_scale = float(fresh.R) if method == "kf" else 1.0
        self.reset()

    def _restore_params(self, changed: frozenset[str]) -> None:
        """A refused change raised before anything was touched: nothing to restore."""

    def __repr__(self) -> str:
        parts = []
        for name in self._param_names():
            value = self._hyper[name]
            shown = value if value is None or np.ndim(value) == 0 else f"<array {np.shape(value)}>"
            parts.append(f"{name}={shown!r}" if isinstance(shown, str) else f"{name}={shown}")
        return f"{type(self).__name__}({', '.join(parts)})"

    # -- state ----------------------------------------------------------------------------------
    def reset(self) -> None:
        """Return to ``x0``, ``P0`` and signals at rest; forget the counts."""
        self._est.reset()
        self._reg.clear()
        d = self._orders.n_params
        self.y = 0.0
        self.z = math.nan
        self.H = np.zeros(d)
        self.y_hat = math.nan
        self.n_seen_ = 0
        self.n_projections_ = 0
        self.first_projection_: int | None = None
        self._sum_e2 = 0.0
        self._n_e2 = 0
        self._run_first = None
        self._lam_t = None if self._profile is None else self._profile[0]

    @property
    def orders(self) -> PolynomialOrders:
        """The model's orders (from its hyper-parameters)."""
        return self._orders

    @property
    def estimator(self) -> Any:
        """The :mod:`rplik.filters` estimator that updates ``θ`` (read it, do not drive it)."""
        return self._est

    @property
    def parameter_names(self) -> list[str]:
        """Names of the entries of ``x`` (``a1``, ``b1``, ...)."""
        return self._orders.parameter_names()

    @property
    def registers(self) -> NDArray[np.float64]:
        """The model's memory of past signals, one vector (a copy)."""
        return self._reg.vector.copy()

    @property
    def x(self) -> NDArray[np.float64]:
        """Current parameters ``θ = [a, b, c, d, f]``, shape ``(n_params,)``."""
        return self._est.x

    @property
    def P(self) -> NDArray[np.float64] | None:
        """The estimator's covariance (unit-noise scale; None for the gradient methods)."""
        return self._est.P

    @property
    def x_prior(self) -> NDArray[np.float64]:
        """``θ`` before the last sample."""
        return self._est.x_prior

    @property
    def x_post(self) -> NDArray[np.float64]:
        """``θ`` after the last sample."""
        return self._est.x_post

    @property
    def P_prior(self) -> NDArray[np.float64] | None:
        """``P`` before the last sample's measurement."""
        return self._est.P_prior

    @property
    def P_post(self) -> NDArray[np.float64] | None:
        """``P`` after the last sample."""
        return self._est.P_post

    @property
    def K(self) -> NDArray[np.float64]:
        """Gain of the last update ``(n_params, 1)``."""
        return self._est.K

    @property
    def S(self) -> NDArray[np.float64]:
        """Normalised variance of the last prediction error ``(1, 1)`` (the estimator's ``S``)."""
        return self._est.S

    @property
    def log_likelihood(self) -> float:
        """Log-likelihood of the last prediction error under the estimator's noise model."""
        return float(self._est.log_likelihood)

    @property
    def enable_adaptation(self) -> bool:
        """Whether ``update`` changes ``θ`` (MATLAB's ``EnableAdaptation``).

        False freezes ``θ`` and ``P``; the model still predicts and its registers still follow
        the signals, so adaptation resumes from the present.
        """
        return self._adapt

    @enable_adaptation.setter
    def enable_adaptation(self, value: bool) -> None:
        self._adapt = check_bool(value, "enable_adaptation", type(self).__name__)
        self._est.enable_adaptation = self._adapt

    # -- what it has learnt ---------------------------------------------------------------------
    @property
    def noise_variance_(self) -> float:
        """Estimate of the variance of ``e``: ``Σ ε²/s / (n - d)``, output units².

        ``ε`` are the one-step prediction errors and ``s`` their normalised variance (the
        estimator's ``S``, ``1 + ψᵀPψ`` at ``lam = 1``, over ``R`` for ``"kf"``; 1 for the
        gradient methods): the recursive residuals, independent with variance ``σ²`` for ARX
        at ``lam = 1``. With a prior ``P0`` the first ``d`` of them are close to 0 (their
        ``s`` is large), hence ``n - d``; with ``P0="diffuse"`` the samples before the
        regressors reach full rank have no ``s`` and are not counted, and every counted one
        is a full residual (``n`` is then the count). NaN while ``n <= 0``.
        """
        diffuse = isinstance(self._hyper["P0"], str)
        dof = self._n_e2 - (0 if diffuse else self._orders.n_params)
        return self._sum_e2 / dof if dof > 0 else math.nan

    @property
    def covariance_(self) -> NDArray[np.float64] | None:
        """``noise_variance_ × P`` (over ``R`` for ``"kf"``): the covariance of ``θ``.

        Exact in the limit for ``lam = 1`` (growing memory) least squares and RPEM; an
        approximation with forgetting, and for extended least squares (ARMAX), whose ``P``
        comes from the pseudo-linear regressor. None for the gradient methods.
        """
        if self._hyper["method"] in _NO_COVARIANCE or self._est.P is None:
            return None
        return self.noise_variance_ * np.asarray(self._est.P) / self._r_scale

    @property
    def std_(self) -> NDArray[np.float64] | None:
        """Standard deviations of ``θ`` from :attr:`covariance_` (None without one)."""
        cov = self.covariance_
        return None if cov is None else np.sqrt(np.clip(np.diag(cov), 0.0, None))

    def polynomials(self) -> dict[str, NDArray[np.float64]]:
        """The current ``A, B, C, D, F`` (see :func:`rplik.polynomial.polynomials_of`).

        Returns
        -------
        dict
        """
        return polynomials_of(self._orders, self.x)

    def to_model(self) -> PolynomialModel:
        """The current estimate as a :class:`~rplik.polynomial.PolynomialModel`.

        Returns
        -------
        PolynomialModel
            ``noise_variance`` and ``covariance`` as :attr:`noise_variance_` and
            :attr:`covariance_` (NaN-free: a NaN covariance of a diffuse start is left out).
        """
        cov = self.covariance_
        if cov is not None and not np.all(np.isfinite(cov)):
            cov = None
        return PolynomialModel(
            self._orders,
            np.array(self.x, dtype=float),
            dt=self._dt,
            noise_variance=self.noise_variance_,
            covariance=cov,
            method=f"recursive ({self._hyper['method']})",
            n_samples=self.n_seen_,
            meta={"estimator": repr(self._est)},
        )

    def to_tf(self) -> Any:
        """The current ``B / (A F)`` as a discrete :class:`control.TransferFunction` (sample time ``dt``).

        Returns
        -------
        control.TransferFunction
        """
        return self.to_model().to_tf()

    # -- the protocol ---------------------------------------------------------------------------
    def predict(self) -> None:
        """Show the prior of the next step in ``x_prior``, ``P_prior`` (the estimator's ``predict``).

        ``update`` performs the whole step, so ``predict(); update(y, u)`` and ``update(y, u)``
        are the same step.
        """
        self._est.predict()

    def _input(self, u: Any) -> float:
        if self._law.orders.has_input:
            if u is None:
                raise ParameterError(
                    f"{type(self).__name__}.update needs the input 'u' of this sample."
                )
            value = _scalar(u, "u", type(self).__name__)
            return value
        if u is not None:
            raise ParameterError(
                f"{type(self).__name__} is a time-series model: it has no input 'u'."
            )
        return 0.0

    def state(self) -> NDArray[np.float64]:
        """``θ`` followed by the registers: everything a prediction needs, one vector (a copy).

        Returns
        -------
        numpy.ndarray, shape (n_params + registers,)
        """
        return np.concatenate([np.asarray(self.x, dtype=float), self._reg.vector])

    def prediction_from(self, state: ArrayLike, u: float | None = None) -> float:
        """The prediction ``ŷ(t)`` a model in ``state`` (see :meth:`state`) makes for input ``u``.

        A pure function of its arguments: the model itself is not read beyond its orders.

        Parameters
        ----------
        state : array_like
            ``θ`` then the registers.
        u : float, optional
            The sample's input (None for AR and ARMA).

        Returns
        -------
        float
            Output units.
        """
        vec = np.asarray(state, dtype=float)
        d = self._orders.n_params
        reg = Registers(self._law.lengths, vec[d:].copy())
        return self._law.regress(reg, vec[:d], self._input(u))[0]

    def predict_output(self, u: float | None = None) -> float:
        """The one-step prediction ``ŷ(t)`` of the next sample, given its input; changes nothing.

        Parameters
        ----------
        u : float, optional
            The next sample's input (None for AR and ARMA).

        Returns
        -------
        float
            Output units.
        """
        return self._law.regress(self._reg, self.x, self._input(u))[0]

    def update(self, y: float | None, u: float | None = None) -> float:
        """Take one sample; return the prediction ``ŷ(t)`` made before it.

        Parameters
        ----------
        y : float or None
            Measured output at ``t``, output units; None for a missing measurement (``θ`` is
            kept, the estimator's time update runs, and the prediction stands in for ``y`` in
            the registers).
        u : float, optional
            Input at ``t`` (required when the model has one; ``nk = 0`` uses it at once).

        Returns
        -------
        float
            The one-step-ahead prediction ``ŷ(t | t-1)``, output units.

        Raises
        ------
        ParameterError, NonFiniteError
            If ``y`` or ``u`` is not a finite real number, or ``u`` is missing or superfluous;
            the state is left unchanged.
        """
        owner = type(self).__name__
        uv = self._input(u)
        yv = None if y is None else _scalar(y, "y", owner)
        return self._step(yv, uv)

    def step(self, y: float, u: float | None = None) -> tuple[NDArray[np.float64], float]:
        """MATLAB's ``[θ, EstimatedOutput] = step(obj, y, u)``: one update, two values.

        Parameters
        ----------
        y, u
            As in :meth:`update`.

        Returns
        -------
        x : numpy.ndarray
            A copy of ``θ`` after the sample.
        y_hat : float
            The prediction made before it.
        """
        y_hat = self.update(y, u)
        return np.array(self.x, copy=True), y_hat

    def _follow_profile(self) -> None:
        """Set this sample's forgetting factor of the profile; end the profile once it arrives."""
        lam_t = self._lam_t
        target = float(self._hyper["lam"])
        self._est.set_params(lam=lam_t)
        rate = self._profile[1]  # type: ignore[index]
        nxt = rate * lam_t + (1.0 - rate) * target  # type: ignore[operator]
        self._lam_t = nxt if abs(target - nxt) > 1e-6 else None
        if self._lam_t is None and self._adapt:
            self._est.set_params(lam=target)

    def _step(self, y: float | None, u: float) -> float:
        """One sample (unchecked): the loop of the module's docstring."""
        law, est, reg = self._law, self._est, self._reg
        if self._lam_t is not None and self._adapt:
            self._follow_profile()
        theta = est.x
        y_hat, psi, aux = law.regress(reg, theta, u)
        if y is None:
            est.update(None, psi)
            law.advance(reg, est.x, y_hat, u, psi, aux)
            self.y, self.z, self.H, self.y_hat = 0.0, math.nan, psi, y_hat
            return y_hat
        e = y - y_hat
        z = e + float(psi @ theta) if law.pseudo_measurement else y
        est.update(z, psi)
        theta_new = est.x
        if law.denominators and self._adapt:
            theta_new = self._keep_stable(theta_new)
        law.advance(reg, theta_new, y, u, psi, aux)
        self.y, self.z, self.H, self.y_hat = e, y, psi, y_hat
        self.n_seen_ += 1
        self._count(e, float(est.S[0, 0]))
        return y_hat

    def _count(self, e: float, s: float) -> None:
        if self._hyper["method"] in _NO_COVARIANCE:
            s = 1.0
        elif self._hyper["method"] == "kf":
            s = s / self._r_scale
        if math.isfinite(s) and s > 0.0:
            self._sum_e2 += e * e / s
            self._n_e2 += 1

    def _keep_stable(self, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """``θ`` with an unstable ``C`` or ``F`` projected (and the estimator told), counted."""
        sl = self._orders.slices()
        out = None
        bad = []
        for letter in self._law.denominators:
            part = sl[letter.lower()]
            n = part.stop - part.start
            if n == 0 or schur_cohn(theta, part.start, n, self._work):
                continue
            if out is None:
                out = np.array(theta, dtype=float, copy=True)
            out[part] = project_stable(np.concatenate([[1.0], theta[part]]))[1:]
            bad.append(f"{letter}(q)")
        if out is None:
            return theta
        self._est.x = out
        self.n_projections_ += 1
        if self._run_first is None:
            self._run_first = (self.n_seen_, bad)
        if self.first_projection_ is None:
            self.first_projection_ = self.n_seen_
            if not self._quiet:
                warnings.warn(_projection_message(self, bad, self.n_seen_), StabilityWarning, 4)
        return self._est.x

    _quiet = False

    def batch_filter(
        self, ys: ArrayLike, us: ArrayLike | None = None, *, store_covariance: bool = False
    ) -> FilterResult:
        """Run the model over a record; the state advances to its end.

        Equivalent to ``update(ys[t], us[t])`` for every ``t``. AR and ARX models build the
        lagged regressor of the whole record at once and run the estimator's compiled
        ``batch_filter`` on it.

        Parameters
        ----------
        ys : array_like, shape (n,)
            Output samples.
        us : array_like, shape (n,), optional
            Input samples (required when the model has an input).
        store_covariance : bool, default False
            Keep ``P`` after every sample.

        Returns
        -------
        FilterResult
            ``x`` (n, n_params): ``θ`` after each sample; ``zs`` the outputs; ``y`` the
            one-step prediction errors; ``z_pred`` the predictions ``ŷ(t | t-1)``; ``meta``
            holds the parameter names and the model's repr.

        Raises
        ------
        ShapeError, NonFiniteError, ParameterError
            On a bad record (the model is left as it was).
        """
        owner = f"{type(self).__name__}.batch_filter"
        yy, uu = check_record(self._orders, ys, us, owner)
        n = yy.shape[0]
        if n == 0:
            raise ParameterError(f"The 'ys' argument of {owner} holds no samples.")
        u_run = uu if uu is not None else np.zeros(n)
        x_start = np.array(self.x, dtype=float, copy=True)
        if type(self._law) is LeastSquaresLaw and self._lam_t is None:
            res = self._batch_lagged(yy, uu, store_covariance)
        else:
            res = self._batch_loop(yy, u_run, store_covariance)
        if res[5]:
            k, bad = self._run_first  # type: ignore[misc]
            warnings.warn(
                _projection_message(self, bad, k) + f" This run projected {res[5]} times.",
                StabilityWarning,
                2,
            )
        meta = {"model": repr(self), "parameter_names": self.parameter_names}
        return FilterResult(
            x=res[0], x_start=x_start, P=res[1], K=res[2], y=res[3], S=res[4],
            zs=yy.reshape(n, 1), meta=meta,
        )  # fmt: skip

    _run_first: tuple[int, list[str]] | None = None
    _lam_t: float | None = None

    def _batch_lagged(
        self, y: NDArray[np.float64], u: NDArray[np.float64] | None, store_covariance: bool
    ) -> tuple[Any, ...]:
        """AR/ARX: the whole lagged regressor, one compiled run of the estimator."""
        reg = self._reg
        Phi = lagged_regressor(
            self._orders, y, u, y_past=reg["y"], u_past=reg["u"] if self._orders.nb else None
        )
        res = self._est.batch_filter(y, Phi, store_covariance=store_covariance)
        n = y.shape[0]
        keep = self._orders.max_lag + 1
        for t in range(max(0, n - keep), n):
            reg.push("y", float(y[t]))
            reg.push("u", float(u[t]) if u is not None else 0.0)
        e = res.y[:, 0]
        for t in range(n):
            self._count(float(e[t]), float(res.S[t, 0, 0]))
        self.n_seen_ += n
        self.y, self.z, self.H = float(e[-1]), float(y[-1]), Phi[-1].copy()
        self.y_hat = float(y[-1] - e[-1])
        return res.x, res.P, res.K, res.y, res.S, 0

    def _batch_loop(
        self, y: NDArray[np.float64], u: NDArray[np.float64], store_covariance: bool
    ) -> tuple[Any, ...]:
        """The other families: the per-sample loop (the same ``_step`` as ``update``)."""
        n, d = y.shape[0], self._orders.n_params
        xs = np.empty((n, d))
        Ks = np.empty((n, d, 1))
        Ys = np.empty((n, 1))
        Ss = np.empty((n, 1, 1))
        Ps = np.empty((n, d, d)) if store_covariance and self._est.P is not None else None
        before = copy.deepcopy(self.__dict__)
        before_projections = self.n_projections_
        self._run_first = None
        self._quiet = True
        try:
            for t in range(n):
                self._step(float(y[t]), float(u[t]))
                xs[t] = self._est.x
                Ks[t] = self._est.K
                Ys[t, 0] = self.y
                Ss[t] = self._est.S
                if Ps is not None:
                    Ps[t] = self._est.P
        except Exception:
            self.__dict__.update(before)  # the model is left as it was
            raise
        finally:
            self._quiet = False
        return xs, Ps, Ks, Ys, Ss, self.n_projections_ - before_projections


def _profile(value: Any, method: str, owner: str) -> tuple[float, float] | None:
    """``lam_profile`` checked: None, or ``(λ_start in (0, 1], ρ in [0, 1))`` with a forgetting method."""
    if value is None:
        return None
    text = (
        f"The 'lam_profile' parameter of {owner} must be None or a pair (lam_start, rate) with "
        f"lam_start in (0, 1] and rate in [0, 1). Got {value!r} instead."
    )
    try:
        start, rate = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ParameterError(text) from None
    if not (0.0 < start <= 1.0 and 0.0 <= rate < 1.0):
        raise ParameterError(text)
    if method not in _FORGETTING:
        raise ParameterError(
            f"The 'lam_profile' parameter of {owner} needs a forgetting method "
            f"({', '.join(_FORGETTING)}); method={method!r} has no forgetting factor."
        )
    return start, rate


def _projection_message(model: RecursivePolynomialModel, bad: list[str], k: int) -> str:
    return (
        f"{type(model).__name__} ({model.orders.describe()}): the estimated {' and '.join(bad)} "
        f"became unstable at sample {k}; θ was projected into the stability region (unstable "
        "roots reflected), so the predictor's filters stay stable. Every projection is counted "
        "in n_projections_; many of them mean the orders or the method do not suit the data."
    )


def _scalar(value: Any, name: str, owner: str) -> float:
    """A finite real number (a 0-d or one-element array is accepted)."""
    if isinstance(value, float):
        v = value
    elif isinstance(value, (int, np.integer, np.floating)) and not isinstance(value, bool):
        v = float(value)
    else:
        arr = np.asarray(value) if not isinstance(value, (str, bytes)) else np.asarray([])
        if arr.dtype.kind not in "iuf" or arr.size != 1:
            raise ParameterError(
                f"The '{name}' argument of {owner}.update must be one real number. Got "
                f"{value!r} instead."
            )
        v = float(arr.reshape(-1)[0])
    if not math.isfinite(v):
        raise NonFiniteError(
            f"The '{name}' argument of {owner}.update must be finite; the state was left unchanged."
        )
    return v
