"""R², RMSE and operation counts (counted on the kernel's own Python code)."""

from __future__ import annotations

from typing import ClassVar

import numpy as np
import pytest

from rplik.exceptions import ParameterError, ShapeError
from rplik.filters import _kernels
from rplik.metrics import (
    operation_counts,
    paper_operation_counts,
    r2_score,
    rls_operation_counts,
    rmse,
)


def test_r2_and_rmse_closed_forms(rng):
    y = rng.normal(size=(50, 3))
    np.testing.assert_allclose(r2_score(y, y), 1.0)
    np.testing.assert_allclose(
        r2_score(y, np.broadcast_to(y.mean(axis=0), y.shape)), 0.0, atol=1e-15
    )
    e = rng.normal(size=(50, 3))
    sst = ((y - y.mean(0)) ** 2).sum(0)
    np.testing.assert_allclose(r2_score(y, y + e), 1 - (e**2).sum(0) / sst)
    np.testing.assert_allclose(rmse(y, y + e), np.sqrt((e**2).mean(0)))
    assert isinstance(r2_score(y[:, 0], y[:, 0] + e[:, 0]), float)


def test_metric_errors():
    with pytest.raises(ShapeError):
        r2_score([1.0, 2.0], [1.0])
    with pytest.raises(ParameterError, match="constant"):
        r2_score([1.0, 1.0], [1.0, 2.0])
    with pytest.raises(ParameterError, match="'constant' parameter"):
        r2_score([1.0, 2.0], [1.0, 2.0], constant="zero")


def test_constant_output_can_give_nan():
    y = np.array([[1.0, 0.0], [1.0, 1.0], [1.0, 3.0]])
    r2 = r2_score(y, y + 0.1, constant="nan")
    assert np.isnan(r2[0])
    assert r2[1] == r2_score(y[:, 1], y[:, 1] + 0.1)


class Counted:
    """A number that counts the arithmetic done on it."""

    ops: ClassVar[dict[str, int]] = {"add": 0, "mul": 0, "div": 0}

    def __init__(self, v):
        self.v = v.v if isinstance(v, Counted) else float(v)

    def _op(self, kind, other, f):
        Counted.ops[kind] += 1
        return Counted(f(self.v, other.v if isinstance(other, Counted) else float(other)))

    def __add__(self, o):
        return self._op("add", o, lambda a, b: a + b)

    def __radd__(self, o):
        return self._op("add", o, lambda a, b: b + a)

    def __sub__(self, o):
        return self._op("add", o, lambda a, b: a - b)

    def __rsub__(self, o):
        return self._op("add", o, lambda a, b: b - a)

    def __mul__(self, o):
        return self._op("mul", o, lambda a, b: a * b)

    def __rmul__(self, o):
        return self._op("mul", o, lambda a, b: b * a)

    def __truediv__(self, o):
        return self._op("div", o, lambda a, b: a / b)

    def __rtruediv__(self, o):
        return self._op("div", o, lambda a, b: b / a)


@pytest.mark.parametrize("M", [1, 4, 7])
@pytest.mark.parametrize("q", [1, 3])
def test_operation_counts_match_the_kernel(M, q):
    g = np.random.default_rng(M)
    obj = np.vectorize(Counted, otypes=[object])
    X = obj(g.normal(size=(M, q)))
    A = g.normal(size=(M, M))
    P = obj(A @ A.T + np.eye(M))
    Z = obj(g.normal(size=(1, q)))
    H = obj(g.normal(size=(1, M)))
    Ph = np.empty((2, M), dtype=object)
    E = np.empty((1, q), dtype=object)
    Counted.ops = {"add": 0, "mul": 0, "div": 0}
    _kernels.step_r1.py_func(X, P, Counted(0.98), Z, H, 0, Ph, E, 0, M, q)
    c = rls_operation_counts(M, q)
    assert Counted.ops == {"add": c.additions, "mul": c.multiplications, "div": c.divisions}


def test_paper_table5_and_comparison():
    t = paper_operation_counts(4)
    assert (t["LS"].additions, t["LS"].multiplications, t["LS"].divisions) == (40, 89, 1)
    assert (t["RLS"].additions, t["RLS"].multiplications) == (63, 141)
    assert (t["RLSPSO"].additions, t["RLSPSO"].multiplications) == (43, 97)
    both = operation_counts(4)
    assert both["rplik"]["RLS"].multiplications < both["paper"]["RLS"].multiplications
    with pytest.raises(ParameterError, match="'M'"):
        rls_operation_counts(0)
