r"""Single-axis dynamic models: one prismatic or revolute joint identified on its own.

.. math::

    \tau = M \ddot q + F_v \dot q + F_c\,\mathrm{sign}(\dot q) + \tau_{off} \;[+\ \text{gravity}]

* prismatic axis, horizontal: no gravity term; vertical (``gravity=True``): ``M (q̈ + g)`` as
  for joint 2 of the RPP arm. The gravity force is constant, so it is separable from the offset
  only through the premise "inertial mass = gravitating mass" and only when ``q̈`` varies; the
  predicted force does not depend on the split (``span{q̈ + g, 1} = span{q̈, 1}``). With a
  counterweight or a reflected rotor inertia the premise fails and ``OFF`` absorbs the
  difference.
* revolute axis: ``M`` is the inertia about the axis (kg·m²); with ``gravity=True`` the axis
  moves in a vertical plane and ``GC cos q + GS sin q`` (N·m) is added — ``m g l`` and the angle
  of the centre of mass, linearly.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array, check_choice, check_positive
from rplik.identification._common import check_signals, check_threshold, run_identification
from rplik.identification.results import IdentificationResult
from rplik.identification.rigid import check_magnitude, finite_regressor

__all__ = ["AXIS_KINDS", "AxisModel", "identify_axis"]

#: Axis kinds.
AXIS_KINDS: tuple[str, ...] = ("prismatic", "revolute")

_UNITS = {
    "prismatic": {"M": "kg", "FV": "N s/m", "FC": "N", "OFF": "N"},
    "revolute": {
        "M": "kg m^2",
        "FV": "N m s/rad",
        "FC": "N m",
        "OFF": "N m",
        "GC": "N m",
        "GS": "N m",
    },
}


def _names(kind: str, gravity: bool, offset: bool) -> tuple[str, ...]:
    names = ["M", "FV", "FC"] + (["OFF"] if offset else [])
    if kind == "revolute" and gravity:
        names += ["GC", "GS"]
    return tuple(names)


@dataclass(frozen=True)
class AxisModel:
    """One identified joint axis.

    Parameters
    ----------
    kind : {"prismatic", "revolute"}
        Joint type.
    parameters : array_like
        Values in the order of :attr:`names` (SI units, see the module notes).
    gravity : bool
        Vertical prismatic axis / revolute axis in a vertical plane.
    offset : bool
        Whether an offset term is included.
    g : float
        Gravitational acceleration, m/s² (prismatic vertical axis).

    Examples
    --------
    >>> m = AxisModel("prismatic", [2.0, 5.0, 1.0, 0.0])
    >>> m.predict([0.1], [0.2], [1.0]).tolist()
    [[4.0]]
    """

    kind: str
    parameters: NDArray[np.float64]
    gravity: bool = False
    offset: bool = True
    g: float = 9.81

    def __post_init__(self) -> None:
        check_choice(self.kind, "kind", AXIS_KINDS, "AxisModel")
        p = as_finite_array(self.parameters, "parameters", (len(self.names),), "AxisModel")
        object.__setattr__(self, "parameters", p)
        object.__setattr__(self, "g", check_positive(self.g, "g", "AxisModel", strict=False))

    @property
    def names(self) -> tuple[str, ...]:
        """Parameter names: ``M, FV, FC[, OFF][, GC, GS]``."""
        return _names(self.kind, self.gravity, self.offset)

    @property
    def units(self) -> tuple[str, ...]:
        """Units of the parameters."""
        return tuple(_UNITS[self.kind][n] for n in self.names)

    @property
    def joint_labels(self) -> tuple[str, ...]:
        """The effort column: ``f_N`` (prismatic) or ``tau_Nm`` (revolute)."""
        return ("f_N",) if self.kind == "prismatic" else ("tau_Nm",)

    @property
    def params(self) -> dict[str, float]:
        """Parameters by name."""
        return dict(zip(self.names, self.parameters.tolist(), strict=True))

    def regressor(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Regressor ``(n, 1, p)`` of samples ``(n,)`` or ``(n, 1)``."""
        q, qd, qdd = (np.asarray(a, dtype=float).reshape(-1) for a in (q, qd, qdd))
        acc = qdd + self.g if (self.kind == "prismatic" and self.gravity) else qdd
        cols = [acc, qd, np.sign(qd)]
        if self.offset:
            cols.append(np.ones_like(q))
        if self.kind == "revolute" and self.gravity:
            cols += [np.cos(q), np.sin(q)]
        return np.stack(cols, axis=-1)[:, None, :]

    def predict(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Computed effort ``(n, 1)`` (N or N·m)."""
        return self.regressor(q, qd, qdd) @ self.parameters


def identify_axis(
    q: ArrayLike,
    qd: ArrayLike,
    qdd: ArrayLike,
    tau: ArrayLike,
    *,
    kind: str,
    gravity: bool = False,
    offset: bool = True,
    g: float = 9.81,
    method: str = "ls",
    velocity_threshold: float = 0.01,
    lam: float = 1.0,
    P0: float = 1e8,
    pso: dict[str, Any] | None = None,
    seed: int | None = 0,
) -> IdentificationResult:
    """Identify one axis' inertia/mass, viscous and Coulomb friction, offset (and gravity).

    Parameters
    ----------
    q, qd, qdd : array_like, shape (n,)
        Position (m or rad), velocity and acceleration of the axis, time first.
    tau : array_like, shape (n,)
        Measured joint force (N) or torque (N·m).
    kind : {"prismatic", "revolute"}
        Joint type.
    gravity : bool, default False
        Vertical prismatic axis, or revolute axis in a vertical plane (see module notes).
    offset : bool, default True
        Identify a constant offset.
    g : float, default 9.81
        Gravitational acceleration, m/s².
    method, velocity_threshold, lam, P0, pso, seed
        As in :func:`~rplik.identification.identify_rpp` (threshold in m/s or rad/s).

    Returns
    -------
    IdentificationResult
        ``result.model`` is an :class:`AxisModel`.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0, 10, 0.01)
    >>> q, qd, qdd = np.sin(t), np.cos(t), -np.sin(t)
    >>> tau = 3.0 * qdd + 2.0 * qd + 0.5 * np.sign(qd) + 0.1
    >>> res = identify_axis(q, qd, qdd, tau, kind="revolute")
    >>> np.round(res.estimate, 9).tolist()
    [3.0, 2.0, 0.5, 0.1]
    """
    owner = "identify_axis"
    template = AxisModel(kind, np.zeros(len(_names(kind, gravity, offset))), gravity, offset, g)
    q, qd, qdd, tau = check_signals(owner, 1, q=q, qd=qd, qdd=qdd, tau=tau)
    threshold = check_threshold(velocity_threshold, 1, owner)

    def make_model(beta: NDArray[np.float64]) -> AxisModel:
        return AxisModel(kind, beta, gravity, offset, g)

    check_magnitude(owner, tau, "tau")
    return run_identification(
        finite_regressor(owner)(template.regressor),
        make_model,
        template.names,
        template.units,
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
        settings={"model": f"{kind}-axis", "gravity": gravity, "offset": offset},
    )
