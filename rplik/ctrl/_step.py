"""The compiled per-sample arithmetic of the sampled controllers of :mod:`rplik.ctrl.adaptive`.

Each law these kernels apply is its owner's plain function compiled by
:func:`rplik._jit.law_kernel`, never a copy: the drive train
(:func:`rplik.drives.drivetrain.drive_effort`), the feedforward's fixed point
(:func:`rplik.ctrl.feedforward.motor_torque_law`) and the base regressor
(:func:`rplik.manipulator.dynamics.base_regressor_entries`, ``friction_entries``). What is
left here is bookkeeping: loops over the joints, a regressor's sparse fill, the products
``H x``, ``H P Hᵀ`` and ``Y_ref θ`` of the controller's estimate. Every kernel takes
C-contiguous float64 arrays and writes its results into arrays its caller allocates, so each
compiles once (one signature) and is called once per sample.
"""

from __future__ import annotations

import numpy as np

from rplik._jit import law_kernel
from rplik.ctrl.feedforward import motor_torque_law
from rplik.drives.drivetrain import drive_effort
from rplik.manipulator.dynamics import BASE_ENTRY_INDEX, base_regressor_entries, friction_entries

__all__: list[str] = []

_drive_effort = law_kernel(drive_effort)
_motor_torque = law_kernel(motor_torque_law)
_base_entries = law_kernel(base_regressor_entries)
_friction_entries = law_kernel(friction_entries)
_ROWS = np.array([i for i, _ in BASE_ENTRY_INDEX])
_COLS = np.array([j for _, j in BASE_ENTRY_INDEX])


@law_kernel
def fill_entries(entries, qd, out):  # type: ignore[no-untyped-def]
    """``out`` (3, 11) = the rigid-body ``entries`` at their places and the friction of ``qd``."""
    out[:, :] = 0.0
    for m in range(_ROWS.size):
        out[_ROWS[m], _COLS[m]] = entries[m]
    for j in range(3):
        viscous, coulomb = _friction_entries(qd[j])
        out[j, 5 + j] = viscous
        out[j, 8 + j] = coulomb


@law_kernel
def base_regressor_into(q, qd, qdd, d3_offset, g, out):  # type: ignore[no-untyped-def]
    """The base regressor ``Y_b(q, q̇, q̈)`` (3, 11) of one sample into ``out``."""
    r = q[2] + d3_offset
    fill_entries(_base_entries(r, qd[0], qd[2], qdd[0], qdd[1], qdd[2], g), qd, out)


@law_kernel
def observe(qf, vf, af, uf, x, P, sigma2, table, d3_offset, g, H, vec):  # type: ignore[no-untyped-def]
    """One sample of the indirect law's estimator input.

    ``H`` (3, 11) ← ``Y_b(q_f, q̇_f, q̈_f)``; ``vec`` (5, 3): row 0 the efforts
    ``τ̂ = drive_effort(T_f, q̇_f, q̈_f)``, row 1 the innovation ``τ̂ - H x``, rows 2-4 its
    covariance for the detector ``S = D^½ (I + H P Hᵀ) D^½``, ``D = diag(sigma2)``. ``table``
    is :meth:`rplik.ctrl.JointDrives.law_table`.
    """
    base_regressor_into(qf, vf, af, d3_offset, g, H)
    n = x.shape[0]
    for j in range(3):
        tau = _drive_effort(
            uf[j], vf[j], af[j], table[0, j], table[1, j], table[2, j], table[3, j],
            table[4, j], table[5, j],
        )  # fmt: skip
        hx = 0.0
        for i in range(n):
            hx += H[j, i] * x[i]
        vec[0, j] = tau
        vec[1, j] = tau - hx
    hp = np.empty((3, n))
    for j in range(3):
        for c in range(n):
            acc = 0.0
            for i in range(n):
                acc += H[j, i] * P[i, c]
            hp[j, c] = acc
    for j in range(3):
        for m in range(3):
            acc = 0.0
            for c in range(n):
                acc += hp[j, c] * H[m, c]
            eye = 1.0 if j == m else 0.0
            vec[2 + j, m] = (eye + acc) * (np.sqrt(sigma2[j]) * np.sqrt(sigma2[m]))


@law_kernel
def feedforward(y_ref, k, theta, qd_d, qdd_d, table, out):  # type: ignore[no-untyped-def]
    """Motor torques ``out`` (3,) of the feedforward ``Y_ref[k] θ`` at reference sample ``k``."""
    for j in range(3):
        tau = 0.0
        for i in range(theta.shape[0]):
            tau += y_ref[k, j, i] * theta[i]
        out[j] = motor_torque(tau, qd_d[k, j], qdd_d[k, j], table, j)


@law_kernel
def motor_torque(tau, qd, qdd, table, j):  # type: ignore[no-untyped-def]
    """:func:`rplik.ctrl.feedforward.motor_torque_law` of joint ``j`` (``table``'s column)."""
    return _motor_torque(
        tau, qd, qdd, table[0, j], table[1, j], table[2, j], table[3, j], table[4, j], table[5, j]
    )
