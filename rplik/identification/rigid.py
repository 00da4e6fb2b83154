r"""Identification of the RPP arm's base dynamic parameters, friction and offsets.

The model is the arm's base-parameter form (:meth:`CylindricalManipulator.base_regressor`)
plus, optionally, a constant offset per joint:

.. math::

    \tau = Y_b(q, \dot q, \ddot q)\,\beta + \tau_{off}, \qquad
    \beta = [ZZR, MX3R, MZ3, M2, M3, FV1..3, FC1..3]

Identifiability of the offsets. Joint 2 lifts the carriage against gravity: the columns of
``M2`` and ``M3`` in row 2 are ``d̈2 + g`` and the offset column is ``1``. They are
independent exactly when ``d̈2`` varies over the log; a log with joint 2 held still (or moving at
constant speed) leaves ``M2 g + OFF2`` as one number, and :func:`identify_rpp` then raises an
:class:`~rplik.identification.IdentifiabilityError` naming that combination (drop the offsets
with ``offsets=False`` or excite joint 2). The split between ``M2 g`` and ``OFF2`` relies on the
model's premise that the mass accelerated by joint 2 is the mass gravity pulls on; predicted
efforts do not depend on that split.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array
from rplik.exceptions import NonFiniteError
from rplik.identification._common import check_signals, check_threshold, run_identification
from rplik.identification.results import IdentificationResult
from rplik.manipulator import CylindricalManipulator

__all__ = ["RPP_OFFSET_NAMES", "RPPModel", "identify_rpp", "rpp_parameter_names", "rpp_regressor"]

#: Names of the per-joint constant offsets (N·m, N, N).
RPP_OFFSET_NAMES: tuple[str, ...] = ("OFF1", "OFF2", "OFF3")

_BASE_UNITS = (
    "kg m^2",
    "kg m",
    "kg m",
    "kg",
    "kg",
    "N m s/rad",
    "N s/m",
    "N s/m",
    "N m",
    "N",
    "N",
)
_OFFSET_UNITS = ("N m", "N", "N")


#: Largest magnitude of a regressor entry or an effort: the least-squares arithmetic squares
#: them (norms, sigma²), and 1e100² is still far from float64's 1.8e308.
MAX_MAGNITUDE = 1e100


def check_magnitude(owner: str, values: NDArray[np.float64], name: str, start: int = 0) -> None:
    """Refuse values so large that the least-squares arithmetic would overflow.

    ``values`` are samples ``start, start + 1, ...`` of the log (for the message).
    """
    big = np.abs(values) > MAX_MAGNITUDE
    if big.any():
        i = int(np.flatnonzero(big.reshape(len(values), -1).any(axis=1))[0])
        i_log = start + i
        raise NonFiniteError(
            f"The '{name}' argument of {owner} holds values beyond {MAX_MAGNITUDE:g} in "
            f"magnitude (first at sample {i_log}: {float(np.max(np.abs(values[i]))):g}); they "
            "would overflow the least squares. Check the log's units or scale it."
        )


def finite_regressor(owner: str):  # type: ignore[no-untyped-def]
    """Wrap a regressor so that non-finite or huge entries are refused with the sample.

    The wrapped regressor takes ``start``, the log index of its first sample (chunked calls).
    """

    def wrap(regressor):  # type: ignore[no-untyped-def]
        def wrapped(q, qd, qdd, start=0):  # type: ignore[no-untyped-def]
            with np.errstate(over="ignore", invalid="ignore"):
                W = regressor(q, qd, qdd)
            bad = ~np.isfinite(W)
            if bad.any():
                i = start + int(np.flatnonzero(bad.reshape(len(W), -1).any(axis=1))[0])
                raise NonFiniteError(
                    f"The regressor of {owner} is not finite at sample {i}: the positions, "
                    "velocities or accelerations are too large (check the log's units)."
                )
            check_magnitude(owner, W, "regressor", start)
            return W

        return wrapped

    return wrap


def rpp_parameter_names(arm: CylindricalManipulator, offsets: bool = True) -> tuple[str, ...]:
    """Names of the identified parameters: the 11 base parameters, then the offsets.

    Parameters
    ----------
    arm : CylindricalManipulator
        The arm (its base parameter names).
    offsets : bool, default True
        Append the per-joint offsets ``OFF1-3`` (N·m, N, N).

    Returns
    -------
    tuple of str
        11 or 14 names, in the order of the regressor's columns.

    Examples
    --------
    >>> from rplik.manipulator import CylindricalManipulator
    >>> rpp_parameter_names(CylindricalManipulator())[-4:]
    ('FC3', 'OFF1', 'OFF2', 'OFF3')
    """
    return tuple(arm.base_parameter_names) + (RPP_OFFSET_NAMES if offsets else ())


def rpp_regressor(
    arm: CylindricalManipulator, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, offsets: bool = True
) -> NDArray[np.float64]:
    """Identification regressor ``(n, 3, 11)`` or, with offsets, ``(n, 3, 14)``.

    Parameters
    ----------
    arm : CylindricalManipulator
        The nominal arm (geometry, g).
    q, qd, qdd : array_like, shape (3,) or (n, 3)
        Joint positions (rad, m, m), velocities (rad/s, m/s, m/s) and accelerations
        (rad/s², m/s², m/s²).
    offsets : bool, default True
        Append one identity column per joint for the constant offsets.

    Returns
    -------
    numpy.ndarray, shape (n, 3, 11) or (n, 3, 14)
        Rows of ``tau = Y beta`` (efforts in N·m, N, N), columns in the order of
        :func:`rpp_parameter_names`.

    Examples
    --------
    >>> from rplik.manipulator import CylindricalManipulator
    >>> rpp_regressor(CylindricalManipulator(), [[0, 0.2, 0.3]], [[1, 0, 0]], [[0, 0, 0]]).shape
    (1, 3, 14)
    """
    yb = arm.base_regressor(np.atleast_2d(q), np.atleast_2d(qd), np.atleast_2d(qdd))
    if not offsets:
        return yb
    eye = np.broadcast_to(np.eye(3), (yb.shape[0], 3, 3))
    return np.concatenate([yb, eye], axis=2)


@dataclass(frozen=True)
class RPPModel:
    """The identified RPP arm: base parameters, friction and offsets on a template arm.

    Parameters
    ----------
    arm : CylindricalManipulator
        Template: geometry, gravity and the parameters the base parameters cannot see.
    base_parameters : array_like, shape (11,)
        ``ZZR, MX3R, MZ3, M2, M3, FV1-3, FC1-3`` (SI units).
    offsets : array_like, shape (3,)
        Constant effort offsets (N·m, N, N).

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.manipulator import CylindricalManipulator
    >>> arm = CylindricalManipulator()
    >>> model = RPPModel(arm, arm.base_parameters, np.zeros(3))
    >>> q, qd, qdd = [[0, 0.2, 0.3]], [[0.1, 0.0, 0.2]], [[0.5, 0.1, 0.0]]
    >>> bool(np.allclose(model.predict(q, qd, qdd), arm.inverse_dynamics(q, qd, qdd)))
    True
    """

    arm: CylindricalManipulator
    base_parameters: NDArray[np.float64]
    offsets: NDArray[np.float64]

    joint_labels = ("tau1_Nm", "f2_N", "f3_N")

    def __post_init__(self) -> None:
        owner = "RPPModel"
        object.__setattr__(
            self,
            "base_parameters",
            as_finite_array(self.base_parameters, "base_parameters", (11,), owner),
        )
        object.__setattr__(self, "offsets", as_finite_array(self.offsets, "offsets", (3,), owner))

    @property
    def names(self) -> tuple[str, ...]:
        """Parameter names (base parameters then offsets)."""
        return rpp_parameter_names(self.arm, True)

    @property
    def parameters(self) -> NDArray[np.float64]:
        """Base parameters then offsets ``(14,)``."""
        return np.concatenate([self.base_parameters, self.offsets])

    def regressor(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Regressor with offset columns ``(n, 3, 14)``."""
        return rpp_regressor(self.arm, q, qd, qdd, offsets=True)

    def predict(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Computed efforts ``Y_b beta + offsets`` ``(n, 3)`` (N·m, N, N)."""
        return self.regressor(q, qd, qdd) @ self.parameters

    def manipulator(self, *, negative_friction: str = "raise") -> CylindricalManipulator:
        """The identified arm as a :class:`CylindricalManipulator` (for feedforward).

        Offsets are not part of the arm; add :attr:`offsets` to its torques (as
        :meth:`predict` does).

        Parameters
        ----------
        negative_friction : {"raise", "zero"}, default "raise"
            A negative friction estimate is refused, or with ``"zero"`` set to zero with a
            warning (check first that it is zero within its standard deviation).

        Returns
        -------
        CylindricalManipulator

        Raises
        ------
        ParameterError
            If the identified base parameters describe no physical arm (see
            :meth:`CylindricalManipulator.with_base_parameters`).
        """
        return self.arm.with_base_parameters(
            self.base_parameters, negative_friction=negative_friction
        )


def identify_rpp(
    q: ArrayLike,
    qd: ArrayLike,
    qdd: ArrayLike,
    tau: ArrayLike,
    *,
    arm: CylindricalManipulator | None = None,
    method: str = "ls",
    offsets: bool = True,
    velocity_threshold: float | ArrayLike = 0.01,
    lam: float = 1.0,
    P0: float = 1e8,
    pso: dict[str, Any] | None = None,
    seed: int | None = 0,
    weighting: str = "joint",
) -> IdentificationResult:
    """Identify the RPP arm's base parameters, friction and offsets from one log.

    Parameters
    ----------
    q, qd, qdd : array_like, shape (n, 3)
        Joint positions (rad, m, m), velocities and accelerations, time first.
    tau : array_like, shape (n, 3)
        Measured joint torque and forces (N·m, N, N).
    arm : CylindricalManipulator, optional
        Nominal arm (geometry, g; the template of the identified model). Default: the paper's.
    method : {"ls", "rls", "rlspso", "rls-sqrt"}
        Batch least squares, RLS with forgetting factor ``lam``, or PSO-tuned RLS.
    offsets : bool, default True
        Identify a constant effort offset per joint (see the module notes on joint 2).
    velocity_threshold : float or array_like (3,), default 0.01
        Rows of joint ``j`` with ``|qd_j|`` below this (rad/s, m/s) are excluded because
        ``sign(qd)`` is ill-defined there; the counts are in ``result.identification.n_excluded``.
        0 keeps every row (``sign(0) = 0``).
    lam : float, default 1.0
        Forgetting factor of the recursive methods.
    P0 : float, default 1e8
        Initial covariance ``P0 I`` of RLS.
    pso : dict, optional
        Settings for :class:`rplik.filters.PSOTunedRLS`.
    seed : int, optional
        Seed of the swarm.
    weighting : {"joint", "none"}, default "joint"
        ``"joint"``: Gautier's weighted LS, each joint's rows divided by its noise level
        estimated from a first ordinary LS pass (the levels are in
        ``result.settings["noise_std"]``); the recursive methods see the same weighted rows.
        ``"none"``: ordinary LS on the raw rows (N·m and N mixed).

    Returns
    -------
    IdentificationResult
        ``result.model`` is an :class:`RPPModel`; ``result.model.manipulator()`` the identified
        :class:`CylindricalManipulator`.

    Raises
    ------
    IdentifiabilityError
        If the log does not excite every parameter.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.identification import design_excitation
    >>> arm = CylindricalManipulator(viscous_friction=[1, 2, 3], coulomb_friction=[0.5, 1, 1])
    >>> traj = design_excitation(arm, seed=0, maxiter=5).trajectory
    >>> q, qd, qdd = traj.evaluate(np.arange(0, 10, 0.01))
    >>> res = identify_rpp(q, qd, qdd, arm.inverse_dynamics(q, qd, qdd), arm=arm)
    >>> bool(np.allclose(res.estimate[:11], arm.base_parameters, rtol=1e-6))
    True
    """
    arm = arm if arm is not None else CylindricalManipulator()
    owner = "identify_rpp"
    q, qd, qdd, tau = check_signals(owner, 3, q=q, qd=qd, qdd=qdd, tau=tau)
    threshold = check_threshold(velocity_threshold, 3, owner)
    names = rpp_parameter_names(arm, offsets)
    units = _BASE_UNITS + (_OFFSET_UNITS if offsets else ())

    check_magnitude(owner, tau, "tau")

    @finite_regressor(owner)
    def regressor(q, qd, qdd):  # type: ignore[no-untyped-def]
        return rpp_regressor(arm, q, qd, qdd, offsets=offsets)

    def make_model(beta: NDArray[np.float64]) -> RPPModel:
        return RPPModel(arm, beta[:11], beta[11:] if offsets else np.zeros(3))

    return run_identification(
        regressor,
        make_model,
        names,
        units,
        q,
        qd,
        qdd,
        tau,
        threshold,
        method=method,
        lam=lam,
        P0=P0,
        pso=pso,
        seed=seed,
        settings={"model": "rpp", "offsets": offsets, "geometry": arm.geometry},
        weighting=weighting,
    )
