"""The result of a calibration: the estimated errors, their uncertainty and how they were found.

:class:`CalibrationResult` is what :func:`rplik.calibration.calibrate` returns: the errors
relative to a :class:`~rplik.calibration.model.CalibrationModel`, their standard deviations and
covariance, the identifiability analysis, the robust weights and outliers, and the settings;
with a per-parameter table and a JSON-ready form.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rplik.calibration.identifiability import Identifiability
from rplik.calibration.measurements import Measurements
from rplik.calibration.model import CalibrationModel
from rplik.calibration.objective import pose_errors

__all__ = ["CalibrationResult"]


@dataclass(frozen=True, eq=False)
class CalibrationResult:
    """A calibration: the estimated errors, their standard deviations, and how.

    Attributes
    ----------
    model : CalibrationModel
        The model the errors are relative to (nominal joints, the registered frames).
    delta : numpy.ndarray, shape (p,)
        Estimated errors of every parameter (0 for those not estimated).
    std : numpy.ndarray, shape (p,)
        Their standard deviations (NaN for those not estimated).
    covariance : numpy.ndarray, shape (k, k)
        Covariance of the ``k`` estimated errors (in the order of ``identifiability.kept``).
    identifiability : Identifiability
        Which parameters were estimated and why the others were not.
    measurements : Measurements
        The data it was fitted to.
    pose_weights : numpy.ndarray, shape (n,)
        Robust weight of each pose (ones for ``loss="linear"``).
    outliers : tuple of int
        Rows (in ``measurements.source``) of the poses the robust loss flagged.
    variance_factor : float
        ``s²`` of the covariance.
    settings : dict
        Method, loss, sigmas, iterations, cost and the other settings.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.robots import SerialManipulator
    >>> from rplik.calibration import calibrate, simulate_measurements, CalibrationModel
    >>> ur10 = SerialManipulator.from_urdf("ur10")
    >>> model = CalibrationModel(ur10)
    >>> truth = np.zeros(len(model.names)); truth[model.index("elbow_joint.offset")] = 0.01
    >>> q = np.random.default_rng(1).uniform(-2, 2, (20, 6))
    >>> meas = simulate_measurements(model, truth, q, "pose")
    >>> res = calibrate(ur10, meas)
    >>> round(float(res.value("elbow_joint.offset")), 9)
    0.01
    """

    model: CalibrationModel
    delta: NDArray[np.float64]
    std: NDArray[np.float64]
    covariance: NDArray[np.float64]
    identifiability: Identifiability
    measurements: Measurements
    pose_weights: NDArray[np.float64]
    outliers: tuple[int, ...]
    variance_factor: float
    settings: dict[str, Any] = field(default_factory=dict)

    @property
    def names(self) -> tuple[str, ...]:
        """The model's parameter names."""
        return self.model.names

    @property
    def values(self) -> NDArray[np.float64]:
        """Calibrated values ``nominal + delta`` of every parameter."""
        return self.model.nominal + self.delta

    def value(self, name: str) -> float:
        """The estimated error of one parameter (its unit)."""
        return float(self.delta[self.model.index(name)])

    def errors(
        self, meas: Measurements | None = None
    ) -> tuple[NDArray[np.float64] | None, NDArray[np.float64] | None]:
        """Per-pose position (m) and orientation (rad) errors on ``meas`` (default: the fit's).

        See :func:`rplik.calibration.pose_errors`.
        """
        return pose_errors(self.model, self.measurements if meas is None else meas, self.delta)

    def table(self) -> list[dict[str, Any]]:
        """One row per parameter: name, group, unit, nominal, error, value, std, status."""
        ident = self.identifiability
        out = []
        for i, p in enumerate(self.model.parameters):
            if p.name in ident.kept:
                status = "estimated"
            elif p.name in ident.dropped:
                status = ident.dropped[p.name]
            else:
                status = "fixed (not asked for)"
            out.append(
                {
                    "name": p.name,
                    "group": p.group,
                    "unit": p.unit,
                    "nominal": p.nominal,
                    "error": float(self.delta[i]),
                    "value": float(p.nominal + self.delta[i]),
                    "std": float(self.std[i]),
                    "status": status,
                }
            )
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form: parameters with std, identifiability, frames, outliers, settings."""
        placements = self.model.placements(self.delta)
        return {
            "parameters": [
                {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in r.items()}
                for r in self.table()
                if r["status"] == "estimated"
            ],
            "identifiability": self.identifiability.to_dict(),
            "frames": {
                "base": placements["base"].tolist(),
                "tool": placements["tool"].tolist(),
                "markers": placements["markers"].tolist(),
            },
            "outlier_rows": list(self.outliers),
            "pose_weights": self.pose_weights.tolist(),
            "variance_factor": self.variance_factor,
            "settings": self.settings,
        }
