r"""Friction and drive terms of a robot's joints, as regressor columns.

Each term is linear in one parameter per motor. With the reduction matrix ``R`` (motor
positions ``q_m = R q``; identity when the drive terms are on the joints, ``diag(N)`` for
gear ratios ``N``, a coupled wrist adds off-diagonal entries) the joint torques are

.. math::

    \tau_{drive} = R^T \big(F_V \dot q_m + F_C\,\mathrm{sign}(\dot q_m) + F_O
                   + I_A \ddot q_m + F_T \tanh(\dot q_m / v_T) + F_S\,\sigma(\dot q_m)\big)

with ``sigma(x) = 1/(1 + exp(-alpha (x + s))) - 1/(1 + exp(-alpha s))``, the smooth Coulomb
model of Gaz et al. (RA-L 2019) whose shape ``alpha, s`` is given and amplitude ``F_S``
identified (``F_S`` is their ``A``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.special import expit

from rplik.exceptions import ParameterError

__all__ = ["DRIVE_TERMS", "DriveModel"]

#: Drive terms: name -> parameter prefix and unit (per motor).
DRIVE_TERMS: dict[str, tuple[str, str]] = {
    "viscous": ("FV", "N·m·s/rad"),
    "coulomb": ("FC", "N·m"),
    "offset": ("FO", "N·m"),
    "armature": ("IA", "kg·m²"),
    "tanh": ("FT", "N·m"),
    "sigmoid": ("FS", "N·m"),
}


@dataclass(frozen=True, eq=False)
class DriveModel:
    """Which friction/drive terms a robot has and how its motors couple to its joints.

    Parameters
    ----------
    terms : sequence of str
        Terms of :data:`DRIVE_TERMS`, in parameter order.
    n_joints : int
        Number of joints (= motors).
    reduction : array_like, shape (nj, nj), optional
        ``q_m = reduction @ q``. Default: identity.
    tanh_velocity : float or array_like, shape (nj,)
        Velocity scale ``v_T`` of the ``tanh`` term (motor side, rad/s), > 0.
    sigmoid_alpha, sigmoid_shift : array_like, shape (nj,)
        ``alpha`` (s/rad) and ``s`` (rad/s) of the ``sigmoid`` term.

    Examples
    --------
    A coupled wrist: motor 2 turns with joints 1 and 2, so joint 1 feels motor 2's friction.

    >>> import numpy as np
    >>> drive = DriveModel(("viscous",), 2, reduction=[[10.0, 0.0], [10.0, 10.0]])
    >>> drive.parameter_names
    ('FV1', 'FV2')
    >>> drive.torques(np.array([1.0, 2.0]), np.array([[0.1, 0.0]])).tolist()  # R^T (Fv R qd)
    [[30.0, 20.0]]
    """

    terms: tuple[str, ...]
    n_joints: int
    reduction: NDArray[np.float64] | None = None
    tanh_velocity: float | NDArray[np.float64] = 0.01
    sigmoid_alpha: NDArray[np.float64] | None = None
    sigmoid_shift: NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        terms = tuple(self.terms)
        for term in terms:
            if term not in DRIVE_TERMS:
                raise ParameterError(
                    f"Unknown friction/drive term {term!r}; choose from {', '.join(DRIVE_TERMS)}."
                )
        if len(set(terms)) != len(terms):
            raise ParameterError(f"The friction terms {terms!r} repeat a term.")
        nj = self.n_joints
        red = np.eye(nj) if self.reduction is None else np.array(self.reduction, dtype=float)
        if red.shape != (nj, nj) or not np.all(np.isfinite(red)):
            raise ParameterError(
                f"The 'reduction' matrix must be a finite ({nj}, {nj}) array. Got shape {red.shape}."
            )
        if abs(np.linalg.det(red)) < 1e-12:
            raise ParameterError("The 'reduction' matrix must be invertible.")
        vt = np.broadcast_to(np.asarray(self.tanh_velocity, dtype=float), (nj,)).copy()
        if np.any(vt <= 0):
            raise ParameterError(f"The 'tanh_velocity' must be > 0. Got {vt.tolist()}.")
        if "sigmoid" in terms:
            if self.sigmoid_alpha is None or self.sigmoid_shift is None:
                raise ParameterError(
                    "The 'sigmoid' term needs sigmoid_alpha and sigmoid_shift (one per joint)."
                )
            for name in ("sigmoid_alpha", "sigmoid_shift"):
                arr = np.asarray(getattr(self, name), dtype=float)
                if arr.shape != (nj,) or not np.all(np.isfinite(arr)):
                    raise ParameterError(f"The '{name}' must be {nj} finite numbers.")
                object.__setattr__(self, name, arr)
        object.__setattr__(self, "terms", terms)
        object.__setattr__(self, "reduction", red)
        object.__setattr__(self, "tanh_velocity", vt)

    @property
    def parameter_names(self) -> tuple[str, ...]:
        """``FV1 .. FVn, FC1 ...`` in the order of :attr:`terms`."""
        return tuple(
            f"{DRIVE_TERMS[t][0]}{i + 1}" for t in self.terms for i in range(self.n_joints)
        )

    @property
    def n_parameters(self) -> int:
        """Number of drive parameters."""
        return len(self.terms) * self.n_joints

    @property
    def is_identity(self) -> bool:
        """True when the drive terms act on the joints directly."""
        return bool(np.array_equal(self.reduction, np.eye(self.n_joints)))

    def motor_functions(
        self, qd: NDArray[np.float64], qdd: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Per-motor functions ``(n, n_terms, nj)`` that multiply the drive parameters."""
        identity = self.is_identity
        qdm = qd if identity else qd @ self.reduction.T
        # Filled in place, term by term (no list of temporaries to stack).
        out = np.empty((qd.shape[0], len(self.terms), self.n_joints))
        for k, term in enumerate(self.terms):
            if term == "viscous":
                out[:, k] = qdm
            elif term == "coulomb":
                np.sign(qdm, out=out[:, k])
            elif term == "offset":
                out[:, k] = 1.0
            elif term == "armature":
                out[:, k] = qdd if identity else qdd @ self.reduction.T
            elif term == "tanh":
                np.tanh(qdm / self.tanh_velocity, out=out[:, k])
            else:
                a, s = self.sigmoid_alpha, self.sigmoid_shift
                out[:, k] = expit(a * (qdm + s)) - expit(a * s)
        return out

    def regressor(self, qd: NDArray[np.float64], qdd: NDArray[np.float64]) -> NDArray[np.float64]:
        """Drive columns ``(n, nj, n_terms nj)``: joint torques = ``Y_drive @ drive parameters``."""
        phi = self.motor_functions(qd, qdd)  # (n, t, m)
        n, t, m = phi.shape
        # Column (term, motor i) on joint j: R[i, j] phi[term, i].
        y = phi[:, None, :, :] * self.reduction.T[None, :, None, :]
        return y.reshape(n, self.n_joints, t * m)

    def torques(
        self,
        params: NDArray[np.float64],
        qd: NDArray[np.float64],
        qdd: NDArray[np.float64] | None = None,
        include_armature: bool = True,
    ) -> NDArray[np.float64]:
        """Joint torques ``(n, nj)`` of the drive terms for ``params`` (n_terms nj,)."""
        p = np.asarray(params, dtype=float).reshape(len(self.terms), self.n_joints)
        if not include_armature and "armature" in self.terms:
            p = p.copy()
            p[self.terms.index("armature")] = 0.0
        acc = np.zeros_like(qd) if qdd is None else qdd
        phi = self.motor_functions(qd, acc)
        motor = np.einsum("nti,ti->ni", phi, p)
        return motor @ self.reduction

    def friction_one(
        self, params: NDArray[np.float64], qd: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """:meth:`torques` of one velocity ``(nj,)`` without the rotor inertia, **unchecked**.

        The same terms as :meth:`motor_functions`, for a simulator's inner loop (no stacking
        over samples).

        Examples
        --------
        >>> drive = DriveModel(("viscous", "coulomb"), 2, reduction=[[10.0, 0.0], [10.0, 10.0]])
        >>> p, qd = np.array([1.0, 2.0, 0.5, 0.5]), np.array([0.1, -0.3])
        >>> bool(np.allclose(drive.friction_one(p, qd), drive.torques(p, qd[None])[0]))
        True
        """
        p = params.reshape(len(self.terms), self.n_joints)
        qdm = self.reduction @ qd
        motor = np.zeros(self.n_joints)
        for k, term in enumerate(self.terms):
            if term == "viscous":
                motor += p[k] * qdm
            elif term == "coulomb":
                motor += p[k] * np.sign(qdm)
            elif term == "offset":
                motor += p[k]
            elif term == "tanh":
                motor += p[k] * np.tanh(qdm / self.tanh_velocity)
            elif term != "armature":
                a, sh = self.sigmoid_alpha, self.sigmoid_shift
                motor += p[k] * (expit(a * (qdm + sh)) - expit(a * sh))
        return motor @ self.reduction

    def armature_matrix(self, params: NDArray[np.float64]) -> NDArray[np.float64]:
        """``R^T diag(I_A) R`` ``(nj, nj)``, the rotors' share of the inertia matrix."""
        if "armature" not in self.terms:
            return np.zeros((self.n_joints, self.n_joints))
        p = np.asarray(params, dtype=float).reshape(len(self.terms), self.n_joints)
        ia = p[self.terms.index("armature")]
        return self.reduction.T @ np.diag(ia) @ self.reduction


def as_terms(friction: str | Sequence[str]) -> tuple[str, ...]:
    """Friction terms from ``"viscous+coulomb"`` or a sequence of names."""
    if isinstance(friction, str):
        return tuple(t for t in friction.replace(",", "+").split("+") if t) if friction else ()
    return tuple(friction)
