r"""Rigid-body dynamics of the RPP arm in closed form, linear in the inertial parameters.

Derived with the Lagrangian of three rigid links with arbitrary centres of mass
and inertia tensors (not the paper's Appendix A, which is wrong: see
``docs/paper-errata.md``). With ``r = d3 + b`` and the standard parameters of
:data:`PARAMETER_NAMES` (link frame = standard-DH frame):

.. math::

    M_{11} &= ZZ_1 + YY_2 + YY_3 + (m_2 + m_3) a_2^2 + 2 a_2 (MX_2 + MX_3)
              + m_3 r^2 + 2 r MZ_3 \\
    M_{13} &= M_{31} = MX_3 + a_2 m_3, \quad M_{22} = m_2 + m_3, \quad M_{33} = m_3 \\
    G &= [0, (m_2 + m_3) g, 0]

and ``M12 = M23 = 0``. ``M`` depends on ``d3`` only; with
``D = dM11/dd3 = 2 (m3 r + MZ3)`` the Christoffel-symbol Coriolis matrix is

.. math::

    C = \tfrac12 D \begin{bmatrix} \dot d_3 & 0 & \dot\theta_1 \\ 0 & 0 & 0 \\
        -\dot\theta_1 & 0 & 0 \end{bmatrix},

so that ``dM/dt - 2C`` is skew-symmetric. Joint friction adds
``Fv qd + Fc sign(qd)``. The five base (identifiable) rigid-body parameters are
``ZZR = ZZ1 + YY2 + YY3 + 2 a2 (MX2 + MX3) + a2² (m2 + m3)``, ``MX3R = MX3 + a2 m3``,
``MZ3``, ``m2`` and ``m3``.

All functions here take ``(n, 3)`` arrays and a full parameter vector ``pi`` of
length :data:`N_PARAMETERS`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from rplik.manipulator.kinematics import Geometry
from rplik.manipulator.links import STANDARD_PARAMETER_NAMES

__all__ = [
    "BASE_PARAMETER_NAMES",
    "N_PARAMETERS",
    "PACKED_NAMES",
    "PARAMETER_NAMES",
    "base_map",
    "base_regressor",
    "bias",
    "bias_entries",
    "coriolis",
    "friction",
    "gravity",
    "inertia",
    "inertia_entries",
    "packed_parameters",
    "regressor",
]

#: Names of the 36 dynamic parameters: 10 standard parameters per link
#: (``XX1 ... M1, XX2 ... M3``), then viscous ``FV1..FV3`` and Coulomb ``FC1..FC3`` friction.
PARAMETER_NAMES: tuple[str, ...] = (
    *tuple(f"{name}{link}" for link in (1, 2, 3) for name in STANDARD_PARAMETER_NAMES),
    "FV1",
    "FV2",
    "FV3",
    "FC1",
    "FC2",
    "FC3",
)
N_PARAMETERS = len(PARAMETER_NAMES)
_I = {name: i for i, name in enumerate(PARAMETER_NAMES)}

#: Names of the 11 base parameters: 5 rigid-body combinations and the 6 friction terms.
BASE_PARAMETER_NAMES: tuple[str, ...] = (
    "ZZR",
    "MX3R",
    "MZ3",
    "M2",
    "M3",
    "FV1",
    "FV2",
    "FV3",
    "FC1",
    "FC2",
    "FC3",
)


def _unpack(pi: NDArray[np.float64], geo: Geometry) -> dict[str, float]:
    a = geo.a2
    return {
        "zzr": pi[_I["ZZ1"]]
        + pi[_I["YY2"]]
        + pi[_I["YY3"]]
        + 2 * a * (pi[_I["MX2"]] + pi[_I["MX3"]])
        + a**2 * (pi[_I["M2"]] + pi[_I["M3"]]),
        "mx3r": pi[_I["MX3"]] + a * pi[_I["M3"]],
        "mz3": pi[_I["MZ3"]],
        "m2": pi[_I["M2"]],
        "m3": pi[_I["M3"]],
    }


def packed_parameters(pi: NDArray[np.float64], geo: Geometry, g: float) -> NDArray[np.float64]:
    """The numbers the laws below need, packed for a compiled loop: ``(13,)`` float64.

    ``[ZZR, MX3R, MZ3, m2, m3, d3_offset, g, FV1, FV2, FV3, FC1, FC2, FC3]`` (SI units), the
    arguments of :func:`inertia_entries` and :func:`bias_entries` in the order
    :data:`PACKED_NAMES` lists them.

    Parameters
    ----------
    pi : numpy.ndarray, shape (36,)
        Full parameter vector (:data:`PARAMETER_NAMES`).
    geo : Geometry
        The arm's geometry (``a2``, ``d3_offset``).
    g : float
        Gravitational acceleration, m/s².

    Returns
    -------
    numpy.ndarray, shape (13,)

    Examples
    --------
    >>> from rplik.manipulator import CylindricalManipulator
    >>> arm = CylindricalManipulator()
    >>> p = packed_parameters(arm.dynamic_parameters, arm._geo, arm.g)
    >>> dict(zip(PACKED_NAMES, p.round(3).tolist()))["d3_offset"]
    0.35
    """
    u = _unpack(pi, geo)
    head = [u["zzr"], u["mx3r"], u["mz3"], u["m2"], u["m3"], geo.d3_offset, g]
    return np.array(head + list(pi[_I["FV1"] : _I["FC3"] + 1]), dtype=float)


#: Names of the entries of :func:`packed_parameters`.
PACKED_NAMES: tuple[str, ...] = (
    "ZZR", "MX3R", "MZ3", "M2", "M3", "d3_offset", "g",
    "FV1", "FV2", "FV3", "FC1", "FC2", "FC3",
)  # fmt: skip


def inertia_entries(r, zzr, mx3r, mz3, m2, m3):  # type: ignore[no-untyped-def]
    """The nonzero entries ``M11, M13 = M31, M22, M33`` of the inertia matrix (the one law).

    A function of floats or of equal-shape arrays (numpy semantics), so that :func:`inertia`
    runs it on columns and a compiled loop (:func:`rplik._jit.law_kernel`) on scalars.

    Parameters
    ----------
    r : float or numpy.ndarray
        ``d3 + d3_offset``, m.
    zzr, mx3r, mz3, m2, m3 : float
        Base parameters ``ZZR`` (kg·m²), ``MX3R``, ``MZ3`` (kg·m), ``m2``, ``m3`` (kg).

    Returns
    -------
    tuple
        ``(M11, M13, M22, M33)``: kg·m², kg·m, kg, kg.

    Examples
    --------
    >>> inertia_entries(0.5, 1.0, 0.2, 0.3, 10.0, 4.0)
    (2.3, 0.2, 14.0, 4.0)
    """
    return zzr + m3 * r**2 + 2 * r * mz3, mx3r, m2 + m3, m3


def bias_entries(r, qd1, qd2, qd3, mz3, m2, m3, g, fv1, fv2, fv3, fc1, fc2, fc3):  # type: ignore[no-untyped-def]
    """``C(q, qd) qd + G + Fv qd + Fc sign(qd)`` joint by joint (the one law of the bias).

    ``C qd`` from the Christoffel matrix of the module docstring (``D/2 = m3 r + MZ3``):
    ``[D/2 (d3' θ1' + θ1' d3'), 0, -D/2 θ1'²]``, summed in the order of ``C @ qd``.
    Floats or equal-shape arrays, like :func:`inertia_entries`.

    Parameters
    ----------
    r : float or numpy.ndarray
        ``d3 + d3_offset``, m.
    qd1, qd2, qd3 : float or numpy.ndarray
        Joint velocities (rad/s, m/s, m/s).
    mz3, m2, m3 : float
        Base parameters (kg·m, kg, kg).
    g : float
        Gravitational acceleration, m/s².
    fv1, fv2, fv3, fc1, fc2, fc3 : float
        Viscous (N·m·s/rad, N·s/m) and Coulomb (N·m, N) friction.

    Returns
    -------
    tuple
        ``(h1, h2, h3)``: N·m, N, N.

    Examples
    --------
    >>> h = bias_entries(0.5, 2.0, 0.0, 0.1, 0.3, 10.0, 4.0, 9.81, *[0.0] * 6)
    >>> [round(float(x), 6) for x in h]
    [0.92, 137.34, -9.2]
    """
    half_d = m3 * r + mz3  # D / 2
    c1 = half_d * qd3 * qd1 + half_d * qd1 * qd3
    c3 = -half_d * qd1 * qd1
    # + 0.0: joints 1 and 3 feel no gravity; it also gives a zero the sign C @ qd + G gives
    h1 = (c1 + 0.0) + (fv1 * qd1 + fc1 * np.sign(qd1))
    h2 = (m2 + m3) * g + (fv2 * qd2 + fc2 * np.sign(qd2))
    h3 = (c3 + 0.0) + (fv3 * qd3 + fc3 * np.sign(qd3))
    return h1, h2, h3


def inertia(q: NDArray[np.float64], pi: NDArray[np.float64], geo: Geometry) -> NDArray[np.float64]:
    """Joint-space inertia matrices ``(n, 3, 3)``, kg·m² / kg·m / kg."""
    p = _unpack(pi, geo)
    r = q[:, 2] + geo.d3_offset
    m = np.zeros((q.shape[0], 3, 3))
    m11, m13, m22, m33 = inertia_entries(r, p["zzr"], p["mx3r"], p["mz3"], p["m2"], p["m3"])
    m[:, 0, 0] = m11
    m[:, 0, 2] = m[:, 2, 0] = m13
    m[:, 1, 1] = m22
    m[:, 2, 2] = m33
    return m


def coriolis(
    q: NDArray[np.float64], qd: NDArray[np.float64], pi: NDArray[np.float64], geo: Geometry
) -> NDArray[np.float64]:
    """Coriolis and centrifugal matrices ``C(q, qd)`` ``(n, 3, 3)`` (Christoffel symbols)."""
    p = _unpack(pi, geo)
    half_d = p["m3"] * (q[:, 2] + geo.d3_offset) + p["mz3"]  # D / 2
    c = np.zeros((q.shape[0], 3, 3))
    c[:, 0, 0] = half_d * qd[:, 2]
    c[:, 0, 2] = half_d * qd[:, 0]
    c[:, 2, 0] = -half_d * qd[:, 0]
    return c


def gravity(q: NDArray[np.float64], pi: NDArray[np.float64], g: float) -> NDArray[np.float64]:
    """Gravity torques/forces ``(n, 3)``; gravity acts along -z0 (joint 2 is vertical)."""
    out = np.zeros((q.shape[0], 3))
    out[:, 1] = (pi[_I["M2"]] + pi[_I["M3"]]) * g
    return out


def friction(qd: NDArray[np.float64], pi: NDArray[np.float64]) -> NDArray[np.float64]:
    """Joint friction ``Fv qd + Fc sign(qd)`` ``(n, 3)``."""
    fv = pi[_I["FV1"] : _I["FV3"] + 1]
    fc = pi[_I["FC1"] : _I["FC3"] + 1]
    return fv * qd + fc * np.sign(qd)


def bias(
    q: NDArray[np.float64],
    qd: NDArray[np.float64],
    pi: NDArray[np.float64],
    geo: Geometry,
    g: float,
) -> NDArray[np.float64]:
    """``C(q, qd) qd + G(q) + friction(qd)`` ``(n, 3)``: :func:`bias_entries` on columns.

    Parameters
    ----------
    q, qd : numpy.ndarray, shape (n, 3)
        Joint positions (rad, m, m) and velocities (rad/s, m/s, m/s).
    pi : numpy.ndarray, shape (36,)
        Full parameter vector.
    geo : Geometry
        The arm's geometry.
    g : float
        Gravitational acceleration, m/s².

    Returns
    -------
    numpy.ndarray, shape (n, 3)
        N·m, N, N.
    """
    p = packed_parameters(pi, geo, g)
    r = q[:, 2] + p[5]
    h = bias_entries(r, qd[:, 0], qd[:, 1], qd[:, 2], *p[2:5], *p[6:])
    return np.stack(h, axis=-1)


def regressor(
    q: NDArray[np.float64],
    qd: NDArray[np.float64],
    qdd: NDArray[np.float64],
    geo: Geometry,
    g: float,
) -> NDArray[np.float64]:
    """Regressor ``Y`` ``(n, 3, 36)`` with ``tau = Y @ pi`` for the full parameter vector."""
    a = geo.a2
    n = q.shape[0]
    r = q[:, 2] + geo.d3_offset
    th_d, d3_d = qd[:, 0], qd[:, 2]
    th_dd, d2_dd, d3_dd = qdd[:, 0], qdd[:, 1], qdd[:, 2]
    y = np.zeros((n, 3, N_PARAMETERS))
    for name in ("ZZ1", "YY2", "YY3"):
        y[:, 0, _I[name]] = th_dd
    y[:, 0, _I["MX2"]] = 2 * a * th_dd
    y[:, 0, _I["M2"]] = a**2 * th_dd
    y[:, 1, _I["M2"]] = d2_dd + g
    y[:, 0, _I["MX3"]] = 2 * a * th_dd + d3_dd
    y[:, 2, _I["MX3"]] = th_dd
    y[:, 0, _I["MZ3"]] = 2 * r * th_dd + 2 * d3_d * th_d
    y[:, 2, _I["MZ3"]] = -(th_d**2)
    y[:, 0, _I["M3"]] = (r**2 + a**2) * th_dd + 2 * r * d3_d * th_d + a * d3_dd
    y[:, 1, _I["M3"]] = d2_dd + g
    y[:, 2, _I["M3"]] = a * th_dd + d3_dd - r * th_d**2
    _friction_columns(y, qd, _I["FV1"])
    return y


def _friction_columns(y: NDArray[np.float64], qd: NDArray[np.float64], first: int) -> None:
    for j in range(3):
        y[:, j, first + j], y[:, j, first + 3 + j] = friction_entries(qd[:, j])


def friction_entries(qd):  # type: ignore[no-untyped-def]
    """A joint's viscous and Coulomb regressor entries ``(q̇, sign(q̇))``, floats or arrays."""
    return qd, np.sign(qd)


def base_regressor_entries(r, th_d, d3_d, th_dd, d2_dd, d3_dd, g):  # type: ignore[no-untyped-def]
    """The rigid-body entries of the base regressor, on floats or columns (numpy semantics).

    ``r = d3 + b`` (m), ``th_d, d3_d`` (rad/s, m/s), ``th_dd, d2_dd, d3_dd`` (rad/s², m/s²),
    ``g`` (m/s²). Returns ``Y[0,0], Y[0,1], Y[2,1], Y[0,2], Y[2,2], Y[1,3], Y[0,4], Y[1,4],
    Y[2,4]`` (the other rigid-body entries are zero): :func:`base_regressor` passes columns, a
    compiled step (:func:`rplik._jit.law_kernel`) one sample's floats.
    """
    return (
        th_dd,  # ZZR
        d3_dd,  # MX3R
        th_dd,
        2 * r * th_dd + 2 * d3_d * th_d,  # MZ3
        -(th_d**2),
        d2_dd + g,  # M2
        r**2 * th_dd + 2 * r * d3_d * th_d,  # M3
        d2_dd + g,
        d3_dd - r * th_d**2,
    )


#: ``(row, column)`` of each entry of :func:`base_regressor_entries`.
BASE_ENTRY_INDEX: tuple[tuple[int, int], ...] = (
    (0, 0), (0, 1), (2, 1), (0, 2), (2, 2), (1, 3), (0, 4), (1, 4), (2, 4),
)  # fmt: skip


def base_regressor(
    q: NDArray[np.float64],
    qd: NDArray[np.float64],
    qdd: NDArray[np.float64],
    geo: Geometry,
    g: float,
) -> NDArray[np.float64]:
    """Base regressor ``(n, 3, 11)`` with ``tau = Y_b @ (base_map(geo) @ pi)``."""
    n = q.shape[0]
    r = q[:, 2] + geo.d3_offset
    entries = base_regressor_entries(r, qd[:, 0], qd[:, 2], qdd[:, 0], qdd[:, 1], qdd[:, 2], g)
    y = np.zeros((n, 3, len(BASE_PARAMETER_NAMES)))
    for (i, j), value in zip(BASE_ENTRY_INDEX, entries, strict=True):
        y[:, i, j] = value
    _friction_columns(y, qd, 5)
    return y


def base_map(geo: Geometry) -> NDArray[np.float64]:
    """Matrix ``K`` ``(11, 36)`` mapping the full parameters to the base parameters."""
    a = geo.a2
    k = np.zeros((len(BASE_PARAMETER_NAMES), N_PARAMETERS))
    for name in ("ZZ1", "YY2", "YY3"):
        k[0, _I[name]] = 1.0
    k[0, _I["MX2"]] = k[0, _I["MX3"]] = 2 * a
    k[0, _I["M2"]] = k[0, _I["M3"]] = a**2
    k[1, _I["MX3"]] = 1.0
    k[1, _I["M3"]] = a
    k[2, _I["MZ3"]] = 1.0
    k[3, _I["M2"]] = 1.0
    k[4, _I["M3"]] = 1.0
    for j in range(6):
        k[5 + j, _I["FV1"] + j] = 1.0
    return k
