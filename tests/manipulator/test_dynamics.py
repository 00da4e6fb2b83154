"""Physical laws of the dynamic model, the regressor identities and the paper's torques."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from rplik.exceptions import ParameterError, RplikError, RplikWarning, ShapeError
from rplik.manipulator import CylindricalManipulator, Link, default_links

from .conftest import random_arm, random_states

GEOMETRIES = ("paper", "table2")


@pytest.mark.parametrize("geometry", GEOMETRIES)
@settings(max_examples=100, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_inertia_is_symmetric_positive_definite(geometry: str, seed: int) -> None:
    rng = np.random.default_rng(seed)
    arm = random_arm(rng, geometry)
    q, _, _ = random_states(rng, 5)
    m = arm.inertia(q)
    np.testing.assert_array_equal(m, np.swapaxes(m, 1, 2))
    assert np.all(np.linalg.eigvalsh(m) > 0)


@pytest.mark.parametrize("geometry", GEOMETRIES)
def test_mdot_minus_2c_is_skew_symmetric(geometry: str, rng: np.random.Generator) -> None:
    arm = random_arm(rng, geometry)
    q, qd, _ = random_states(rng, 20)
    h = 1e-6
    mdot = (arm.inertia(q + h * qd) - arm.inertia(q - h * qd)) / (2 * h)
    n = mdot - 2 * arm.coriolis(q, qd)
    np.testing.assert_allclose(n, -np.swapaxes(n, 1, 2), atol=1e-6)
    # and the skew form is not trivially zero
    assert np.abs(n).max() > 1e-3


def test_inertia_structure_of_the_errata(rng: np.random.Generator) -> None:
    arm = random_arm(rng, "paper")
    q, _, _ = random_states(rng, 10)
    m = arm.inertia(q)
    _m1, m2, m3 = arm.masses
    np.testing.assert_array_equal(m[:, 0, 1], 0)
    np.testing.assert_array_equal(m[:, 1, 2], 0)
    np.testing.assert_allclose(m[:, 1, 1], m2 + m3)
    np.testing.assert_allclose(m[:, 2, 2], m3)
    np.testing.assert_allclose(m[:, 0, 2], m3 * arm.links[2].com[0])
    # M does not depend on theta1 or d2
    shifted = q + np.array([1.3, 0.2, 0.0])
    np.testing.assert_allclose(arm.inertia(shifted), m, rtol=1e-14)
    np.testing.assert_allclose(arm.gravity(q), np.tile([0, (m2 + m3) * arm.g, 0], (10, 1)))


def test_thin_rod_arm_matches_the_errata_closed_form(rng: np.random.Generator) -> None:
    """The reference closed form of paper-errata.md (link 3 a thin rod of length l3)."""
    arm = CylindricalManipulator(links=default_links(radii=(0.15, 0.05, 0.0)))
    _m1, m2, m3 = arm.masses
    l3 = 0.90
    j1 = arm.links[0].inertia[2, 2]  # base: axial inertia about z1
    j2 = arm.links[1].inertia[1, 1]  # carriage: y2 is the vertical axis
    q, qd, qdd = random_states(rng, 50)
    rho = q[:, 2] + 0.35 - l3 / 2
    expected = np.column_stack(
        [
            (j1 + j2 + m3 * l3**2 / 12 + m3 * rho**2) * qdd[:, 0]
            + 2 * m3 * rho * qd[:, 0] * qd[:, 2],
            (m2 + m3) * (qdd[:, 1] + arm.g),
            m3 * qdd[:, 2] - m3 * rho * qd[:, 0] ** 2,
        ]
    )
    np.testing.assert_allclose(arm.inverse_dynamics(q, qd, qdd), expected, rtol=1e-12)


@pytest.mark.parametrize("geometry", GEOMETRIES)
def test_forward_and_inverse_dynamics_are_inverses(geometry: str, rng: np.random.Generator) -> None:
    arm = random_arm(rng, geometry, friction=True)
    q, qd, qdd = random_states(rng, 30)
    tau = arm.inverse_dynamics(q, qd, qdd)
    np.testing.assert_allclose(arm.forward_dynamics(q, qd, tau), qdd, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("geometry", GEOMETRIES)
def test_energy_is_conserved_without_gravity_friction_or_torque(
    geometry: str, rng: np.random.Generator
) -> None:
    arm = random_arm(rng, geometry).replace(g=0.0)

    def rhs(_t: float, x: np.ndarray) -> np.ndarray:
        return np.concatenate([x[3:], arm.forward_dynamics(x[:3], x[3:], np.zeros(3))])

    x0 = np.array([0.1, 0.3, 0.4, 1.5, 0.05, 0.3])
    sol = solve_ivp(
        rhs,
        (0.0, 2.0),
        x0,
        method="DOP853",
        rtol=1e-11,
        atol=1e-12,
        dense_output=False,
        t_eval=np.linspace(0, 2, 200),
    )
    energy = arm.energy(sol.y[:3].T, sol.y[3:].T)
    assert np.ptp(energy) / energy[0] < 1e-8
    # the motion is not trivial: the arm slid and turned
    assert np.ptp(sol.y[2]) > 0.1 and np.ptp(sol.y[0]) > 1.0


def test_gravity_does_work_consistently(rng: np.random.Generator) -> None:
    """With gravity but no friction or torque, total energy (kinetic + potential) is conserved."""
    arm = random_arm(rng, "paper")

    def rhs(_t: float, x: np.ndarray) -> np.ndarray:
        return np.concatenate([x[3:], arm.forward_dynamics(x[:3], x[3:], np.zeros(3))])

    sol = solve_ivp(
        rhs,
        (0.0, 0.3),
        [0.0, 0.6, 0.3, 1.0, 0.0, 0.2],
        method="DOP853",
        rtol=1e-11,
        atol=1e-12,
        t_eval=np.linspace(0, 0.3, 50),
    )
    energy = arm.energy(sol.y[:3].T, sol.y[3:].T)
    assert np.ptp(energy) < 1e-7 * np.abs(energy).max()


@pytest.mark.parametrize("geometry", GEOMETRIES)
def test_regressor_identities(geometry: str, rng: np.random.Generator) -> None:
    arm = random_arm(rng, geometry, friction=True)
    q, qd, qdd = random_states(rng, 40)
    tau = arm.inverse_dynamics(q, qd, qdd)
    y = arm.regressor(q, qd, qdd)
    assert y.shape == (40, 3, 36)
    np.testing.assert_allclose(y @ arm.dynamic_parameters, tau, rtol=1e-12, atol=1e-10)
    yb = arm.base_regressor(q, qd, qdd)
    np.testing.assert_allclose(yb @ arm.base_parameters, tau, rtol=1e-12, atol=1e-10)
    # The base regressor spans exactly the column space of the full one.
    np.testing.assert_allclose(yb @ arm.base_map, y, atol=1e-12)


@pytest.mark.parametrize("geometry", GEOMETRIES)
def test_base_parameters_are_exactly_the_identifiable_ones(
    geometry: str, rng: np.random.Generator
) -> None:
    arm = CylindricalManipulator(geometry=geometry)
    q, qd, qdd = random_states(rng, 200)
    full = arm.regressor(q, qd, qdd).reshape(-1, 36)
    base = arm.base_regressor(q, qd, qdd).reshape(-1, 11)
    assert np.linalg.matrix_rank(full) == 11
    assert np.linalg.matrix_rank(base) == 11


@pytest.mark.parametrize("geometry", GEOMETRIES)
def test_with_base_parameters_round_trip(geometry: str, rng: np.random.Generator) -> None:
    arm = CylindricalManipulator(geometry=geometry)
    beta = arm.base_parameters * rng.uniform(0.8, 1.2, size=11) + np.r_[np.zeros(5), np.ones(6)]
    rebuilt = arm.with_base_parameters(beta)
    np.testing.assert_allclose(rebuilt.base_parameters, beta, rtol=1e-12, atol=1e-12)
    q, qd, qdd = random_states(rng, 10)
    np.testing.assert_allclose(
        rebuilt.inverse_dynamics(q, qd, qdd), arm.base_regressor(q, qd, qdd) @ beta, rtol=1e-10
    )


def test_with_base_parameters_refuses_unphysical_values() -> None:
    arm = CylindricalManipulator()
    beta = arm.base_parameters.copy()
    beta[0] = -1.0
    with pytest.raises(ParameterError, match="ZZR"):
        arm.with_base_parameters(beta)
    beta = arm.base_parameters.copy()
    beta[4] = 0.0
    with pytest.raises(ParameterError, match="M3"):
        arm.with_base_parameters(beta)


def test_friction_terms() -> None:
    arm = CylindricalManipulator(viscous_friction=[1.0, 2.0, 3.0], coulomb_friction=[4, 5, 6])
    qd = np.array([0.5, -0.5, 0.0])
    np.testing.assert_allclose(arm.friction(qd), [0.5 + 4, -1.0 - 5, 0.0])
    q = np.array([0.0, 0.2, 0.3])
    no_friction = arm.replace(viscous_friction=np.zeros(3), coulomb_friction=np.zeros(3))
    np.testing.assert_allclose(
        arm.inverse_dynamics(q, qd, np.zeros(3)) - no_friction.inverse_dynamics(q, qd, np.zeros(3)),
        arm.friction(qd),
    )


def test_paper_torques_are_transcribed_as_published() -> None:
    """At theta1 = 0 the paper's tau3 has d3'' coefficient -2 m2 = -25.3 kg (errata point 4)."""
    arm = CylindricalManipulator()
    m1, m2, m3 = arm.masses
    q = np.array([0.0, 0.3, 0.4])
    coeff = arm.paper_torques(q, np.zeros(3), [0, 0, 1.0])[2]
    assert coeff == pytest.approx(-2 * m2)
    assert coeff == pytest.approx(-25.26, abs=0.01)
    # Eq. 18: m3 d2'' + g (m2 + m3)
    assert arm.paper_torques(q, np.zeros(3), [0, 2.0, 0])[1] == pytest.approx(
        2 * m3 + arm.g * (m2 + m3)
    )
    # Eq. 17 at theta1 = 0, only d3' nonzero: -(m1 cos 0) d3'²
    assert arm.paper_torques(q, [0, 0, 0.5], np.zeros(3))[0] == pytest.approx(-m1 * 0.25)


def test_paper_torques_differ_from_the_correct_ones(rng: np.random.Generator) -> None:
    arm = CylindricalManipulator()
    q, qd, qdd = random_states(rng, 100)
    wrong = arm.paper_torques(q, qd, qdd)
    right = arm.inverse_dynamics(q, qd, qdd)
    assert np.abs(wrong - right).max() > 10.0
    # Only gravity on joint 2 agrees (at zero acceleration of d2).
    still = np.zeros((1, 3))
    np.testing.assert_allclose(
        arm.paper_torques(q[:1], still, still)[:, 1],
        arm.inverse_dynamics(q[:1], still, still)[:, 1],
    )


def test_single_and_trajectory_calls_agree(rng: np.random.Generator) -> None:
    arm = random_arm(rng, "table2", friction=True)
    q, qd, qdd = random_states(rng, 4)
    batch = arm.inverse_dynamics(q, qd, qdd)
    for k in range(4):
        np.testing.assert_array_equal(arm.inverse_dynamics(q[k], qd[k], qdd[k]), batch[k])
        np.testing.assert_array_equal(arm.inertia(q[k]), arm.inertia(q)[k])
        np.testing.assert_array_equal(
            arm.regressor(q[k], qd[k], qdd[k]), arm.regressor(q, qd, qdd)[k]
        )


def test_mismatched_shapes_are_refused() -> None:
    arm = CylindricalManipulator()
    with pytest.raises(ShapeError, match="same n"):
        arm.inverse_dynamics(np.zeros((4, 3)), np.zeros((5, 3)), np.zeros((4, 3)))
    with pytest.raises(ShapeError, match="same n"):
        arm.inverse_dynamics(np.zeros(3), np.zeros((1, 3)), np.zeros(3))
    with pytest.raises(ShapeError, match="'qdd'"):
        arm.inverse_dynamics(np.zeros(3), np.zeros(3), np.zeros(2))


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"geometry": "spherical"}, "'geometry'"),
        ({"joint_limits": [[1, 0], [0, 1], [0, 1]]}, "low < high"),
        ({"joint_limits": [[0, 1], [0, 1]]}, "'joint_limits'"),
        ({"joint_limits": [[-1, 1], [0, 1], [-0.5, 1]]}, "radius"),
        ({"g": -9.81}, "'g'"),
        ({"viscous_friction": [1, -1, 0]}, "non-negative"),
        ({"coulomb_friction": [np.nan, 0, 0]}, "finite"),
        ({"links": default_links()[:2]}, "three Link"),
    ],
)
def test_bad_parameters_are_refused(kwargs: dict, fragment: str) -> None:
    with pytest.raises(RplikError, match=fragment) as info:
        CylindricalManipulator(**kwargs)
    assert isinstance(info.value, ValueError)


@pytest.mark.parametrize(
    ("mass", "com", "inertia", "fragment"),
    [
        (0.0, [0, 0, 0], np.eye(3), "'mass'"),
        (1.0, [0, 0], np.eye(3), "'com'"),
        (1.0, [0, 0, 0], [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]], "symmetric"),
        (1.0, [0, 0, 0], np.diag([1.0, 1.0, -0.1]), "positive semi-definite"),
        (1.0, [0, 0, 0], np.diag([1.0, 1.0, 3.0]), "triangle"),
    ],
)
def test_bad_links_are_refused(mass: float, com: list, inertia: object, fragment: str) -> None:
    with pytest.raises(ValueError, match=fragment):
        Link(mass, com, inertia)


def test_link_standard_parameters_round_trip(rng: np.random.Generator) -> None:
    from .conftest import random_link

    link = random_link(rng, "x")
    again = Link.from_standard_parameters(link.standard_parameters(), "x")
    np.testing.assert_allclose(again.com, link.com, rtol=1e-12)
    np.testing.assert_allclose(again.inertia, link.inertia, atol=1e-12)


def test_manipulator_is_immutable() -> None:
    arm = CylindricalManipulator()
    with pytest.raises(AttributeError):
        arm.g = 1.0  # type: ignore[misc]
    with pytest.raises(ValueError):
        arm.joint_limits[0, 0] = 0.0
    assert arm == CylindricalManipulator()
    assert arm != arm.replace(g=9.0)


def test_negative_friction_is_refused_or_zeroed_on_request() -> None:
    arm = CylindricalManipulator(viscous_friction=[1.0, 2.0, 3.0], coulomb_friction=[4, 5, 6])
    beta = arm.base_parameters.copy()
    beta[6], beta[10] = -0.5, -0.02  # FV2, FC3
    with pytest.raises(ParameterError, match=r"FV2 = -0\.5, FC3 = -0\.02.*negative_friction"):
        arm.with_base_parameters(beta)
    with pytest.warns(RplikWarning, match=r"FV2 = -0\.5, FC3 = -0\.02"):
        rebuilt = arm.with_base_parameters(beta, negative_friction="zero")
    np.testing.assert_array_equal(rebuilt.viscous_friction, [1.0, 0.0, 3.0])
    np.testing.assert_array_equal(rebuilt.coulomb_friction, [4.0, 5.0, 0.0])
    expected = beta.copy()
    expected[6] = expected[10] = 0.0
    np.testing.assert_allclose(rebuilt.base_parameters, expected, rtol=1e-12, atol=1e-12)
    assert beta[6] == -0.5  # the caller's array is untouched
    with pytest.raises(ParameterError, match="'negative_friction'"):
        arm.with_base_parameters(beta, negative_friction="clip")


@given(
    q=st.tuples(st.floats(-3.0, 3.0), st.floats(0.05, 0.6), st.floats(0.1, 0.6)),
    qd=st.tuples(*[st.floats(-2.0, 2.0)] * 3),
)
@settings(max_examples=50, deadline=None)
def test_bias_torques_are_the_inverse_dynamics_at_zero_acceleration(q, qd) -> None:  # type: ignore[no-untyped-def]
    arm = CylindricalManipulator(viscous_friction=[1.0, 2.0, 3.0], coulomb_friction=[4, 5, 6])
    np.testing.assert_allclose(
        arm.bias_torques(q, qd), arm.inverse_dynamics(q, qd, np.zeros(3)), rtol=1e-13, atol=1e-12
    )
    with pytest.raises(ShapeError, match="bias_torques"):
        arm.bias_torques(np.zeros((2, 3)), np.zeros(3))
