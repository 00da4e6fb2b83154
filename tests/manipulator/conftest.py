"""Random physical links for the dynamics tests."""

from __future__ import annotations

import numpy as np

from rplik.manipulator import CylindricalManipulator, Link


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random rotation matrix (QR of a Gaussian matrix, sign-fixed)."""
    qmat, rmat = np.linalg.qr(rng.normal(size=(3, 3)))
    qmat = qmat * np.sign(np.diag(rmat))
    if np.linalg.det(qmat) < 0:
        qmat[:, 0] = -qmat[:, 0]
    return qmat


def random_link(rng: np.random.Generator, name: str) -> Link:
    """A physically valid link: principal moments built from non-negative second moments."""
    mass = rng.uniform(0.5, 40.0)
    second = rng.uniform(0.0, 0.3, size=3) * mass  # sum m x², m y², m z²
    moments = np.array([second[1] + second[2], second[0] + second[2], second[0] + second[1]])
    rot = random_rotation(rng)
    inertia = rot @ np.diag(moments) @ rot.T
    return Link(mass, rng.uniform(-0.4, 0.4, size=3), inertia, name)


def random_arm(
    rng: np.random.Generator, geometry: str, friction: bool = False
) -> CylindricalManipulator:
    links = tuple(random_link(rng, f"link{i}") for i in (1, 2, 3))
    kwargs = {}
    if friction:
        kwargs = {
            "viscous_friction": rng.uniform(0, 5, size=3),
            "coulomb_friction": rng.uniform(0, 3, size=3),
        }
    return CylindricalManipulator(geometry=geometry, links=links, g=rng.uniform(1, 12), **kwargs)


def random_states(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    q = rng.uniform([-3, 0, 0], [3, 0.79, 0.9], size=(n, 3))
    qd = rng.uniform(-2, 2, size=(n, 3))
    qdd = rng.uniform(-5, 5, size=(n, 3))
    return q, qd, qdd
