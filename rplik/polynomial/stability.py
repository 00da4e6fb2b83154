"""Stability of a monic polynomial in ``q⁻¹`` and its projection into the stability region.

A denominator ``F(q) = 1 + f1 q⁻¹ + ... + f_n q⁻ⁿ`` is stable when every root of
``zⁿ + f1 zⁿ⁻¹ + ... + f_n`` lies strictly inside the unit circle. :func:`is_stable` decides
that without computing roots, by the Schur–Cohn (Levinson step-down) recursion: with
``k_m = f_m^(m)`` the reflection coefficients, ::

    f_i^(m-1) = (f_i^(m) - k_m f_(m-i)^(m)) / (1 - k_m²),   i = 1 .. m-1

the polynomial is stable if and only if ``|k_m| < 1`` for every ``m`` (O(n²) operations, the
test a recursive estimator runs after every sample). Near the unit circle the floating-point
recursion can lose the digits it needs; :func:`is_stable` then repeats it in exact rational
arithmetic (orders up to :data:`EXACT_MAX_ORDER`; above, the companion matrix's eigenvalues
decide). :func:`project_stable` maps an unstable
polynomial back: each root outside (or on) the unit circle is reflected to ``1 / conj(r)``
(which keeps the magnitude of the frequency response up to a constant gain) and pulled inside
``max_radius``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rplik._validation import as_finite_array, check_in_interval
from rplik.exceptions import ShapeError
from rplik.polynomial._kernels import schur_cohn

__all__ = ["DEFAULT_MAX_RADIUS", "is_stable", "project_stable", "root_radius"]

#: Where :func:`project_stable` puts a reflected root at the most: 0.999 keeps the projected
#: filter's impulse response shorter than about 7,000 samples (``0.999ⁿ = 10⁻³``).
DEFAULT_MAX_RADIUS = 0.999


def _monic(poly: ArrayLike, owner: str) -> NDArray[np.float64]:
    arr = as_finite_array(poly, "poly", (None,), owner)
    if arr.size == 0 or arr[0] != 1.0:
        raise ShapeError(
            f"The 'poly' argument of {owner} must be a monic polynomial [1, c1, ..., cn] in "
            f"powers of q^-1. Got {arr.tolist()!r} instead."
        )
    return arr


def is_stable(poly: ArrayLike) -> bool:
    """Whether every root of the monic polynomial ``[1, c1, ..., cn]`` (in ``q⁻¹``) is inside the unit circle.

    Parameters
    ----------
    poly : array_like, shape (n + 1,)
        Coefficients of ``1 + c1 q⁻¹ + ... + cn q⁻ⁿ``, dimensionless.

    Returns
    -------
    bool
        True when all ``n`` roots have modulus below 1 (always True for ``n = 0``).

    Examples
    --------
    >>> is_stable([1.0, -1.5, 0.7])  # roots 0.75 ± 0.37j
    True
    >>> is_stable([1.0, -2.5, 1.0])  # roots 2 and 0.5
    False
    """
    arr = _monic(poly, "is_stable")
    if _recursion_decides(arr):
        return bool(schur_cohn(arr, 1, arr.size - 1, np.empty(max(1, arr.size - 1))))
    if arr.size - 1 <= EXACT_MAX_ORDER:
        return _exact_schur_cohn(arr)
    return root_radius(arr) < 1.0


#: Up to this order an undecided test is repeated in exact rational arithmetic; the rationals'
#: size doubles with each order, so above it the companion matrix's eigenvalues decide.
EXACT_MAX_ORDER = 12


def _recursion_decides(arr: NDArray[np.float64]) -> bool:
    """Whether the floating-point step-down decides reliably for these coefficients.

    Each step divides by ``1 - k²``, which multiplies the rounding error carried so far; near
    the unit circle (roots at 1 - 1e-5 give ``1 - |k|`` of 5e-11) the last reflection
    coefficients are then known to fewer digits than their distance from ±1, and the
    floating-point answer is rounding (hypothesis found such a polynomial, stable in exact
    arithmetic, that the recursion called unstable). This runs the same recursion and says
    whether every ``|k|`` is farther from 1 than a bound on its error.
    """
    n = arr.size - 1
    work = arr[1:].astype(np.float64).copy()
    growth = 1.0
    eps = np.finfo(np.float64).eps
    for m in range(n, 0, -1):
        k = work[m - 1]
        if abs(1.0 - abs(k)) <= 64.0 * n * eps * growth:
            return False
        if not -1.0 < k < 1.0:
            return True  # clearly outside: unstable whatever the rounding
        scale = 1.0 / (1.0 - k * k)
        growth *= scale * (1.0 + abs(k))
        work[: m - 1] = (work[: m - 1] - k * work[m - 2 :: -1][: m - 1]) * scale
    return True


def _exact_schur_cohn(arr: NDArray[np.float64]) -> bool:
    """The step-down recursion on the coefficients as exact rationals (each float is one)."""
    from fractions import Fraction

    work = [Fraction(float(c)) for c in arr[1:]]
    for m in range(len(work), 0, -1):
        k = work[m - 1]
        if not -1 < k < 1:
            return False
        scale = 1 / (1 - k * k)
        work = [(work[i] - k * work[m - 2 - i]) * scale for i in range(m - 1)]
    return True


def root_radius(poly: ArrayLike) -> float:
    """The largest root modulus of the monic polynomial ``[1, c1, ..., cn]`` in ``q⁻¹``.

    Parameters
    ----------
    poly : array_like, shape (n + 1,)
        Dimensionless coefficients.

    Returns
    -------
    float
        ``max |r|`` over the roots (0 for ``n = 0``); the polynomial is stable when below 1.

    Examples
    --------
    >>> round(root_radius([1.0, -2.5, 1.0]), 12)
    2.0
    """
    arr = _monic(poly, "root_radius")
    if arr.size == 1:
        return 0.0
    return float(np.abs(np.roots(arr)).max())


def project_stable(poly: ArrayLike, max_radius: float = DEFAULT_MAX_RADIUS) -> NDArray[np.float64]:
    """The polynomial with each root outside ``max_radius`` reflected (and pulled) inside it.

    Parameters
    ----------
    poly : array_like, shape (n + 1,)
        Monic coefficients ``[1, c1, ..., cn]`` in powers of ``q⁻¹``.
    max_radius : float, default :data:`DEFAULT_MAX_RADIUS`
        Largest root modulus of the result, in (0, 1).

    Returns
    -------
    numpy.ndarray, shape (n + 1,)
        A stable monic polynomial; ``poly`` itself (as floats) when it already is stable with
        every root within ``max_radius``. A root ``r`` with ``|r| >= 1`` becomes ``1 / conj(r)``,
        then any moved root beyond ``max_radius`` is scaled onto it; complex pairs stay pairs,
        so the coefficients stay real.

    Examples
    --------
    >>> project_stable([1.0, -2.5, 1.0]).round(12).tolist()  # roots 2, 0.5 -> 0.5, 0.5
    [1.0, -1.0, 0.25]
    """
    arr = _monic(poly, "project_stable")
    max_radius = check_in_interval(max_radius, "max_radius", 0.0, 1.0, "project_stable", "neither")
    if arr.size == 1:
        return arr.copy()
    roots = np.roots(arr).astype(complex)
    radius = np.abs(roots)
    moved = radius > max_radius
    if not moved.any():
        return arr.copy()
    outside = radius >= 1.0
    roots[outside] = 1.0 / np.conj(roots[outside])
    radius = np.abs(roots)
    pull = moved & (radius > max_radius)
    roots[pull] *= max_radius / radius[pull]
    out = np.real(np.poly(roots))
    out[0] = 1.0
    return out
