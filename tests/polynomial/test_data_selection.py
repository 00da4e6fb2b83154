"""Records with a time axis (a non-uniform one is refused, naming the sample) and order selection."""

from __future__ import annotations

import numpy as np
import pytest

from rplik.exceptions import DataFormatError, ParameterError, ShapeError
from rplik.polynomial import IOData, order_grid, sample_time, select_orders
from tests.polynomial.systems import simulate


@pytest.mark.parametrize(
    ("t", "match"),
    [
        ([0.0, 0.01, 0.02, 0.035, 0.045], r"not uniform at sample 3 \(t = 0.035 s, 0.015 s after"),
        ([0.0, 0.01, 0.01, 0.02], r"does not increase at sample 2 \(t = 0.01 s after 0.01 s\)"),
        ([0.0, 0.01, 0.005, 0.02], r"does not increase at sample 2"),
    ],
)
def test_a_non_uniform_time_axis_names_the_sample(t, match):
    with pytest.raises(DataFormatError, match=match):
        sample_time(t)
    with pytest.raises(DataFormatError, match=match):
        IOData.from_time(t, y=np.zeros(len(t)), u=np.zeros(len(t)))


def test_a_logger_clock_with_rounding_is_uniform():
    t = np.round(0.001 * np.arange(10000) + 12.5, 9)  # 9 significant decimals
    assert sample_time(t) == pytest.approx(0.001, rel=1e-12)


def test_record_checks_and_split():
    with pytest.raises(ShapeError, match="same length"):
        IOData(y=np.zeros(5), u=np.zeros(4))
    with pytest.raises(ShapeError, match="same length"):
        IOData.from_time([0.0, 1.0, 2.0], y=[1.0, 2.0])
    d = IOData(y=np.arange(10.0), u=np.ones(10), dt=0.5, name="bench")
    est, val = d.split(7)
    assert (est.n_samples, val.n_samples, val.dt, val.name) == (7, 3, 0.5, "bench")
    with pytest.raises(ParameterError, match="n_samples - n_estimation"):
        d.split(10)
    assert IOData(y=[1.0, 2.0]).dt is True and IOData(y=[1.0, 2.0]).u is None


def test_order_selection_finds_the_true_orders():
    r = simulate("arx", 0, 1500)
    grid = order_grid("arx", na=[1, 2, 3, 4], nb=[1, 2, 3], nk=[1, 2])
    sel = select_orders(r.y, r.u, family="arx", grid=grid, n_estimation=1000, criterion="bic")
    assert sel.best == {"na": 2, "nb": 2, "nk": 1} and len(sel.rows) == 24
    # the validation fit may prefer a larger model, never one that misses the true structure
    best = select_orders(r.y, r.u, family="arx", grid=grid, n_estimation=1000).best
    assert best["na"] >= 2 and best["nb"] >= 2 and best["nk"] == 1
    frame = sel.to_frame()
    assert list(frame.columns[:3]) == ["na", "nb", "nk"]
    truth = frame[(frame.na == 2) & (frame.nb == 2) & (frame.nk == 1)].iloc[0]
    assert truth.fit_prediction > frame.fit_prediction[(frame.na == 1) & (frame.nb == 1)].max()


def test_order_selection_reports_candidates_it_cannot_fit():
    r = simulate("arx", 1, 40)
    grid = [{"na": 2, "nb": 2, "nk": 1}, {"na": 20, "nb": 20, "nk": 1}]
    sel = select_orders(r.y, r.u, family="arx", grid=grid, n_estimation=30)
    bad = sel.rows[1]
    assert sel.best == {"na": 2, "nb": 2, "nk": 1} and sel.models[1] is None
    assert "ARX(na=20, nb=20, nk=1) have 40 coefficients" in bad["note"] and not bad["stable"]
    with pytest.raises(ParameterError, match="no candidate of the grid could be fitted"):
        select_orders(r.y, r.u, family="arx", grid=grid[1:], n_estimation=30)
    with pytest.raises(ParameterError, match="ARX models have no 'nc' order"):
        order_grid("arx", na=1, nb=1, nc=1)
    with pytest.raises(ParameterError, match="'n_estimation' parameter of select_orders"):
        select_orders(r.y, r.u, family="arx", grid=grid, n_estimation=40)
