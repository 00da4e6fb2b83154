"""Inertial description of one rigid link, and the default links of the paper's arm.

The paper (Table 1) gives only each link's mass and length. Everything else a
rigid-body model needs — where each centre of mass lies and the inertia tensors —
it leaves out. :func:`default_links` states those assumptions explicitly (and
every one of them is an argument), so that the model can be rebuilt in any
other rigid-body engine from :attr:`Link.mass`, :attr:`Link.com` and
:attr:`Link.inertia`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array, check_positive
from rplik.exceptions import ParameterError

__all__ = [
    "STANDARD_PARAMETER_NAMES",
    "TABLE1_LENGTHS",
    "TABLE1_MASSES",
    "Link",
    "default_links",
    "links_from_base_parameters",
]

#: Link masses of the paper's Table 1, kg (base turntable, vertical carriage, radial arm).
TABLE1_MASSES: tuple[float, float, float] = (36.367405, 12.632222, 23.735183)
#: Link lengths of the paper's Table 1, m.
TABLE1_LENGTHS: tuple[float, float, float] = (0.050, 0.790, 0.900)

#: The ten standard inertial parameters of one link, in the order rplik uses:
#: inertia about the link frame's origin (kg·m²), first moments m·c (kg·m), mass (kg).
STANDARD_PARAMETER_NAMES: tuple[str, ...] = (
    "XX",
    "XY",
    "XZ",
    "YY",
    "YZ",
    "ZZ",
    "MX",
    "MY",
    "MZ",
    "M",
)


def _readonly(arr: NDArray[np.float64]) -> NDArray[np.float64]:
    arr = np.array(arr, dtype=float)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Link:
    """Mass, centre of mass and inertia of one rigid link.

    Parameters
    ----------
    mass : float
        Link mass, kg (> 0).
    com : array_like, shape (3,)
        Centre of mass in the link's standard-DH frame, m.
    inertia : array_like, shape (3, 3)
        Inertia tensor about the centre of mass, in the axes of the link's
        standard-DH frame, kg·m². Must be symmetric positive semi-definite and
        satisfy the triangle inequalities of its principal moments.
    name : str, optional
        A label used in messages and reports.

    Examples
    --------
    >>> import numpy as np
    >>> rod = Link(2.0, [0, 0, -0.5], np.diag([1 / 6, 1 / 6, 0.0]), name="rod")
    >>> rod.standard_parameters()[[3, 8, 9]]  # YY about the frame origin, MZ, M
    array([ 0.66666667, -1.        ,  2.        ])
    """

    mass: float
    com: NDArray[np.float64]
    inertia: NDArray[np.float64]
    name: str = field(default="")

    def __post_init__(self) -> None:
        owner = f"Link {self.name!r}" if self.name else "Link"
        mass = check_positive(self.mass, "mass", owner)
        com = as_finite_array(self.com, "com", (3,), owner)
        inertia = as_finite_array(self.inertia, "inertia", (3, 3), owner)
        if not np.allclose(
            inertia, inertia.T, rtol=0, atol=1e-12 * max(1.0, np.abs(inertia).max())
        ):
            raise ParameterError(
                f"The 'inertia' parameter of {owner} must be a symmetric matrix. Got {inertia.tolist()}."
            )
        inertia = 0.5 * (inertia + inertia.T)
        moments = np.linalg.eigvalsh(inertia)
        tol = 1e-12 * max(1.0, float(np.abs(moments).max()))
        if moments[0] < -tol:
            raise ParameterError(
                f"The 'inertia' parameter of {owner} must be positive semi-definite. "
                f"Got principal moments {moments.tolist()} kg·m²."
            )
        if moments[2] > moments[0] + moments[1] + tol:
            raise ParameterError(
                f"The 'inertia' parameter of {owner} violates the triangle inequality of a rigid "
                f"body (largest principal moment > sum of the other two). Got {moments.tolist()} kg·m²."
            )
        object.__setattr__(self, "mass", mass)
        object.__setattr__(self, "com", _readonly(com))
        object.__setattr__(self, "inertia", _readonly(inertia))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Link):
            return NotImplemented
        return (
            self.mass == other.mass
            and np.array_equal(self.com, other.com)
            and np.array_equal(self.inertia, other.inertia)
            and self.name == other.name
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        label = f"{self.name!r}, " if self.name else ""
        return f"Link({label}mass={self.mass:.6g} kg, com={np.round(self.com, 6).tolist()} m)"

    def inertia_about_origin(self) -> NDArray[np.float64]:
        """Inertia tensor about the link frame's origin (parallel-axis theorem), kg·m²."""
        c = self.com
        return self.inertia + self.mass * (float(c @ c) * np.eye(3) - np.outer(c, c))

    def standard_parameters(self) -> NDArray[np.float64]:
        """The ten standard parameters ``[XX, XY, XZ, YY, YZ, ZZ, MX, MY, MZ, M]``.

        Inertia about the link frame's origin (kg·m²), first moments ``m·com``
        (kg·m) and mass (kg): the parametrisation in which the dynamics are linear.
        """
        io = self.inertia_about_origin()
        h = self.mass * self.com
        return np.array([io[0, 0], io[0, 1], io[0, 2], io[1, 1], io[1, 2], io[2, 2], *h, self.mass])

    @classmethod
    def from_standard_parameters(cls, params: ArrayLike, name: str = "") -> Link:
        """Build a link from its ten standard parameters (inverse of :meth:`standard_parameters`).

        Raises
        ------
        ParameterError
            If the parameters describe no physical rigid body (mass <= 0, or an
            inertia about the centre of mass that is not positive semi-definite).
        """
        p = as_finite_array(params, "params", (10,), "Link.from_standard_parameters")
        mass = p[9]
        if mass <= 0:
            raise ParameterError(
                f"The mass M of link {name!r} must be positive. Got {mass!r} kg instead."
            )
        c = p[6:9] / mass
        io = np.array([[p[0], p[1], p[2]], [p[1], p[3], p[4]], [p[2], p[4], p[5]]])
        ic = io - mass * (float(c @ c) * np.eye(3) - np.outer(c, c))
        return cls(mass, c, ic, name)


def _cylinder(mass: float, radius: float, length: float, axis: int) -> NDArray[np.float64]:
    """Inertia of a solid cylinder about its centre, its symmetry axis along ``axis``."""
    transverse = mass * (3 * radius**2 + length**2) / 12
    inertia = np.full(3, transverse)
    inertia[axis] = mass * radius**2 / 2
    return np.diag(inertia)


def default_links(
    masses: ArrayLike = TABLE1_MASSES,
    lengths: ArrayLike = TABLE1_LENGTHS,
    radii: ArrayLike = (0.15, 0.05, 0.025),
    base_height: float = 0.245,
) -> tuple[Link, Link, Link]:
    """The links of the paper's arm under rplik's stated inertial assumptions.

    The paper gives masses and lengths only (Table 1). rplik assumes:

    * link 1, the base turntable, is a solid disc (radius ``radii[0]``,
      thickness ``lengths[0]``) centred on the vertical joint-1 axis and resting
      on the floor, i.e. its centre at height ``lengths[0]/2``;
    * link 2, the vertical carriage, is a solid cylinder (radius ``radii[1]``,
      length ``lengths[1]``) on the vertical axis, hanging below its DH frame;
    * link 3, the radial arm, is a solid cylinder (radius ``radii[2]``, length
      ``lengths[2]``) along the joint-3 axis whose far end is the end-effector,
      so its centre of mass lies ``lengths[2]/2`` behind the tip.

    With ``radii[2] = 0`` link 3 is the thin rod of the errata's reference closed
    form. Each link's centre of mass and inertia are expressed in its own
    standard-DH frame (see :class:`rplik.CylindricalManipulator`).

    Parameters
    ----------
    masses : array_like, shape (3,)
        Link masses, kg. Default: Table 1.
    lengths : array_like, shape (3,)
        Link lengths, m. Default: Table 1.
    radii : array_like, shape (3,)
        Radii of the disc and the two cylinders, m (>= 0).
    base_height : float
        Height of DH frame 1 above the floor, m (Table 2: 0.245).

    Returns
    -------
    tuple of Link
        Links 1, 2 and 3.

    Examples
    --------
    >>> links = default_links()
    >>> [round(link.mass, 3) for link in links]
    [36.367, 12.632, 23.735]
    >>> links[2].com.tolist()  # 0.45 m behind the tip, along the arm
    [0.0, 0.0, -0.45]
    """
    m = as_finite_array(masses, "masses", (3,), "default_links")
    length = as_finite_array(lengths, "lengths", (3,), "default_links")
    r = as_finite_array(radii, "radii", (3,), "default_links")
    if np.any(length <= 0) or np.any(r < 0):
        raise ParameterError(
            "The 'lengths' of default_links must be positive and its 'radii' non-negative. "
            f"Got lengths={length.tolist()}, radii={r.tolist()}."
        )
    # DH frame 1: origin on the vertical axis at base_height, z1 vertical.
    base = Link(
        m[0], [0.0, 0.0, length[0] / 2 - base_height], _cylinder(m[0], r[0], length[0], 2), "base"
    )
    # DH frame 2: y2 = -z0 points down; the carriage hangs below the frame origin.
    carriage = Link(
        m[1], [0.0, length[1] / 2, 0.0], _cylinder(m[1], r[1], length[1], 1), "carriage"
    )
    # DH frame 3: origin at the tip, z3 radial outwards; the arm lies behind the tip.
    arm = Link(m[2], [0.0, 0.0, -length[2] / 2], _cylinder(m[2], r[2], length[2], 2), "arm")
    return base, carriage, arm


def links_from_base_parameters(
    links: tuple[Link, Link, Link],
    a: float,
    zzr: float,
    mx3r: float,
    mz3: float,
    m2: float,
    m3: float,
) -> tuple[Link, Link, Link]:
    """The links of an arm whose inertial base parameters are the given ones.

    Link 3's mass and centre of mass and link 2's mass come from the base parameters; link 1's
    axial inertia takes what remains of ``ZZR``; everything else is kept from ``links``.
    Used by :meth:`rplik.manipulator.CylindricalManipulator.with_base_parameters`.

    Parameters
    ----------
    links : tuple of three Link
        The arm's current links.
    a : float
        The geometry's ``a2``, m.
    zzr, mx3r, mz3, m2, m3 : float
        The base parameters ZZR (kg·m²), MX3R, MZ3 (kg·m), M2, M3 (kg).

    Returns
    -------
    tuple of three Link

    Raises
    ------
    ParameterError
        For non-positive masses or a ``ZZR`` that leaves link 1 a negative inertia.

    Examples
    --------
    >>> links = default_links()
    >>> new = links_from_base_parameters(links, 0.0, 10.0, 2.0, 1.0, 30.0, 20.0)
    >>> [round(link.mass, 3) for link in new[1:]]
    [30.0, 20.0]
    """
    base, carriage, arm3 = links
    if m2 <= 0 or m3 <= 0:
        raise ParameterError(
            f"The masses in 'beta' must be positive. Got M2 = {m2!r} kg, M3 = {m3!r} kg."
        )
    mx3 = mx3r - a * m3
    com3 = np.array([mx3 / m3, arm3.com[1], mz3 / m3])
    new_arm3 = Link(m3, com3, arm3.inertia, arm3.name)
    new_carriage = Link(m2, carriage.com, carriage.inertia, carriage.name)
    p2, p3 = new_carriage.standard_parameters(), new_arm3.standard_parameters()
    rest = p2[3] + p3[3] + 2 * a * (p2[6] + p3[6]) + a**2 * (m2 + m3)
    zz1_origin = zzr - rest
    c1 = base.com
    zz1_com = zz1_origin - base.mass * (c1[0] ** 2 + c1[1] ** 2)
    if zz1_com < 0:
        raise ParameterError(
            f"The base parameter ZZR = {zzr:.6g} kg·m² is smaller than the axial inertia "
            f"links 2 and 3 already contribute ({rest:.6g} kg·m²): no physical arm has it."
        )
    inertia1 = base.inertia.copy()
    inertia1[2, 2] = zz1_com
    # Keep the triangle inequality: a flat disc has Ixx = Iyy = Izz / 2.
    inertia1[0, 0] = max(inertia1[0, 0], zz1_com / 2)
    inertia1[1, 1] = max(inertia1[1, 1], zz1_com / 2)
    new_base = Link(base.mass, base.com, inertia1, base.name)
    return (new_base, new_carriage, new_arm3)
