"""The per-sample arithmetic of the recursive laws, compiled (numba).

Each function works on the model's flat register vector ``vec`` (newest value first in each
register) with the offsets the law computed once; none allocates. The laws of
:mod:`rplik.polynomial.laws` call them for ``update``, ``batch_filter`` and the python-control
block alike, so there is one implementation of each recursion. The stability test
:func:`schur_cohn` is the one :func:`rplik.polynomial.is_stable` runs.
"""

from __future__ import annotations

from numba import njit

__all__ = [
    "lagged_phi",
    "pem_advance",
    "pem_regress",
    "push",
    "schur_cohn",
]

_JIT = {"cache": True, "error_model": "numpy", "nogil": True}

# indices into the PEM layout vector (see PredictionErrorLaw)
_U, _W, _V, _E, _UF, _WF, _VF, _EF = 0, 1, 2, 3, 4, 5, 6, 7
_LEN = 8  # lengths follow the 8 offsets
_NB, _NC, _ND, _NF, _NK = 16, 17, 18, 19, 20
_SB, _SC, _SD, _SF = 21, 22, 23, 24


@njit(**_JIT)
def schur_cohn(theta, start, n, work):
    """Whether ``1 + θ[start] q⁻¹ + ... + θ[start+n-1] q⁻ⁿ`` has every root inside the unit circle.

    The step-down recursion ``c_i ← (c_i - k c_(m-i)) / (1 - k²)``, ``k = c_m``, stable iff
    ``|k| < 1`` at every order (``work`` holds ``n`` values).
    """
    for i in range(n):
        work[i] = theta[start + i]
    m = n
    while m > 0:
        k = work[m - 1]
        if not (-1.0 < k < 1.0):
            return False
        scale = 1.0 / (1.0 - k * k)
        for i in range(m // 2):
            j = m - 2 - i
            a, b = work[i], work[j]
            work[i] = (a - k * b) * scale
            work[j] = (b - k * a) * scale
        m -= 1
    return True


@njit(inline="always", **_JIT)
def push(vec, off, n, value):
    """Shift the register at ``vec[off:off+n]`` by one sample and store ``value`` first."""
    for i in range(n - 1, 0, -1):
        vec[off + i] = vec[off + i - 1]
    if n > 0:
        vec[off] = value


@njit(**_JIT)
def lagged_phi(vec, oy, na, ou, nb, nk, oe, nc, u, phi, theta):
    """``φ = [-y(t-1..t-na), u(t-nk..t-nk-nb+1), ε(t-1..t-nc)]`` into ``phi``; returns ``φᵀθ``."""
    for i in range(na):
        phi[i] = -vec[oy + i]
    for j in range(nb):
        lag = nk + j
        phi[na + j] = u if lag == 0 else vec[ou + lag - 1]
    for i in range(nc):
        phi[na + nb + i] = vec[oe + i]
    acc = 0.0
    for i in range(na + nb + nc):
        acc += phi[i] * theta[i]
    return acc


@njit(**_JIT)
def lagged_advance(vec, oy, na, ou, nu, oe, nc, y, u, residual):
    """Push ``y``, ``u`` and (``nc > 0``) the residual into their registers."""
    push(vec, oy, na, y)
    push(vec, ou, nu, u)
    push(vec, oe, nc, residual)


@njit(inline="always", **_JIT)
def _w(vec, lay, theta, u):
    """``w(t) = Σ b_j u(t-nk-j) - Σ f_i w(t-i)`` with the given ``θ``."""
    acc = 0.0
    for j in range(lay[_NB]):
        lag = lay[_NK] + j
        uj = u if lag == 0 else vec[lay[_U] + lag - 1]
        acc += theta[lay[_SB] + j] * uj
    for i in range(lay[_NF]):
        acc -= theta[lay[_SF] + i] * vec[lay[_W] + i]
    return acc


@njit(inline="always", **_JIT)
def _g(theta, lay, g):
    """``g = (C F)[1:]`` into ``g`` (length ``nc + nf``)."""
    nc, nf = lay[_NC], lay[_NF]
    for i in range(nc + nf):
        g[i] = 0.0
    for i in range(nc):
        g[i] += theta[lay[_SC] + i]
    for i in range(nf):
        g[i] += theta[lay[_SF] + i]
    for i in range(nc):
        for j in range(nf):
            g[i + j + 1] += theta[lay[_SC] + i] * theta[lay[_SF] + j]


@njit(**_JIT)
def pem_regress(vec, lay, theta, u, psi, g):
    """The prediction ``ŷ(t)`` and gradient ``ψ(t)`` of RPEM (``psi`` filled); returns ``(ŷ, ũ(t))``."""
    nb, nc, nd, nf, nk = lay[_NB], lay[_NC], lay[_ND], lay[_NF], lay[_NK]
    y_hat = _w(vec, lay, theta, u)
    for i in range(nd):
        y_hat -= theta[lay[_SD] + i] * vec[lay[_V] + i]
    for i in range(nc):
        y_hat += theta[lay[_SC] + i] * vec[lay[_E] + i]
    _g(theta, lay, g)
    u_f = u
    for i in range(nd):
        u_f += theta[lay[_SD] + i] * vec[lay[_U] + i]
    for i in range(nc + nf):
        u_f -= g[i] * vec[lay[_UF] + i]
    k = 0
    for j in range(nb):
        lag = nk + j
        psi[k] = u_f if lag == 0 else vec[lay[_UF] + lag - 1]
        k += 1
    for i in range(nc):
        psi[k] = vec[lay[_EF] + i]
        k += 1
    for i in range(nd):
        psi[k] = -vec[lay[_VF] + i]
        k += 1
    for i in range(nf):
        psi[k] = -vec[lay[_WF] + i]
        k += 1
    return y_hat, u_f


@njit(**_JIT)
def pem_advance(vec, lay, theta, y, u, u_f, g):
    """Push ``u``, ``ũ`` and the a-posteriori ``w, v, ε`` and ``w̃, ṽ, ε̃`` (new ``θ``)."""
    nc, nd, nf = lay[_NC], lay[_ND], lay[_NF]
    w = _w(vec, lay, theta, u)
    v = y - w
    eps = v
    for i in range(nd):
        eps += theta[lay[_SD] + i] * vec[lay[_V] + i]
    for i in range(nc):
        eps -= theta[lay[_SC] + i] * vec[lay[_E] + i]
    _g(theta, lay, g)
    w_f = w
    for i in range(nd):
        w_f += theta[lay[_SD] + i] * vec[lay[_W] + i]
    for i in range(nc + nf):
        w_f -= g[i] * vec[lay[_WF] + i]
    v_f = v
    e_f = eps
    for i in range(nc):
        v_f -= theta[lay[_SC] + i] * vec[lay[_VF] + i]
        e_f -= theta[lay[_SC] + i] * vec[lay[_EF] + i]
    push(vec, lay[_U], lay[_LEN + _U], u)
    push(vec, lay[_UF], lay[_LEN + _UF], u_f)
    push(vec, lay[_W], lay[_LEN + _W], w)
    push(vec, lay[_V], lay[_LEN + _V], v)
    push(vec, lay[_E], lay[_LEN + _E], eps)
    push(vec, lay[_WF], lay[_LEN + _WF], w_f)
    push(vec, lay[_VF], lay[_LEN + _VF], v_f)
    push(vec, lay[_EF], lay[_LEN + _EF], e_f)
