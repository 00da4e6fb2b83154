"""Preprocessing of encoder logs: resampling, filtering and differentiation, decimation, and the
estimator inputs (inverse-kinematics and dynamic regressor rows).

* :func:`resample` -- irregular logs onto a uniform time grid (linear or cubic interpolation);
* :func:`lowpass`, :func:`central_difference`, :func:`butterworth_derivatives`,
  :func:`savgol_derivatives`, :func:`joint_derivatives` -- velocities and accelerations from
  positions: the IDIM-LS recipe (zero-phase Butterworth low-pass, then central differences) or
  Savitzky-Golay, both from :mod:`scipy.signal`;
* :func:`decimate` -- zero-phase anti-alias filtering and down-sampling of every column in
  parallel (torques and regressor columns see the same filter);
* :func:`kinematic_regressors`, :func:`dynamic_regressors` -- the rows the estimators take.
"""

from __future__ import annotations

from rplik.preprocess.decimation import decimate, decimate_array
from rplik.preprocess.differentiation import (
    butterworth_derivatives,
    central_difference,
    joint_derivatives,
    lowpass,
    savgol_derivatives,
)
from rplik.preprocess.inputs import DynamicRows, dynamic_regressors, kinematic_regressors
from rplik.preprocess.resampling import resample, uniform_step

__all__ = [
    "DynamicRows",
    "butterworth_derivatives",
    "central_difference",
    "decimate",
    "decimate_array",
    "dynamic_regressors",
    "joint_derivatives",
    "kinematic_regressors",
    "lowpass",
    "resample",
    "savgol_derivatives",
    "uniform_step",
]
