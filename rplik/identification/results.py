"""Results of a dynamic identification: estimates, statistics, errors, and their export."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._atomic import atomic_write, check_output_dir
from rplik.exceptions import OutputError
from rplik.identification._chunked import chunks

if TYPE_CHECKING:
    from rplik.identification._linear import LinearFit
from rplik.identification._linear import friction_mask

__all__ = ["IdentificationResult", "IdentifiedModel", "ValidationResult"]


class IdentifiedModel(Protocol):
    """What :class:`IdentificationResult` needs of an identified model."""

    names: tuple[str, ...]
    joint_labels: tuple[str, ...]

    def regressor(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Stacked regressor ``(n, r, p)``."""
        ...

    def predict(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Predicted efforts ``(n, r)``."""
        ...


@dataclass(frozen=True)
class ValidationResult:
    """How well an identified model predicts the efforts of a log.

    Attributes
    ----------
    rel_error : numpy.ndarray
        ``||tau_j - tau_hat_j|| / ||tau_j||`` per joint ``(r,)`` over the used samples
        (dimensionless).
    rmse : numpy.ndarray
        Root-mean-square error per joint ``(r,)``, N·m or N.
    n_used, n_excluded : numpy.ndarray
        Samples per joint used, and left out because ``|qd_j|`` was below the velocity threshold.
    tau, tau_pred : numpy.ndarray
        Measured and predicted efforts ``(n, r)`` (all samples).
    used : numpy.ndarray of bool
        Mask ``(n, r)`` of the used samples.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.identification import identify_axis
    >>> t = np.arange(0, 10, 0.01)  # s
    >>> q, qd, qdd = np.sin(t), np.cos(t), -np.sin(t)  # rad, rad/s, rad/s²
    >>> tau = 3.0 * qdd + 2.0 * qd + 0.5 * np.sign(qd) + 0.1  # N m
    >>> res = identify_axis(q, qd, qdd, tau, kind="revolute")
    >>> val = res.validate(q, qd, qdd, tau)  # here on the identification log itself
    >>> val.rel_error.shape, bool(val.rel_error[0] < 1e-9), int(val.n_used[0] + val.n_excluded[0])
    ((1,), True, 1000)
    """

    rel_error: NDArray[np.float64]
    rmse: NDArray[np.float64]
    n_used: NDArray[np.int64]
    n_excluded: NDArray[np.int64]
    tau: NDArray[np.float64]
    tau_pred: NDArray[np.float64]
    used: NDArray[np.bool_]

    def to_dict(self) -> dict[str, Any]:
        """JSON-able summary (no time series)."""
        return {
            "rel_error": self.rel_error.tolist(),
            "rmse": self.rmse.tolist(),
            "n_used": self.n_used.tolist(),
            "n_excluded": self.n_excluded.tolist(),
        }


def evaluate(
    model: IdentifiedModel,
    q: NDArray[np.float64],
    qd: NDArray[np.float64],
    qdd: NDArray[np.float64],
    tau: NDArray[np.float64],
    threshold: NDArray[np.float64],
) -> ValidationResult:
    """Prediction errors of ``model`` on one log (arrays ``(n, r)``).

    The predictions are computed chunk by chunk into one ``(n, r)`` array (the regressor of a
    chunk is the only temporary), the error sums accumulated per chunk.
    """
    n, r = tau.shape
    pred = np.empty((n, r))
    used = friction_mask(qd, threshold)
    num, den = np.zeros(r), np.zeros(r)
    for lo, hi in chunks(n):
        pred[lo:hi] = model.predict(q[lo:hi], qd[lo:hi], qdd[lo:hi]).reshape(hi - lo, r)
        u, t = used[lo:hi], tau[lo:hi]
        num += np.sum(np.where(u, t - pred[lo:hi], 0.0) ** 2, axis=0)
        den += np.sum(np.where(u, t, 0.0) ** 2, axis=0)
    n_used = used.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        rmse = np.sqrt(num / n_used)
        rel = np.where(den > 0, np.sqrt(num) / np.sqrt(den), np.nan)
    return ValidationResult(
        rel_error=rel,
        rmse=rmse,
        n_used=n_used.astype(np.int64),
        n_excluded=(n - n_used).astype(np.int64),
        tau=tau,
        tau_pred=pred,
        used=used,
    )


@dataclass(frozen=True)
class IdentificationResult:
    """Identified dynamic parameters with their statistics.

    Attributes
    ----------
    model : object
        The identified model (:class:`~rplik.identification.RPPModel` or
        :class:`~rplik.identification.AxisModel`); ``model.predict(q, qd, qdd)`` gives the
        computed efforts.
    method : str
        ``"ls"``, ``"rls"`` or ``"rlspso"``.
    names : tuple of str
        Parameter names.
    units : tuple of str
        Unit of each parameter.
    estimate, std : numpy.ndarray
        Estimates and standard deviations ``(p,)``.
    covariance : numpy.ndarray
        Parameter covariance ``(p, p)``.
    sigma2 : float
        Residual variance ``||r||² / (N_rows - p)`` of the (weighted) rows; with
        ``weighting="joint"`` in the effort unit² of the noisiest joint (the per-joint noise
        levels are in ``settings["noise_std"]``).
    condition_number, condition_number_scaled : float
        Condition number of the used stacked (weighted) regressor rows, raw and
        column-normalised.
    n_rows : int
        Regressor rows used.
    identification : ValidationResult
        Errors on the identification log itself.
    velocity_threshold : numpy.ndarray
        Per-joint velocity below which samples were excluded (rad/s or m/s).
    history : numpy.ndarray or None
        Estimates after every sample ``(n, p)`` (recursive methods).
    settings : dict
        Estimator and preprocessing settings, and where each signal came from.
    pso : object or None
        :class:`rplik.filters.PSOResult` for ``rlspso``.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.identification import identify_axis
    >>> t = np.arange(0, 10, 0.01)  # s
    >>> q, qd, qdd = np.sin(t), np.cos(t), -np.sin(t)  # rad, rad/s, rad/s²
    >>> tau = 3.0 * qdd + 2.0 * qd + 0.5 * np.sign(qd) + 0.1  # N m
    >>> res = identify_axis(q, qd, qdd, tau, kind="revolute")
    >>> res.names, res.units
    (('M', 'FV', 'FC', 'OFF'), ('kg m^2', 'N m s/rad', 'N m', 'N m'))
    >>> {k: round(v, 9) for k, v in res.params.items()}
    {'M': 3.0, 'FV': 2.0, 'FC': 0.5, 'OFF': 0.1}
    >>> list(res.to_frame().columns)
    ['unit', 'estimate', 'std', 'rel_std_percent']
    """

    model: Any
    method: str
    names: tuple[str, ...]
    units: tuple[str, ...]
    estimate: NDArray[np.float64]
    std: NDArray[np.float64]
    covariance: NDArray[np.float64]
    sigma2: float
    condition_number: float
    condition_number_scaled: float
    n_rows: int
    identification: ValidationResult
    velocity_threshold: NDArray[np.float64]
    history: NDArray[np.float64] | None = None
    settings: dict[str, Any] = field(default_factory=dict)
    pso: Any = None

    @classmethod
    def from_fit(
        cls,
        fit: LinearFit,
        *,
        model: Any,
        method: str,
        names: tuple[str, ...],
        units: tuple[str, ...],
        identification: ValidationResult,
        velocity_threshold: NDArray[np.float64],
        settings: dict[str, Any],
    ) -> IdentificationResult:
        """The result of a linear ``fit``: its estimate and statistics, with what wraps them."""
        return cls(
            model=model,
            method=method,
            names=names,
            units=units,
            estimate=fit.estimate,
            std=fit.std,
            covariance=fit.covariance,
            sigma2=fit.sigma2,
            condition_number=fit.condition_number,
            condition_number_scaled=fit.condition_number_scaled,
            n_rows=fit.n_rows,
            identification=identification,
            velocity_threshold=velocity_threshold,
            history=fit.history,
            settings=settings,
            pso=fit.pso,
        )

    @property
    def rel_std_percent(self) -> NDArray[np.float64]:
        """Relative standard deviation ``100 std / |estimate|`` (%)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return 100.0 * self.std / np.abs(self.estimate)

    @property
    def params(self) -> dict[str, float]:
        """Estimates by name."""
        return dict(zip(self.names, self.estimate.tolist(), strict=True))

    def validate(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, tau: ArrayLike
    ) -> ValidationResult:
        """Errors of the identified model on another log (same shapes as for identification).

        Samples below the same velocity threshold are left out and counted, as in the
        identification.
        """
        r = len(self.model.joint_labels)
        arrs = [np.asarray(a, dtype=float).reshape(-1, r) for a in (q, qd, qdd, tau)]
        return evaluate(self.model, *arrs, self.velocity_threshold)

    def to_frame(self) -> Any:
        """Parameter table as a pandas DataFrame (index ``name``)."""
        import pandas as pd

        frame = pd.DataFrame(
            {
                "unit": list(self.units),
                "estimate": self.estimate,
                "std": self.std,
                "rel_std_percent": self.rel_std_percent,
            },
            index=pd.Index(list(self.names), name="name"),
        )
        return frame

    def to_dict(self, validation: ValidationResult | None = None) -> dict[str, Any]:
        """JSON-able summary: parameters, statistics, errors (and a validation's errors)."""
        out: dict[str, Any] = {
            "model": type(self.model).__name__,
            "method": self.method,
            "joints": list(self.model.joint_labels),
            "parameters": {
                n: {"unit": u, "estimate": float(e), "std": float(s), "rel_std_percent": float(p)}
                for n, u, e, s, p in zip(
                    self.names,
                    self.units,
                    self.estimate,
                    self.std,
                    self.rel_std_percent,
                    strict=True,
                )
            },
            "sigma2": self.sigma2,
            "condition_number": self.condition_number,
            "condition_number_scaled": self.condition_number_scaled,
            "n_rows": self.n_rows,
            "velocity_threshold": self.velocity_threshold.tolist(),
            "identification": self.identification.to_dict(),
            "settings": self.settings,
        }
        if validation is not None:
            out["validation"] = validation.to_dict()
        return _jsonable(out)

    def write(
        self,
        out: str | Path,
        validation: ValidationResult | None = None,
        *,
        overwrite: bool = False,
    ) -> list[Path]:
        """Write ``parameters.csv`` and ``identification.json`` into folder ``out``.

        Both are written atomically (temporary file, fsync, rename).

        Parameters
        ----------
        out : str or Path
            Folder (created with its parents).
        validation : ValidationResult, optional
            Also recorded in the JSON file.
        overwrite : bool, default False
            Replace existing files; otherwise an existing one is refused before anything is
            written.

        Returns
        -------
        list of Path
            The files written.

        Raises
        ------
        OutputExistsError
            If a file exists and ``overwrite`` is False.
        OutputError
            If the folder cannot be created or written (full device, ...).
        """
        out = Path(out)
        csv, js = out / "parameters.csv", out / "identification.json"
        check_output_dir(out, (csv.name, js.name), overwrite=overwrite)
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OutputError(f"{out}: cannot create the folder: {exc.strerror}") from None
        atomic_write(csv, self.to_frame().to_csv(), overwrite=overwrite)
        text = json.dumps(self.to_dict(validation), indent=2, allow_nan=True) + "\n"
        atomic_write(js, text, overwrite=overwrite)
        return [csv, js]


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if np.isfinite(v) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    return obj
