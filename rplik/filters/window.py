"""Exact sliding-window least squares: MATLAB ``recursiveLS`` with ``History='Finite'``.

After each sample the estimate is the ordinary least-squares solution over the last ``L``
samples, exactly (not the exponentially weighted approximation of ``lam = 1 - 1/L``). The data
of the window are kept in a ring buffer, and the window's triangular factor ``R`` (``Rᵀ R =
Σ h hᵀ``) with ``d`` (``R x = d``) is updated, not the covariance:

- the newest sample enters by Givens rotations (orthogonal, backward stable);
- the oldest leaves by hyperbolic rotations (a Cholesky downdate, Alexander, Pan & Plemmons,
  1988), applied after the update so that the factor being downdated is the larger one;
- every ``L`` samples, whenever a downdate would be ill-conditioned (``1 - (h_i/R_ii)² <
  1/2``: the leaving sample holds half the information along a direction or more), and while
  the window's residual is large against its conditioning (a parameter step inside the window,
  where a downdate errs like the normal equations, ``ε κ² ρ / ‖H‖``: ``_MAX_RESIDUAL``), the
  factor is rebuilt from the buffer by Givens rotations alone, so rounding errors of the
  downdates cannot accumulate over a long run (the cost, ``O(L M²)`` every ``L`` samples, is
  ``O(M²)`` per sample, like the update itself; ``O(L M²)`` per sample while a step sits in
  the window).

``x`` solves ``R x = d`` (``O(M²)``); ``P = (Rᵀ R)⁻¹`` is formed once per ``update`` or run,
or per sample with ``store_covariance``. Until the window's regressors have full column rank
(at least ``M`` samples spanning every direction) the least-squares solution is not unique: ``x``
then keeps its last unique value (``x0`` at the start) and ``P`` is infinite.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from rplik._validation import check_int
from rplik.exceptions import ParameterError
from rplik.filters._kernels.frame import store_matrix
from rplik.filters._params import HyperParameter
from rplik.filters._recursive import RecursiveEstimator
from rplik.filters._srif import rotate_in
from rplik.filters.base import Layout

__all__ = ["SlidingWindowLS", "window_run"]

_JIT = {"cache": True, "error_model": "numpy", "nogil": True}

#: A downdate that would keep less than this fraction of a pivot's square, ``1 - (h_i/R_ii)²``,
#: is replaced by a rebuild: the hyperbolic rotation's rounding error grows like ``1/c`` with
#: ``c² = 1 - (h_i/R_ii)²``, and an error made while a sample dominates survives in ``R`` until
#: the next rebuild. So a sample that holds half or more of the information along a direction
#: leaves by a rebuild (``c > 0.7``). With ``L`` well above ``M`` that is rare; with ``L ≈ M``
#: it is most steps (a rebuild is ``O(L M²)``, here ``O(M³)``).
_MIN_DOWNDATE = 0.5

#: A downdate is also replaced by a rebuild while the window's residual is large: a hyperbolic
#: downdate errs in ``x`` by about ``ε κ² ρ / ‖H‖`` (``κ`` the window's condition number, ``ρ``
#: its residual norm), the term of the normal equations that an orthogonal rebuild does not
#: have, against the stated ``10³ ε κ max(1, ‖x‖)``. So a sample leaves by a rebuild when
#: ``κ̂ ρ > _MAX_RESIDUAL ‖H‖̂ max(1, ‖x‖∞)`` with the cheap estimates ``κ̂ = max|R_ii| /
#: min|R_ii|`` and ``‖H‖̂ = max|R_ii|``. That happens in the tracking case the window exists for
#: (a parameter step inside the window: 8 to 50 on rotated cond-1e5 regressors, the tests) and
#: not on consistent or mildly noisy data (1e-11 and 1e-2 there), where downdates stay exact.
_MAX_RESIDUAL = 0.1


@njit(inline="always", **_JIT)
def _load(w, wz, h, z):
    """Copy the row ``[hᵀ zᵀ]`` into the workspaces ``w``, ``wz`` (the rotations consume them)."""
    for j in range(w.shape[0]):
        w[j] = h[j]
    for c in range(wz.shape[0]):
        wz[c] = z[c]


@njit(inline="always", **_JIT)
def _givens_add(R, D, h, z, w, wz):
    """``[R D] ← triangular factor of [R D; hᵀ zᵀ]`` by Givens rotations (``w``, ``wz`` work)."""
    _load(w, wz, h, z)
    rotate_in(R, D, w, wz)


@njit(inline="always", **_JIT)
def _hyperbolic_remove(R, D, h, z, w, wz):
    """Remove the row ``[hᵀ zᵀ]`` from ``[R D]`` by hyperbolic rotations (mixed form).

    Returns False (``R`` and ``D`` partly modified: rebuild them) when a pivot would keep less
    than ``_MIN_DOWNDATE`` of its square: the downdate is ill-conditioned in floating point.
    """
    M = R.shape[0]
    q = D.shape[1]
    _load(w, wz, h, z)
    for i in range(M):
        a = w[i]
        if a == 0.0:
            continue
        r = R[i, i]
        if r <= 0.0:
            return False
        t = a / r
        one_m = (1.0 - t) * (1.0 + t)
        if one_m <= _MIN_DOWNDATE:
            return False
        c_ = math.sqrt(one_m)
        R[i, i] = r * c_
        w[i] = 0.0
        for j in range(i + 1, M):
            rij = (R[i, j] - t * w[j]) / c_
            R[i, j] = rij
            w[j] = c_ * w[j] - t * rij
        for c in range(q):
            dic = (D[i, c] - t * wz[c]) / c_
            D[i, c] = dic
            wz[c] = c_ * wz[c] - t * dic
    return True


@njit(inline="always", **_JIT)
def _full_rank(R, rtol):
    """Whether every pivot of ``R`` exceeds ``rtol`` times the largest one."""
    big = 0.0
    for i in range(R.shape[0]):
        v = abs(R[i, i])
        if v > big:
            big = v
    if big == 0.0:
        return False
    for i in range(R.shape[0]):
        if abs(R[i, i]) <= rtol * big:
            return False
    return True


@njit(inline="always", **_JIT)
def _residual_large(R, D, zz, X):
    """Whether the window's residual makes a downdate inaccurate (see ``_MAX_RESIDUAL``).

    ``zz`` (q,) holds ``Σ z²`` over the window, so ``ρ² = zz - ‖D‖²`` column by column (its
    cancellation error, ``~ L ε zz``, is far below the threshold).
    """
    M = R.shape[0]
    big = 0.0
    small = np.inf
    for i in range(M):
        v = abs(R[i, i])
        big = max(big, v)
        small = min(small, v)
    if small == 0.0:
        return False  # not full rank: no estimate to protect yet
    xmax = 1.0
    rho2 = 0.0
    for c in range(D.shape[1]):
        acc = zz[c]
        for i in range(M):
            acc -= D[i, c] * D[i, c]
            xmax = max(xmax, abs(X[i, c]))
        rho2 = max(rho2, acc)
    return (big / small) * math.sqrt(rho2) > _MAX_RESIDUAL * big * xmax


@njit(inline="always", **_JIT)
def _covariance(R, P, Rinv):
    """``P = R⁻¹ R⁻ᵀ`` (``Rinv`` (M, M) workspace); ``P`` symmetric by construction."""
    M = R.shape[0]
    for j in range(M):
        for i in range(M):
            Rinv[i, j] = 0.0
        Rinv[j, j] = 1.0 / R[j, j]
        for i in range(j - 1, -1, -1):
            acc = 0.0
            for t in range(i + 1, j + 1):
                acc += R[i, t] * Rinv[t, j]
            Rinv[i, j] = -acc / R[i, i]
    for i in range(M):
        for j in range(i, M):
            acc = 0.0
            for t in range(j, M):
                acc += Rinv[i, t] * Rinv[j, t]
            P[i, j] = acc
            P[j, i] = acc


@njit(inline="always", **_JIT)
def _solve_rt(R, h, u):
    """``u = R⁻ᵀ h`` (forward substitution with the lower-triangular ``Rᵀ``)."""
    M = R.shape[0]
    for i in range(M):
        acc = h[i]
        for t in range(i):
            acc -= R[t, i] * u[t]
        u[i] = acc / R[i, i]


@njit(inline="always", **_JIT)
def _covariance_or_inf(R, full, P, Rinv):
    if full:
        _covariance(R, P, Rinv)
    else:
        for i in range(P.shape[0]):
            for j in range(P.shape[1]):
                P[i, j] = np.inf


@njit(**_JIT)
def window_run(X, P, Z2, H2, xs, Ps, Ks, Ys, Ss, Pp_last, state, work):
    """Slide the window over ``n`` samples, updating ``X`` (M, q), ``P`` and the window state.

    ``state`` is ``(Hb (L, M), Zb (L, q), R (M, M), D (M, q), zz (q,), meta (4,) int64)``
    (``zz`` the window's ``Σ z²`` per column) with
    ``meta = [count, head, since_rebuild, full_rank]`` (``head`` is the ring index of the oldest
    sample); ``work`` is ``(w (M,), wz (q,), u (M,), v (M,), h_old (M,), z_old (q,),
    Rinv (M, M))``. The histories are those of the other kernels: ``Ks[k, :, 0] = P_k h_k``
    (the weight of the newest sample; 0 before full rank), ``Ss[k] = 1 + h_kᵀ P_{k-1} h_k``
    (infinite before full rank). ``P`` is formed at the end (and per sample when ``Ps`` has
    ``n`` rows); ``Pp_last`` receives the covariance before the last sample. Returns -1 (a
    downdate that fails, or would be inaccurate, is replaced by a rebuild, so the run cannot
    fail).
    """
    Hb, Zb, R, D, zz, meta = state
    w, wz, u, v, h_old, z_old, Rinv = work
    n = Z2.shape[0]
    M = X.shape[0]
    q = X.shape[1]
    L = Hb.shape[0]
    store_P = Ps.shape[0] == n
    rtol = 1e-10
    count, head, since, full = meta[0], meta[1], meta[2], meta[3]
    for k in range(n):
        h = H2[k]
        # innovation and its normalised variance, from the estimate before this sample
        if full == 1:
            _solve_rt(R, h, u)
            s = 1.0
            for i in range(M):
                s += u[i] * u[i]
        else:
            s = np.inf
        Ss[k, 0, 0] = s
        if k == n - 1:
            _covariance_or_inf(R, full == 1, Pp_last, Rinv)
        for c in range(q):
            e = Z2[k, c]
            for j in range(M):
                e -= h[j] * X[j, c]
            Ys[k, c] = e
        # the ring buffer: once full, the newest sample takes the oldest one's slot
        removing = count == L
        if removing:
            slot = head
            for j in range(M):
                h_old[j] = Hb[slot, j]
            for c in range(q):
                z_old[c] = Zb[slot, c]
            head = (head + 1) % L
        else:
            slot = (head + count) % L
            count += 1
        for j in range(M):
            Hb[slot, j] = h[j]
        for c in range(q):
            Zb[slot, c] = Z2[k, c]
            zz[c] += Z2[k, c] * Z2[k, c]
            if removing:
                zz[c] -= z_old[c] * z_old[c]
        since += 1
        _givens_add(R, D, h, Z2[k], w, wz)
        ok = True
        if removing and since < L:
            ok = not _residual_large(R, D, zz, X) and _hyperbolic_remove(R, D, h_old, z_old, w, wz)
        if since >= L or not ok:
            # rebuild from the buffer, oldest sample first: no downdate error survives this
            for i in range(M):
                for j in range(M):
                    R[i, j] = 0.0
                for c in range(q):
                    D[i, c] = 0.0
            for c in range(q):
                zz[c] = 0.0
            for t in range(count):
                idx = (head + t) % L
                _givens_add(R, D, Hb[idx], Zb[idx], w, wz)
                for c in range(q):
                    zz[c] += Zb[idx, c] * Zb[idx, c]
            since = 0
        full = 1 if (count >= M and _full_rank(R, rtol)) else 0
        if full == 1:
            for c in range(q):  # back substitution R x = d
                for i in range(M - 1, -1, -1):
                    acc = D[i, c]
                    for t in range(i + 1, M):
                        acc -= R[i, t] * X[t, c]
                    X[i, c] = acc / R[i, i]
            _solve_rt(R, h, u)  # K = R⁻¹ R⁻ᵀ h
            for i in range(M - 1, -1, -1):
                acc = u[i]
                for t in range(i + 1, M):
                    acc -= R[i, t] * v[t]
                v[i] = acc / R[i, i]
                Ks[k, i, 0] = v[i]
        else:
            for i in range(M):
                Ks[k, i, 0] = 0.0
        for i in range(M):
            for c in range(q):
                xs[k, i, c] = X[i, c]
        if store_P:
            _covariance_or_inf(R, full == 1, P, Rinv)
            store_matrix(Ps, k, P, M)
    _covariance_or_inf(R, full == 1, P, Rinv)
    meta[0], meta[1], meta[2], meta[3] = count, head, since, full
    return -1


class SlidingWindowLS(RecursiveEstimator):
    """Least squares over the last ``window`` samples, exactly, at every sample.

    Parameters
    ----------
    %(dims)s
    window : int
        Window length ``L ≥ dim_x`` (samples). MATLAB's ``WindowLength``.
    x0 : array_like, optional
        Estimate held until the window first has full column rank (zeros by default).
        MATLAB's ``InitialParameters``.
    %(shared_regressor)s

    Notes
    -----
    After sample ``k`` (with ``W = {max(0, k - L + 1), …, k}``)::

        x_k = argmin_x Σ_{i ∈ W} ‖z_i - h_iᵀ x‖²,   P_k = (Σ_{i ∈ W} h_i h_iᵀ)⁻¹

    equal to a batch least squares over the window to 1e-9 (relative) at every sample in the
    tests, for well- and moderately ill-conditioned regressors over runs many windows long, and
    within ``10³ ε cond`` of it for any window (hypothesis, with samples scaled over six
    decades, ``cond`` the window's condition number, ``ε`` the machine epsilon), also while a
    parameter step sits inside the window (rotated cond-1e5 regressors: at most 0.04 of the
    bound, ``tests/filters/test_window.py``). ``P`` is
    the unscaled covariance: ``σ² P`` estimates ``Cov(x_k)``. The method has no forgetting and
    no prior, so a sample's influence ends exactly ``L`` samples later (a parameter step is
    fully tracked after ``L`` samples). Memory is ``O(L M)``; the cost ``O(M²)`` per sample plus
    ``O(M³)`` per ``update`` for ``P`` (per sample with ``store_covariance``).
    ``update(None)`` (missing sample) changes nothing: the window counts samples received.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.filters import SlidingWindowLS
    >>> rng = np.random.default_rng(0)
    >>> Hs = rng.normal(size=(100, 2))
    >>> zs = Hs @ np.array([1.0, 2.0]) + 0.1 * rng.normal(size=100)
    >>> win = SlidingWindowLS(dim_x=2, window=30)
    >>> res = win.batch_filter(zs, Hs)
    >>> bool(np.allclose(win.x, np.linalg.lstsq(Hs[-30:], zs[-30:], rcond=None)[0], atol=1e-12))
    True
    """

    _restart = frozenset({"dim_x", "dim_z", "shared_regressor", "x0", "window"})

    window = HyperParameter("Window length L (samples).")
    x0 = HyperParameter("Estimate held until the window has full rank (None: zeros).")

    def __init__(
        self,
        dim_x: int,
        dim_z: int = 1,
        *,
        window: int,
        x0: ArrayLike | None = None,
        shared_regressor: bool = False,
    ) -> None:
        super().__init__(
            dim_x=dim_x, dim_z=dim_z, window=window, x0=x0, shared_regressor=shared_regressor
        )

    def _validated(self, params: dict[str, Any], layout: Layout, owner: str) -> dict[str, Any]:
        L = check_int(params["window"], "window", owner, minimum=layout.M)
        if params["x0"] is not None:
            layout.x_internal(params["x0"], "x0")
        M, q = layout.M, layout.q
        e = np.empty
        work = (e(M), e(q), e(M), e(M), e(M), e(q), e((M, M)))
        return {"L": L, "work": work}

    def _initial(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        X, _ = super()._initial()
        M = self._layout.M
        return X, np.full((M, M), np.inf)

    def _reset_extra(self) -> None:
        lay = self._layout
        L = self._config["L"]
        self._window = (
            np.zeros((L, lay.M)),
            np.zeros((L, lay.q)),
            np.zeros((lay.M, lay.M)),
            np.zeros((lay.M, lay.q)),
            np.zeros(lay.q),
            np.zeros(4, dtype=np.int64),
        )

    def _sync(self) -> None:
        # x and P are functions of the window's data: an assigned value cannot be adopted, and
        # dropping it silently would hide the mistake
        if self.x is not self._published[0] or self.P is not self._published[1]:
            self._publish()
            raise ParameterError(
                "The 'x' and 'P' of SlidingWindowLS are the least-squares fit of the samples in "
                "its window and cannot be assigned; the assigned value was discarded. Use "
                "set_params(x0=...) or reset() to restart."
            )

    @property
    def n_in_window(self) -> int:
        """Number of samples in the window now (``≤ window``)."""
        return int(self._window[5][0])

    @property
    def full_rank(self) -> bool:
        """Whether the window's regressors have full column rank (``x`` is the unique LS fit)."""
        return bool(self._window[5][3])

    def _run(self, X, P, Z2, H2, xs, Ps, Ks, Ys, Ss, Pp_last) -> int:
        # the buffers change in place: safe, as the data were checked finite and the kernel
        # cannot fail (a failing downdate becomes a rebuild)
        return int(
            window_run(
                X, P, Z2, H2, xs, Ps, Ks, Ys, Ss, Pp_last, self._window, self._config["work"]
            )
        )
