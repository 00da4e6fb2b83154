"""The python-control block of a recursive polynomial model runs the model, sample for sample."""

from __future__ import annotations

import control
import numpy as np
import pytest

from rplik.exceptions import ParameterError, SimulationError
from rplik.filters import RecursiveLeastSquares
from rplik.polynomial import RecursiveAR, RecursiveARMAX, RecursiveBJ, polynomial_system
from tests.polynomial.systems import simulate


@pytest.mark.parametrize(
    ("model", "family"),
    [
        (RecursiveARMAX(2, 2, 1, 1, lam=0.99, dt=0.01), "armax"),
        (RecursiveBJ(2, 1, 1, 2, 1, P0=1.0, dt=0.01), "bj"),
    ],
    ids=["ARMAX", "BJ"],
)
def test_block_outputs_are_the_models_estimates_and_predictions(model, family):
    r = simulate(family, 0, 150)
    blk = polynomial_system(model)
    assert blk.dt == 0.01 and blk.input_labels == ["u", "y"]
    T = 0.01 * np.arange(150)
    res = control.input_output_response(blk, T, [r.u, r.y], X0=blk.x0)
    offline = model.batch_filter(r.y, r.u)
    d = model.orders.n_params
    np.testing.assert_allclose(res.outputs[:d].T, offline.x_prior, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(res.outputs[d], offline.z_pred[:, 0], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(res.outputs[d + 1], offline.y[:, 0], rtol=1e-12, atol=1e-12)
    # a second simulation from x0 starts the block's copy over
    again = control.input_output_response(blk, T, [r.u, r.y], X0=blk.x0)
    np.testing.assert_array_equal(again.outputs, res.outputs)


def test_time_series_block_and_refusals():
    blk = polynomial_system(RecursiveAR(2))
    assert blk.input_labels == ["y"] and blk.dt is True
    with pytest.raises(ParameterError, match="must be a recursive polynomial model"):
        polynomial_system(RecursiveLeastSquares(2))
    core = blk.updfcn
    with pytest.raises(SimulationError, match="handed a state it did not produce"):
        core(0.0, np.ones(blk.nstates), np.array([1.0]), {})
