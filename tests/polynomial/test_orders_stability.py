"""Orders with MATLAB's names, and the stability test and projection of a denominator."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from rplik.exceptions import ParameterError, ShapeError
from rplik.polynomial import FAMILIES, PolynomialOrders, is_stable, project_stable
from rplik.polynomial._kernels import schur_cohn
from rplik.polynomial.stability import _exact_schur_cohn, _recursion_decides, root_radius


def test_parameter_names_follow_the_powers_of_q():
    o = PolynomialOrders("bj", nb=2, nc=1, nd=2, nf=1, nk=3)
    assert o.parameter_names() == ["b3", "b4", "c1", "d1", "d2", "f1"]
    assert o.n_params == 6 and o.max_lag == 4
    assert o.slices()["d"] == slice(3, 5)
    assert PolynomialOrders("ar", na=3).nk == 0  # a time series has no delay
    assert PolynomialOrders("arx", na=0, nb=3, nk=0).max_lag == 2  # FIR, feed-through


@pytest.mark.parametrize(
    ("family", "orders", "match"),
    [
        (
            "arx",
            {"na": 2, "nb": 0},
            r"'nb' parameter of PolynomialOrders\('arx'\) must be an int >= 1\. Got 0",
        ),
        (
            "arx",
            {"na": -1, "nb": 1},
            r"'na' parameter of PolynomialOrders\('arx'\) must be an int >= 0",
        ),
        ("arx", {"na": 2.0, "nb": 1}, r"'na' parameter .* Got 2\.0"),
        ("oe", {"nb": 1, "nf": 1, "na": 2}, r"OE models have no 'na' order .* Got na=2"),
        ("arma", {"na": 1, "nc": 0}, r"'nc' parameter of PolynomialOrders\('arma'\)"),
        ("bj", {"nb": 1, "nk": -1}, r"'nk' parameter"),
        ("narx", {"na": 1}, r"'family' parameter of PolynomialOrders must be one of"),
    ],
)
def test_bad_orders_name_the_order(family, orders, match):
    with pytest.raises(ParameterError, match=match):
        PolynomialOrders(family, **orders)


def test_a_record_too_short_for_the_orders_names_them():
    o = PolynomialOrders("arx", na=10, nb=10, nk=1)
    o.check_samples(31, "arx")
    with pytest.raises(
        ParameterError,
        match=r"ARX\(na=10, nb=10, nk=1\) have 20 coefficients .* at least 31 samples; the data hold 30",
    ):
        o.check_samples(30, "arx")


def test_every_family_lists_its_orders():
    assert set(FAMILIES) == {"ar", "arx", "arma", "armax", "oe", "bj"}
    for family, names in FAMILIES.items():
        o = PolynomialOrders(family, **{n: 1 for n in names})
        assert o.describe().startswith(family.upper())


roots_strategy = st.lists(
    st.tuples(st.floats(0.0, 1.6), st.floats(0.0, np.pi)), min_size=1, max_size=4
)


def _poly(pairs):
    """A real monic polynomial with the roots r e^{±jφ} (a real root for φ = 0 or π)."""
    roots = []
    for r, phi in pairs:
        if phi < 0.3 or phi > np.pi - 0.3:
            roots.append(r * np.cos(phi))
        else:
            roots += [r * np.exp(1j * phi), r * np.exp(-1j * phi)]
    return np.real(np.poly(roots)), np.abs(roots)


@settings(max_examples=200, deadline=None)
@given(roots_strategy)
def test_schur_cohn_agrees_with_the_roots(pairs):
    poly, radius = _poly(pairs)
    if np.any(np.abs(radius - 1.0) < 1e-6):  # on the circle: rounding decides
        return
    inside = bool(np.all(radius < 1.0))
    if (root_radius(poly) < 1.0) != inside:
        return  # rounding the coefficients moved a root of a cluster across the circle
    assert is_stable(poly) == inside


def test_a_stable_cluster_at_the_circle_is_stable():
    """Found by hypothesis: roots 0.99609375 and 0.99999 (twice), stable in exact arithmetic;
    the floating-point step-down ended with k = -1.0 (exactly, 1 - |k| = 5e-11) and said
    unstable. The undecided recursion is now repeated in exact arithmetic."""
    poly = np.real(np.poly([0.99609375, 0.99999, 0.99999]))
    assert not _recursion_decides(poly)
    assert is_stable(poly) and _exact_schur_cohn(poly)
    assert not schur_cohn(poly, 1, 3, np.empty(3))  # what the floating-point recursion says


@settings(max_examples=200, deadline=None)
@given(roots_strategy)
def test_the_floating_point_recursion_decides_only_when_exact_arithmetic_agrees(pairs):
    poly, _ = _poly(pairs)
    if _recursion_decides(poly):
        n = poly.size - 1
        assert bool(schur_cohn(poly, 1, n, np.empty(max(1, n)))) == _exact_schur_cohn(poly)


@settings(max_examples=100, deadline=None)
@given(roots_strategy)
@example([(0.999, 0.5)])  # a pair on the bound
def test_projection_is_stable_and_keeps_the_magnitude_shape(pairs):
    poly, radius = _poly(pairs)
    out = project_stable(poly)
    assert out[0] == 1.0 and out.shape == poly.shape
    assert is_stable(out)
    assert root_radius(out) <= 0.999 + 1e-3  # np.roots of a repeated root: sqrt(eps)-ish
    if np.all(radius <= 0.999 - 1e-6):
        np.testing.assert_array_equal(out, poly)  # a stable polynomial is left alone
    elif np.all(radius <= 0.999):
        # roots on the bound itself: np.roots may put one an ulp beyond it, and pulling it back
        # rebuilds the coefficients (hypothesis: a pair at 0.999, angle 0.5, moved them 1 ulp)
        np.testing.assert_allclose(out, poly, rtol=0, atol=1e-12)
    elif np.all(np.abs(radius - 1.0) > 1e-3) and np.all(radius > 1e-3):
        # reflecting r -> 1/conj(r) scales |P(e^{jw})| by a constant: the ratio is flat
        w = np.linspace(0.0, np.pi, 64)
        z = np.exp(-1j * np.outer(w, np.arange(poly.size)))
        ratio = np.abs(z @ out) / np.abs(z @ poly)
        pulled = (radius > 1.0) & (1.0 / radius > 0.999)
        if not pulled.any():
            np.testing.assert_allclose(ratio, ratio[0], rtol=1e-6)


def test_projection_reflects_an_unstable_root():
    np.testing.assert_allclose(project_stable([1.0, -2.5, 1.0]), [1.0, -1.0, 0.25], atol=1e-12)
    with pytest.raises(ShapeError, match="monic"):
        is_stable([2.0, 1.0])
