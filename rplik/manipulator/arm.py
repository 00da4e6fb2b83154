"""The RPP cylindrical manipulator of the RLSPSO paper, as a frozen parameter object."""

from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array, as_trajectory, check_choice, check_positive
from rplik.exceptions import ParameterError, RplikWarning, ShapeError
from rplik.manipulator import dynamics, kinematics
from rplik.manipulator.links import (
    TABLE1_LENGTHS,
    Link,
    default_links,
    links_from_base_parameters,
)
from rplik.manipulator.paper import paper_torques_eq17_19

__all__ = ["DEFAULT_JOINT_LIMITS", "CylindricalManipulator"]

#: Joint limits ``[[low, high], ...]``: theta1 in rad, d2 and d3 in m (Table 1 lengths).
DEFAULT_JOINT_LIMITS = np.array(
    [[-np.pi, np.pi], [0.0, TABLE1_LENGTHS[1]], [0.0, TABLE1_LENGTHS[2]]]
)


def _readonly(arr: NDArray[np.float64]) -> NDArray[np.float64]:
    arr = np.array(arr, dtype=float)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class CylindricalManipulator:
    """The 3-DOF cylindrical (RPP) arm: kinematics and correct rigid-body dynamics.

    A frozen, validated parameter object with no hidden joint state: every
    method is a pure function of the joint values passed to it, and accepts one
    configuration ``(3,)`` or a trajectory ``(n, 3)`` (time first).

    Joint vector ``q = [theta1, d2, d3]``: ``theta1`` (rad) rotates about the
    vertical axis z0, ``d2`` (m) lifts the carriage along z0 against gravity,
    ``d3`` (m) extends the arm radially.

    Parameters
    ----------
    geometry : {"paper", "table2"}
        ``"paper"`` (default): the geometry of the paper's Eq. 4-5 and results
        (``a2 = 0``, 0.35 m offset on joint 3). ``"table2"``: Table 2 as printed
        (``a2 = 0.11`` m, no offset).
    links : tuple of Link
        Mass, centre of mass and inertia of each link in its standard-DH frame.
        Default :func:`rplik.manipulator.default_links`: Table 1 masses and
        lengths under stated shape assumptions (the paper states none).
    joint_limits : array_like, shape (3, 2)
        ``[low, high]`` per joint (rad, m, m). Default ``[-pi, pi]``,
        ``[0, 0.79]``, ``[0, 0.90]``.
    g : float
        Gravitational acceleration along -z0, m/s².
    viscous_friction : array_like, shape (3,)
        Viscous friction coefficients ``Fv`` (N·m·s/rad, N·s/m, N·s/m), >= 0.
    coulomb_friction : array_like, shape (3,)
        Coulomb friction levels ``Fc`` (N·m, N, N), >= 0.

    Notes
    -----
    Equations of motion ``M(q) qdd + C(q, qd) qd + G(q) + Fv qd + Fc sign(qd) = tau``;
    see :mod:`rplik.manipulator.dynamics` for the closed form and the base
    parameters, and ``docs/model.md`` for how it differs from the paper.

    Examples
    --------
    >>> import numpy as np
    >>> arm = CylindricalManipulator()
    >>> (arm.fkine([0.0, 0.2, 0.3]).round(6) + 0.0).tolist()  # + 0.0 drops the sign of -0.0
    [0.0, 0.65, 0.445]
    >>> arm.ikine([-0.65, 0.0, 0.445]).round(6).tolist()  # theta1 = +90 deg
    [1.570796, 0.2, 0.3]
    >>> tau = arm.inverse_dynamics([0, 0.2, 0.3], [0.1, 0, 0.2], [0, 0, 0])
    >>> np.allclose(tau, arm.regressor([0, 0.2, 0.3], [0.1, 0, 0.2], [0, 0, 0])
    ...             @ arm.dynamic_parameters)
    True
    """

    geometry: str = "paper"
    links: tuple[Link, Link, Link] = field(default_factory=default_links)
    joint_limits: NDArray[np.float64] = field(default_factory=lambda: DEFAULT_JOINT_LIMITS)
    g: float = 9.81
    viscous_friction: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    coulomb_friction: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        owner = "CylindricalManipulator"
        geo = kinematics.get_geometry(self.geometry)
        links = tuple(self.links)
        if len(links) != 3 or not all(isinstance(link, Link) for link in links):
            raise ParameterError(
                f"The 'links' parameter of {owner} must be a sequence of three Link objects. "
                f"Got {self.links!r} instead."
            )
        limits = as_finite_array(self.joint_limits, "joint_limits", (3, 2), owner)
        if np.any(limits[:, 0] >= limits[:, 1]):
            raise ParameterError(
                f"The 'joint_limits' parameter of {owner} must have low < high in every row. "
                f"Got {limits.tolist()} instead."
            )
        if limits[2, 0] + geo.d3_offset < 0:
            raise ParameterError(
                f"The joint-3 lower limit of {owner} must keep the arm radius d3 + "
                f"{geo.d3_offset:g} >= 0. Got {limits[2, 0]!r} m instead."
            )
        g = check_positive(self.g, "g", owner, strict=False)
        friction = {}
        for name in ("viscous_friction", "coulomb_friction"):
            value = as_finite_array(getattr(self, name), name, (3,), owner)
            if np.any(value < 0):
                raise ParameterError(
                    f"The '{name}' parameter of {owner} must be non-negative. "
                    f"Got {value.tolist()} instead."
                )
            friction[name] = _readonly(value)
        object.__setattr__(self, "links", links)
        object.__setattr__(self, "joint_limits", _readonly(limits))
        object.__setattr__(self, "g", g)
        for name, value in friction.items():
            object.__setattr__(self, name, value)
        object.__setattr__(self, "_geo", geo)
        pi = np.concatenate(
            [link.standard_parameters() for link in links]
            + [friction["viscous_friction"], friction["coulomb_friction"]]
        )
        object.__setattr__(self, "_pi", _readonly(pi))

    # ------------------------------------------------------------------ basics
    def __eq__(self, other: object) -> bool:
        if not isinstance(other, CylindricalManipulator):
            return NotImplemented
        return (
            self.geometry == other.geometry
            and self.links == other.links
            and np.array_equal(self.joint_limits, other.joint_limits)
            and self.g == other.g
            and np.array_equal(self._pi, other._pi)
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        masses = ", ".join(f"{m:.6g}" for m in self.masses)
        return (
            f"CylindricalManipulator(geometry={self.geometry!r}, masses=[{masses}] kg, "
            f"g={self.g:g}, viscous_friction={self.viscous_friction.tolist()}, "
            f"coulomb_friction={self.coulomb_friction.tolist()})"
        )

    def replace(self, **changes: object) -> CylindricalManipulator:
        """A copy with some parameters changed (the object itself is immutable)."""
        return dataclasses.replace(self, **changes)

    @property
    def n_joints(self) -> int:
        """Number of joints: 3 (:class:`rplik.model_protocol.RobotModel`)."""
        return 3

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Joint names ``("theta1", "d2", "d3")``, base to tip."""
        return ("theta1", "d2", "d3")

    @property
    def joint_kinds(self) -> tuple[str, ...]:
        """``("R", "P", "P")``: a revolute joint (rad) and two prismatic ones (m)."""
        return ("R", "P", "P")

    @property
    def masses(self) -> NDArray[np.float64]:
        """Link masses ``(m1, m2, m3)``, kg."""
        return np.array([link.mass for link in self.links])

    @property
    def a2(self) -> float:
        """DH link length of link 2, m (0 for the paper geometry, 0.11 for Table 2)."""
        return self._geo.a2

    @property
    def d3_offset(self) -> float:
        """Constant offset on joint 3, m (0.35 for the paper geometry, 0 for Table 2)."""
        return self._geo.d3_offset

    @property
    def base_height(self) -> float:
        """Height of DH frame 1 above the base frame, m."""
        return self._geo.base_height

    # -------------------------------------------------------------- kinematics
    def fkine(self, q: ArrayLike) -> NDArray[np.float64]:
        """Tip position(s) ``(3,)`` or ``(n, 3)``, m, of joint values ``q`` (rad, m, m)."""
        qq, single = as_trajectory(q, "q", owner="CylindricalManipulator.fkine")
        return _squeeze(kinematics.fkine(qq, self._geo), single)

    def ikine(self, p: ArrayLike) -> NDArray[np.float64]:
        """Joint values ``[theta1, d2, d3]`` (rad, m, m) reaching tip position(s) ``p``, m.

        Closed form for both geometries; ``theta1`` in ``(-pi, pi]``.

        Raises
        ------
        WorkspaceError
            If a target is outside the workspace or needs a joint beyond its
            limits; the message names the target row and the coordinate.
        """
        pp, single = as_trajectory(p, "p", owner="CylindricalManipulator.ikine")
        return _squeeze(kinematics.ikine(pp, self._geo, self.joint_limits), single)

    def ikine_motion(
        self, p: ArrayLike, pd: ArrayLike, pdd: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Joint positions, velocities and accelerations of a Cartesian tip motion.

        ``q = ikine(p)``, ``qd = J^-1 pd``, ``qdd = J^-1 (pdd - dJ/dt qd)``.

        Parameters
        ----------
        p, pd, pdd : array_like, shape (3,) or (n, 3)
            Tip position (m), velocity (m/s) and acceleration (m/s²).

        Returns
        -------
        q, qd, qdd : numpy.ndarray
            Joint values (rad, m, m) and their first and second time derivatives.

        Raises
        ------
        WorkspaceError
            If a position is outside the workspace.
        """
        (pp, ppd, ppdd), single = _trajectories("ikine_motion", p=p, pd=pd, pdd=pdd)
        q = kinematics.ikine(pp, self._geo, self.joint_limits)
        jac = kinematics.linear_jacobian(q, self._geo)
        qd = np.linalg.solve(jac, ppd[..., None])[..., 0]
        rhs = ppdd - kinematics.jacobian_dot_qd(q, qd, self._geo)
        qdd = np.linalg.solve(jac, rhs[..., None])[..., 0]
        return _squeeze(q, single), _squeeze(qd, single), _squeeze(qdd, single)

    def jacobian(self, q: ArrayLike) -> NDArray[np.float64]:
        """Linear-velocity Jacobian(s) ``(3, 3)`` or ``(n, 3, 3)``: ``p_dot = J q_dot``."""
        qq, single = as_trajectory(q, "q", owner="CylindricalManipulator.jacobian")
        return _squeeze(kinematics.linear_jacobian(qq, self._geo), single)

    def jacobian_dot_qd(self, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
        """The velocity-product term ``dJ/dt qd`` of ``p_ddot = J qdd + dJ/dt qd``, m/s²."""
        (qq, qqd), single = _trajectories("jacobian_dot_qd", q=q, qd=qd)
        return _squeeze(kinematics.jacobian_dot_qd(qq, qqd, self._geo), single)

    def geometric_jacobian(self, q: ArrayLike) -> NDArray[np.float64]:
        """Geometric Jacobian(s) ``(6, 3)`` or ``(n, 6, 3)``: ``[v; omega] = J q_dot``."""
        qq, single = as_trajectory(q, "q", owner="CylindricalManipulator.geometric_jacobian")
        return _squeeze(kinematics.geometric_jacobian(qq, self._geo), single)

    # ---------------------------------------------------------------- dynamics
    def inertia(self, q: ArrayLike) -> NDArray[np.float64]:
        """Joint-space inertia matrix ``M(q)`` ``(3, 3)`` or ``(n, 3, 3)``."""
        qq, single = as_trajectory(q, "q", owner="CylindricalManipulator.inertia")
        return _squeeze(dynamics.inertia(qq, self._pi, self._geo), single)

    def coriolis(self, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
        """Coriolis/centrifugal matrix ``C(q, qd)`` ``(3, 3)`` or ``(n, 3, 3)``.

        Built from the Christoffel symbols of ``M``, so ``dM/dt - 2C`` is skew-symmetric.
        """
        (qq, qqd), single = _trajectories("coriolis", q=q, qd=qd)
        return _squeeze(dynamics.coriolis(qq, qqd, self._pi, self._geo), single)

    def gravity(self, q: ArrayLike) -> NDArray[np.float64]:
        """Gravity vector ``G(q)`` ``(3,)`` or ``(n, 3)``: N·m on joint 1, N on joints 2-3."""
        qq, single = as_trajectory(q, "q", owner="CylindricalManipulator.gravity")
        return _squeeze(dynamics.gravity(qq, self._pi, self.g), single)

    def friction(self, qd: ArrayLike) -> NDArray[np.float64]:
        """Joint friction ``Fv qd + Fc sign(qd)`` ``(3,)`` or ``(n, 3)``."""
        qqd, single = as_trajectory(qd, "qd", owner="CylindricalManipulator.friction")
        return _squeeze(dynamics.friction(qqd, self._pi), single)

    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Joint torque/forces ``tau = M qdd + C qd + G + friction`` (N·m, N, N)."""
        (qq, qqd, qqdd), single = _trajectories("inverse_dynamics", q=q, qd=qd, qdd=qdd)
        tau = self._inverse_dynamics(qq, qqd, qqdd)
        return _squeeze(tau, single)

    def bias_torques(self, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
        """``C(q, qd) qd + G(q) + friction(qd)``, the inverse dynamics at zero acceleration.

        The same as ``inverse_dynamics(q, qd, 0)`` without forming ``M`` (a simulator calls
        it at every step).

        Parameters
        ----------
        q, qd : array_like, shape (3,) or (n, 3)
            Joint positions (rad, m, m) and velocities (rad/s, m/s, m/s).

        Returns
        -------
        numpy.ndarray
            Joint torque/forces (N·m, N, N), shape of ``q``.

        Examples
        --------
        >>> arm = CylindricalManipulator()
        >>> q, qd = [0.1, 0.3, 0.4], [0.2, -0.1, 0.05]
        >>> bool(np.allclose(arm.bias_torques(q, qd), arm.inverse_dynamics(q, qd, [0, 0, 0])))
        True
        """
        (qq, qqd), single = _trajectories("bias_torques", q=q, qd=qd)
        return _squeeze(self._bias_torques(qq, qqd), single)

    def _bias_torques(self, q, qd):  # type: ignore[no-untyped-def]
        return dynamics.bias(q, qd, self._pi, self._geo, self.g)

    def inertia_and_bias(
        self, q: NDArray[np.float64], qd: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``M(q)`` ``(n, 3, 3)`` and :meth:`bias_torques` ``(n, 3)``, **unchecked**.

        The entry for a simulator's inner loop: ``q`` and ``qd`` must be float arrays of
        shape ``(n, 3)`` (rad, m, m; /s); nothing is validated or converted. Everyone else
        calls :meth:`inertia` and :meth:`bias_torques`, which check their arguments.

        Examples
        --------
        >>> arm = CylindricalManipulator()
        >>> q, qd = np.array([[0.1, 0.3, 0.4]]), np.array([[0.2, -0.1, 0.05]])
        >>> m, h = arm.inertia_and_bias(q, qd)
        >>> bool(np.allclose(m[0], arm.inertia(q[0])) and np.allclose(h, arm.bias_torques(q, qd)))
        True
        """
        return dynamics.inertia(q, self._pi, self._geo), self._bias_torques(q, qd)

    def packed_parameters(self) -> NDArray[np.float64]:
        """The numbers of the inertia and bias laws ``(13,)``, for a compiled loop.

        :func:`rplik.manipulator.dynamics.packed_parameters` of this arm (base parameters,
        joint-3 offset, ``g``, friction; order ``dynamics.PACKED_NAMES``).
        """
        return dynamics.packed_parameters(self._pi, self._geo, self.g)

    def _inverse_dynamics(self, q, qd, qdd):  # type: ignore[no-untyped-def]
        m = dynamics.inertia(q, self._pi, self._geo)
        return np.einsum("nij,nj->ni", m, qdd) + self._bias_torques(q, qd)

    def forward_dynamics(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> NDArray[np.float64]:
        """Joint accelerations ``qdd = M^-1 (tau - C qd - G - friction)`` (rad/s², m/s²)."""
        (qq, qqd, tt), single = _trajectories("forward_dynamics", q=q, qd=qd, tau=tau)
        rhs = tt - self._inverse_dynamics(qq, qqd, np.zeros_like(qq))
        m = dynamics.inertia(qq, self._pi, self._geo)
        return _squeeze(np.linalg.solve(m, rhs[..., None])[..., 0], single)

    def energy(self, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
        """Total mechanical energy ``qd' M qd / 2 + (m2 + m3) g d2``, J (zero at d2 = 0)."""
        (qq, qqd), single = _trajectories("energy", q=q, qd=qd)
        m = dynamics.inertia(qq, self._pi, self._geo)
        kinetic = 0.5 * np.einsum("ni,nij,nj->n", qqd, m, qqd)
        potential = dynamics.gravity(qq, self._pi, self.g)[:, 1] * qq[:, 1]
        total = kinetic + potential
        return total[0] if single else total

    # ------------------------------------------------------- linear parameters
    @property
    def parameter_names(self) -> tuple[str, ...]:
        """Names of :attr:`dynamic_parameters` (36)."""
        return dynamics.PARAMETER_NAMES

    @property
    def link_parameter_names(self) -> tuple[str, ...]:
        """Names of the 30 link parameters ``XX1 .. M3`` (the first 30 of :attr:`parameter_names`)."""
        return dynamics.PARAMETER_NAMES[:30]

    @property
    def drive_parameter_names(self) -> tuple[str, ...]:
        """Names of the friction columns ``FV1-3, FC1-3`` (the last 6 of :attr:`parameter_names`)."""
        return dynamics.PARAMETER_NAMES[30:]

    @property
    def dynamic_parameters(self) -> NDArray[np.float64]:
        """Full parameter vector ``(36,)``: 10 standard parameters per link, then Fv, Fc."""
        return self._pi

    def regressor(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Regressor ``Y`` ``(3, 36)`` or ``(n, 3, 36)``: ``inverse_dynamics = Y @ dynamic_parameters``."""
        (qq, qqd, qqdd), single = _trajectories("regressor", q=q, qd=qd, qdd=qdd)
        return _squeeze(dynamics.regressor(qq, qqd, qqdd, self._geo, self.g), single)

    @property
    def base_parameter_names(self) -> tuple[str, ...]:
        """Names of :attr:`base_parameters` (11)."""
        return dynamics.BASE_PARAMETER_NAMES

    @property
    def base_map(self) -> NDArray[np.float64]:
        """Matrix ``K`` ``(11, 36)``: ``base_parameters = K @ dynamic_parameters``."""
        return dynamics.base_map(self._geo)

    @property
    def base_parameters(self) -> NDArray[np.float64]:
        """The 11 identifiable parameters: ZZR, MX3R, MZ3, M2, M3, FV1-3, FC1-3."""
        return self.base_map @ self._pi

    def base_regressor(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Base regressor ``(3, 11)`` or ``(n, 3, 11)``: ``inverse_dynamics = Y_b @ base_parameters``."""
        (qq, qqd, qqdd), single = _trajectories("base_regressor", q=q, qd=qd, qdd=qdd)
        return _squeeze(dynamics.base_regressor(qq, qqd, qqdd, self._geo, self.g), single)

    def with_base_parameters(
        self, beta: ArrayLike, *, negative_friction: str = "raise"
    ) -> CylindricalManipulator:
        """A manipulator whose base parameters are ``beta`` (e.g. identified ones).

        Link 3's mass and centre of mass, link 2's mass and the friction come
        from ``beta``; link 1's axial inertia takes what remains of ``ZZR`` (the
        base parameters cannot tell links 1-3 apart there). Everything that does
        not enter the dynamics is kept.

        Parameters
        ----------
        beta : array_like, shape (11,)
            ``ZZR, MX3R, MZ3, M2, M3, FV1-3, FC1-3`` (SI units).
        negative_friction : {"raise", "zero"}, default "raise"
            What to do with a negative friction coefficient, which no physical arm has but an
            estimate of a coefficient that is zero within its uncertainty often is. ``"raise"``
            refuses it; ``"zero"`` sets it to zero and says so with an :class:`RplikWarning`.
            Only choose ``"zero"`` after checking that the estimate is insignificant (e.g. its
            relative standard deviation).

        Returns
        -------
        CylindricalManipulator

        Raises
        ------
        ParameterError
            If ``beta`` describes no physical arm (non-positive masses, negative
            friction unless ``negative_friction="zero"``, or a remainder of ``ZZR`` that makes
            link 1's inertia negative).

        Examples
        --------
        >>> import warnings
        >>> arm = CylindricalManipulator()
        >>> beta = arm.base_parameters.copy()
        >>> beta[10] = -0.02  # FC3 estimated slightly below zero
        >>> with warnings.catch_warnings(record=True) as caught:
        ...     warnings.simplefilter("always")
        ...     rebuilt = arm.with_base_parameters(beta, negative_friction="zero")
        >>> rebuilt.coulomb_friction.tolist(), str(caught[0].message)
        ([0.0, 0.0, 0.0], 'Negative friction set to zero: FC3 = -0.02.')
        """
        owner = "CylindricalManipulator.with_base_parameters"
        check_choice(negative_friction, "negative_friction", ("raise", "zero"), owner)
        b = as_finite_array(beta, "beta", (11,), owner)
        zzr, mx3r, mz3, m2, m3 = b[:5]
        fv, fc = b[5:8].copy(), b[8:11].copy()
        names = self.base_parameter_names[5:11]
        negative = [(names[k], v) for k, v in enumerate(np.r_[fv, fc]) if v < 0]
        if negative:
            listed = ", ".join(f"{n} = {v:.6g}" for n, v in negative)
            if negative_friction == "raise":
                raise ParameterError(
                    f"The friction in 'beta' must be non-negative. Got {listed}. If these are "
                    "zero within their uncertainty, pass negative_friction='zero'."
                )
            warnings.warn(f"Negative friction set to zero: {listed}.", RplikWarning, stacklevel=2)
            fv, fc = np.maximum(fv, 0.0), np.maximum(fc, 0.0)
        links = links_from_base_parameters(self.links, self.a2, zzr, mx3r, mz3, m2, m3)
        return self.replace(
            links=links,
            viscous_friction=fv,
            coulomb_friction=fc,
        )

    # ------------------------------------------------------------ the paper's
    def paper_torques(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, i3: float | None = None
    ) -> NDArray[np.float64]:
        """The torques of the paper's Eq. 17-19 exactly as published. **They are wrong.**

        Kept only so that the reproduction can show them beside the correct
        :meth:`inverse_dynamics`. They depend on ``theta1``, are dimensionally
        inconsistent and imply a mass matrix that is not positive definite
        (``docs/paper-errata.md``). Never use them for control.

        Parameters
        ----------
        q, qd, qdd : array_like, shape (3,) or (n, 3)
            Joint positions, velocities, accelerations.
        i3 : float, optional
            The paper's undefined ``I3``, kg·m². Default: link 3's inertia about
            the vertical axis through its centre of mass.
        """
        (qq, qqd, qqdd), single = _trajectories("paper_torques", q=q, qd=qd, qdd=qdd)
        if i3 is None:
            i3 = float(self.links[2].inertia[1, 1])
        masses = tuple(float(m) for m in self.masses)
        tau = paper_torques_eq17_19(qq, qqd, qqdd, masses, float(i3), self.g)  # type: ignore[arg-type]
        return _squeeze(tau, single)


def _squeeze(arr: NDArray[np.float64], single: bool) -> NDArray[np.float64]:
    return arr[0] if single else arr


def _trajectories(method: str, **arrays: ArrayLike) -> tuple[list[NDArray[np.float64]], bool]:
    owner = f"CylindricalManipulator.{method}"
    converted = [as_trajectory(value, name, owner=owner) for name, value in arrays.items()]
    shapes = {arr.shape for arr, _ in converted}
    singles = {single for _, single in converted}
    if len(shapes) != 1 or len(singles) != 1:
        described = ", ".join(f"{name} {np.shape(value)}" for name, value in arrays.items())
        raise ShapeError(
            f"The arguments of {owner} must all be (3,) or all be (n, 3) with the same n. "
            f"Got {described}."
        )
    return [arr for arr, _ in converted], singles.pop()
