r"""The rigid-body regressor of :mod:`rplik.robots.regressor`, compiled: one sample at a time.

The same Newton-Euler recursion as :func:`rplik.robots.regressor.rigid_regressor` (forward
pass for each body's velocity and acceleration in its own frame, gravity as a base
acceleration; the body's wrench regressor ``f``), written with scalars in one numba kernel
that loops over the samples. The projection differs: where the numpy version carries each
body's wrench regressor to the base frame, the kernel brings the Plücker axis of each joint
that carries the body into the body's frame, ``s' = (R^T (l - o \times g), R^T g)`` for
``s = (l, g)`` in the base frame, and dots it with ``f`` skipping its zeros. The two
therefore check each other, and Pinocchio checks both (``tests/robots``). The numpy version
makes a few hundred ``(n, 3)`` temporaries per joint; here every intermediate is a handful
of floats in cache, and each row of the output (drive columns included) is written once.
``benchmarks/bench_robot.py`` times the engines beside a Python loop over Pinocchio's
``computeJointTorqueRegressor``.

The kernel releases the GIL; :func:`regressor_into` can split the samples over threads,
each a contiguous slice. It is compiled on the first
call (``cache=True``: later processes load it from numba's cache instead) and needs neither
Pinocchio nor any other rigid-body library: it reads only the
:class:`rplik.robots.regressor.Chain` arrays.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
from numba import njit
from numpy.typing import NDArray

from rplik.robots.regressor import Chain

__all__ = ["regressor_into"]


@njit(cache=True, nogil=True, error_model="numpy")
def _regressor_kernel(
    parents: NDArray[np.int64],
    rot0: NDArray[np.float64],
    trans0: NDArray[np.float64],
    axes: NDArray[np.float64],
    revolute: NDArray[np.bool_],
    gravity: NDArray[np.float64],
    q: NDArray[np.float64],
    cos_q: NDArray[np.float64],
    sin_q: NDArray[np.float64],
    qd: NDArray[np.float64],
    qdd: NDArray[np.float64],
    phi: NDArray[np.float64],
    reduction: NDArray[np.float64],
    out: NDArray[np.float64],
    zeroed: bool,
) -> None:
    """Write the ``10 nj`` rigid-body columns, then the drive columns, sample by sample.

    With ``zeroed`` (``out`` holds zeros) the entries that are zero whatever the motion
    (a body no joint ``i`` carries; a motor that does not drive joint ``i``) are skipped.

    ``cos_q``, ``sin_q`` are ``cos q`` and ``sin q``, computed by numpy once per call.
    """
    n, nj = q.shape
    nt, nm = phi.shape[1], phi.shape[2]
    r0 = 10 * nj
    carries = np.zeros((nj, nj), dtype=np.bool_)
    for j in range(nj):
        i = j
        while i >= 0:
            carries[i, j] = True
            i = parents[i]
    r = np.empty((3, 3))  # joint frame in its parent's frame
    p = np.empty(3)
    rw = np.empty((nj, 3, 3))  # joint frames in the base frame
    ow = np.empty((nj, 3))
    mot = np.empty((nj, 12))  # v_O, omega, a_O, alpha of each body, own frame
    plk = np.empty((nj, 6))  # Plücker axis (linear, angular) of each joint, base frame
    f = np.zeros((6, 10))  # body wrench regressor, own frame (force rows, moment rows)
    for k in range(n):
        for j in range(nj):
            u0 = axes[j, 0]
            u1 = axes[j, 1]
            u2 = axes[j, 2]
            if revolute[j]:
                cq = cos_q[k, j]
                sq = sin_q[k, j]
                t = 1.0 - cq
                # Rodrigues: c I + s [u]x + (1 - c) u u^T, then r = rot0 @ that.
                a00 = cq + t * u0 * u0
                a01 = t * u0 * u1 - sq * u2
                a02 = t * u0 * u2 + sq * u1
                a10 = t * u0 * u1 + sq * u2
                a11 = cq + t * u1 * u1
                a12 = t * u1 * u2 - sq * u0
                a20 = t * u0 * u2 - sq * u1
                a21 = t * u1 * u2 + sq * u0
                a22 = cq + t * u2 * u2
                for a in range(3):
                    b0 = rot0[j, a, 0]
                    b1 = rot0[j, a, 1]
                    b2 = rot0[j, a, 2]
                    r[a, 0] = b0 * a00 + b1 * a10 + b2 * a20
                    r[a, 1] = b0 * a01 + b1 * a11 + b2 * a21
                    r[a, 2] = b0 * a02 + b1 * a12 + b2 * a22
                    p[a] = trans0[j, a]
            else:
                for a in range(3):
                    r[a, 0] = rot0[j, a, 0]
                    r[a, 1] = rot0[j, a, 1]
                    r[a, 2] = rot0[j, a, 2]
                    p[a] = trans0[j, a] + q[k, j] * (r[a, 0] * u0 + r[a, 1] * u1 + r[a, 2] * u2)
            parent = parents[j]
            # The parent's motion carried to this origin, in the parent's axes.
            if parent < 0:
                pv0 = pv1 = pv2 = pw0 = pw1 = pw2 = pa0 = pa1 = pa2 = 0.0
                pd0 = -gravity[0]
                pd1 = -gravity[1]
                pd2 = -gravity[2]
            else:
                pw0 = mot[parent, 3]
                pw1 = mot[parent, 4]
                pw2 = mot[parent, 5]
                pa0 = mot[parent, 9]
                pa1 = mot[parent, 10]
                pa2 = mot[parent, 11]
                pv0 = mot[parent, 0] + pw1 * p[2] - pw2 * p[1]
                pv1 = mot[parent, 1] + pw2 * p[0] - pw0 * p[2]
                pv2 = mot[parent, 2] + pw0 * p[1] - pw1 * p[0]
                pd0 = mot[parent, 6] + pa1 * p[2] - pa2 * p[1]
                pd1 = mot[parent, 7] + pa2 * p[0] - pa0 * p[2]
                pd2 = mot[parent, 8] + pa0 * p[1] - pa1 * p[0]
            # Into this frame: x' = r^T x.
            v0 = r[0, 0] * pv0 + r[1, 0] * pv1 + r[2, 0] * pv2
            v1 = r[0, 1] * pv0 + r[1, 1] * pv1 + r[2, 1] * pv2
            v2 = r[0, 2] * pv0 + r[1, 2] * pv1 + r[2, 2] * pv2
            w0 = r[0, 0] * pw0 + r[1, 0] * pw1 + r[2, 0] * pw2
            w1 = r[0, 1] * pw0 + r[1, 1] * pw1 + r[2, 1] * pw2
            w2 = r[0, 2] * pw0 + r[1, 2] * pw1 + r[2, 2] * pw2
            d0 = r[0, 0] * pd0 + r[1, 0] * pd1 + r[2, 0] * pd2
            d1 = r[0, 1] * pd0 + r[1, 1] * pd1 + r[2, 1] * pd2
            d2 = r[0, 2] * pd0 + r[1, 2] * pd1 + r[2, 2] * pd2
            a0 = r[0, 0] * pa0 + r[1, 0] * pa1 + r[2, 0] * pa2
            a1 = r[0, 1] * pa0 + r[1, 1] * pa1 + r[2, 1] * pa2
            a2 = r[0, 2] * pa0 + r[1, 2] * pa1 + r[2, 2] * pa2
            # The joint's own motion: a += S qdd + v x (S qd), v += S qd.
            s0 = qd[k, j] * u0
            s1 = qd[k, j] * u1
            s2 = qd[k, j] * u2
            if revolute[j]:  # S = (0, u)
                d0 += v1 * s2 - v2 * s1
                d1 += v2 * s0 - v0 * s2
                d2 += v0 * s1 - v1 * s0
                a0 += qdd[k, j] * u0 + w1 * s2 - w2 * s1
                a1 += qdd[k, j] * u1 + w2 * s0 - w0 * s2
                a2 += qdd[k, j] * u2 + w0 * s1 - w1 * s0
                w0 += s0
                w1 += s1
                w2 += s2
            else:  # S = (u, 0)
                d0 += qdd[k, j] * u0 + w1 * s2 - w2 * s1
                d1 += qdd[k, j] * u1 + w2 * s0 - w0 * s2
                d2 += qdd[k, j] * u2 + w0 * s1 - w1 * s0
                v0 += s0
                v1 += s1
                v2 += s2
            mot[j, 0] = v0
            mot[j, 1] = v1
            mot[j, 2] = v2
            mot[j, 3] = w0
            mot[j, 4] = w1
            mot[j, 5] = w2
            mot[j, 6] = d0
            mot[j, 7] = d1
            mot[j, 8] = d2
            mot[j, 9] = a0
            mot[j, 10] = a1
            mot[j, 11] = a2
            # Pose in the base frame.
            for a in range(3):
                if parent < 0:
                    rw[j, a, 0] = r[a, 0]
                    rw[j, a, 1] = r[a, 1]
                    rw[j, a, 2] = r[a, 2]
                    ow[j, a] = p[a]
                else:
                    g0 = rw[parent, a, 0]
                    g1 = rw[parent, a, 1]
                    g2 = rw[parent, a, 2]
                    rw[j, a, 0] = g0 * r[0, 0] + g1 * r[1, 0] + g2 * r[2, 0]
                    rw[j, a, 1] = g0 * r[0, 1] + g1 * r[1, 1] + g2 * r[2, 1]
                    rw[j, a, 2] = g0 * r[0, 2] + g1 * r[1, 2] + g2 * r[2, 2]
                    ow[j, a] = ow[parent, a] + g0 * p[0] + g1 * p[1] + g2 * p[2]
            z0 = rw[j, 0, 0] * u0 + rw[j, 0, 1] * u1 + rw[j, 0, 2] * u2
            z1 = rw[j, 1, 0] * u0 + rw[j, 1, 1] * u1 + rw[j, 1, 2] * u2
            z2 = rw[j, 2, 0] * u0 + rw[j, 2, 1] * u1 + rw[j, 2, 2] * u2
            o0 = ow[j, 0]
            o1 = ow[j, 1]
            o2 = ow[j, 2]
            if revolute[j]:
                plk[j, 0] = o1 * z2 - o2 * z1
                plk[j, 1] = o2 * z0 - o0 * z2
                plk[j, 2] = o0 * z1 - o1 * z0
                plk[j, 3] = z0
                plk[j, 4] = z1
                plk[j, 5] = z2
            else:
                plk[j, 0] = z0
                plk[j, 1] = z1
                plk[j, 2] = z2
                plk[j, 3] = 0.0
                plk[j, 4] = 0.0
                plk[j, 5] = 0.0
            # Body wrench regressor about the own origin (see rigid_regressor's docstring):
            # f = m acc + ([alpha]x + [w]x^2) h,  n = I_O alpha + w x I_O w + h x acc,
            # with acc = a_O + w x v_O.
            c0 = d0 + w1 * v2 - w2 * v1
            c1 = d1 + w2 * v0 - w0 * v2
            c2 = d2 + w0 * v1 - w1 * v0
            f[0, 9] = c0
            f[1, 9] = c1
            f[2, 9] = c2
            f[0, 6] = -(w1 * w1 + w2 * w2)
            f[0, 7] = w0 * w1 - a2
            f[0, 8] = w0 * w2 + a1
            f[1, 6] = w0 * w1 + a2
            f[1, 7] = -(w0 * w0 + w2 * w2)
            f[1, 8] = w1 * w2 - a0
            f[2, 6] = w0 * w2 - a1
            f[2, 7] = w1 * w2 + a0
            f[2, 8] = -(w0 * w0 + w1 * w1)
            f[3, 0] = a0
            f[3, 1] = a1 - w0 * w2
            f[3, 2] = a2 + w0 * w1
            f[3, 3] = -w1 * w2
            f[3, 4] = w1 * w1 - w2 * w2
            f[3, 5] = w1 * w2
            f[4, 0] = w0 * w2
            f[4, 1] = a0 + w1 * w2
            f[4, 2] = w2 * w2 - w0 * w0
            f[4, 3] = a1
            f[4, 4] = a2 - w0 * w1
            f[4, 5] = -w0 * w2
            f[5, 0] = -w0 * w1
            f[5, 1] = w0 * w0 - w1 * w1
            f[5, 2] = a0 - w1 * w2
            f[5, 3] = w0 * w1
            f[5, 4] = a1 + w0 * w2
            f[5, 5] = a2
            f[3, 7] = c2
            f[3, 8] = -c1
            f[4, 6] = -c2
            f[4, 8] = c0
            f[5, 6] = c1
            f[5, 7] = -c0
            # Every joint i that carries body j takes its Plücker axis, brought into frame j
            # (s' = (R^T (l - o x g), R^T g) for s = (l, g) in the base frame), dotted with
            # the body's wrench regressor f; the zeros of f are skipped.
            q00, q01, q02 = rw[j, 0, 0], rw[j, 0, 1], rw[j, 0, 2]
            q10, q11, q12 = rw[j, 1, 0], rw[j, 1, 1], rw[j, 1, 2]
            q20, q21, q22 = rw[j, 2, 0], rw[j, 2, 1], rw[j, 2, 2]
            for i in range(nj):
                c = 10 * j
                if carries[i, j]:
                    g0, g1, g2 = plk[i, 3], plk[i, 4], plk[i, 5]
                    m0 = plk[i, 0] - (o1 * g2 - o2 * g1)
                    m1 = plk[i, 1] - (o2 * g0 - o0 * g2)
                    m2 = plk[i, 2] - (o0 * g1 - o1 * g0)
                    l0 = q00 * m0 + q10 * m1 + q20 * m2
                    l1 = q01 * m0 + q11 * m1 + q21 * m2
                    l2 = q02 * m0 + q12 * m1 + q22 * m2
                    h0 = q00 * g0 + q10 * g1 + q20 * g2
                    h1 = q01 * g0 + q11 * g1 + q21 * g2
                    h2 = q02 * g0 + q12 * g1 + q22 * g2
                    for col in range(6):  # no force
                        out[k, i, c + col] = h0 * f[3, col] + h1 * f[4, col] + h2 * f[5, col]
                    for col in range(6, 9):
                        out[k, i, c + col] = (
                            l0 * f[0, col]
                            + l1 * f[1, col]
                            + l2 * f[2, col]
                            + h0 * f[3, col]
                            + h1 * f[4, col]
                            + h2 * f[5, col]
                        )
                    out[k, i, c + 9] = l0 * f[0, 9] + l1 * f[1, 9] + l2 * f[2, 9]  # no moment
                elif not zeroed:
                    for col in range(10):
                        out[k, i, c + col] = 0.0
        # Drive columns, while the sample's rows are in cache: (term t, motor m) on joint i.
        for i in range(nj):
            for mm in range(nm):
                rm = reduction[mm, i]
                if rm != 0.0 or not zeroed:
                    for t in range(nt):
                        out[k, i, r0 + t * nm + mm] = rm * phi[k, t, mm]


def regressor_into(
    chain: Chain,
    q: NDArray[np.float64],
    qd: NDArray[np.float64],
    qdd: NDArray[np.float64],
    motor_functions: NDArray[np.float64],
    reduction: NDArray[np.float64],
    out: NDArray[np.float64],
    threads: int = 1,
    zeroed: bool = False,
) -> NDArray[np.float64]:
    """Write the whole regressor of :meth:`rplik.robots.SerialManipulator.regressor` into ``out``.

    Parameters
    ----------
    chain : Chain
        The robot's kinematic data.
    q, qd, qdd : numpy.ndarray, shape (n, nj)
        Joint positions (rad, m), velocities (rad/s, m/s) and accelerations (rad/s², m/s²),
        finite (the caller checks).
    motor_functions : numpy.ndarray, shape (n, n_terms, nm)
        :meth:`rplik.robots.drive.DriveModel.motor_functions` of the same samples
        (``n_terms`` may be 0).
    reduction : numpy.ndarray, shape (nm, nj)
        Motor positions ``q_m = reduction @ q``.
    out : numpy.ndarray, shape (n, nj, 10 nj + n_terms nm), C-contiguous float64
        Filled in place: ``out[k, i, 10 j + c]`` is the torque (N·m) or force (N) on joint
        ``i`` per unit of parameter :data:`rplik.robots.regressor.LINK_PARAMETER_NAMES`
        ``[c]`` of link ``j`` at sample ``k``, as
        :func:`rplik.robots.regressor.rigid_regressor` returns it; ``out[k, i, 10 nj + t nm
        + m] = reduction[m, i] motor_functions[k, t, m]``, as
        :meth:`rplik.robots.drive.DriveModel.regressor` returns it.
    threads : int
        Threads that share the samples (the kernel releases the GIL), each a contiguous
        slice; every sample is computed the same way whatever the count, so the result does
        not depend on it. Default 1: on the shared 2-core development machine two threads
        were no faster than one (``benchmarks/bench_robot.py`` times both).
    zeroed : bool
        True when ``out`` holds zeros already (``numpy.zeros``): the entries that are zero
        whatever the motion are then not written (fewer stores; the operating system hands
        out zeroed pages anyway).

    Returns
    -------
    numpy.ndarray
        ``out``.
    """
    n, nj = q.shape
    _, nt, nm = motor_functions.shape
    if (
        out.shape != (n, nj, 10 * nj + nt * nm)
        or out.dtype != np.float64
        or not out.flags.c_contiguous
        or motor_functions.shape[0] != n
        or reduction.shape != (nm, nj)
    ):
        raise ValueError(
            f"regressor_into needs a C-contiguous float64 out of shape ({n}, {nj}, "
            f"{10 * nj + nt * nm}), motor functions of {n} samples and a ({nm}, {nj}) reduction."
        )
    n_threads = min(int(threads), max(n, 1))
    if n_threads < 1:
        raise ValueError(f"The 'threads' argument of regressor_into must be >= 1. Got {threads}.")
    f64 = np.float64
    model = (
        np.asarray(chain.parents, dtype=np.int64),
        np.ascontiguousarray(chain.rotations, dtype=f64),
        np.ascontiguousarray(chain.translations, dtype=f64),
        np.ascontiguousarray(chain.axes, dtype=f64),
        np.ascontiguousarray(chain.revolute, dtype=np.bool_),
        np.ascontiguousarray(chain.gravity, dtype=f64),
    )
    qq = np.ascontiguousarray(q, dtype=f64)
    samples = (
        qq,
        np.cos(qq),
        np.sin(qq),
        np.ascontiguousarray(qd, dtype=f64),
        np.ascontiguousarray(qdd, dtype=f64),
        np.ascontiguousarray(motor_functions, dtype=f64),
    )
    red = np.ascontiguousarray(reduction, dtype=f64)

    def run(k0: int, k1: int) -> None:  # slices of the first axis stay C-contiguous
        _regressor_kernel(*model, *(a[k0:k1] for a in samples), red, out[k0:k1], bool(zeroed))

    if n_threads == 1:
        run(0, n)
    else:
        edges = np.linspace(0, n, n_threads + 1).round().astype(int).tolist()
        with ThreadPoolExecutor(n_threads) as pool:
            list(pool.map(run, edges[:-1], edges[1:]))
    return out
