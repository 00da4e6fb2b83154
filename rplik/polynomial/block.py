"""A recursive polynomial model as a discrete-time python-control block.

:func:`polynomial_system` wraps a recursive model (:class:`~rplik.polynomial.RecursiveARX` and
its kin) into a :func:`control.nlsys` with the model's sample time: inputs ``u`` (when the
model has one) and ``y``, outputs the estimate ``theta[i]``, the one-step prediction ``y_hat``
and the prediction error ``e``. The block's state is ``θ`` followed by the model's registers
(:meth:`~rplik.polynomial.recursive.RecursivePolynomialModel.state`), so its outputs are a pure
function of state and input; the estimator's covariance is carried by the block's own copy of
the model along one forward simulation (as :func:`rplik.ctrl.estimator_system` carries the
estimators whose state is more than ``(x, P)``).
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rplik.exceptions import ParameterError, SimulationError
from rplik.polynomial.recursive import RecursivePolynomialModel

__all__ = ["polynomial_system"]


def polynomial_system(model: RecursivePolynomialModel, *, name: str = "polynomial") -> Any:
    """A recursive polynomial model as a discrete :func:`control.nlsys` block (see the module).

    Parameters
    ----------
    model : RecursivePolynomialModel
        Copied: the caller's model is not touched. Its current state is the block's initial
        state ``sys.x0``; its ``dt`` the block's sampling time.
    name : str, optional
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``u`` (if the model has an input) and ``y``; outputs ``theta[0..d-1]``,
        ``y_hat`` and ``e``; states ``theta[i]`` and ``m[j]`` (the registers). Pass
        ``X0=sys.x0`` to :func:`control.input_output_response`; run on the same samples, the
        block's ``theta`` outputs are the model's ``x`` before each sample and ``y_hat`` its
        predictions.

    Raises
    ------
    ParameterError
        If ``model`` is not a recursive polynomial model.
    SimulationError
        (during a simulation) If python-control hands the block a state it did not produce.

    Examples
    --------
    >>> import control
    >>> from rplik.polynomial import RecursiveARX
    >>> blk = polynomial_system(RecursiveARX(na=1, nb=1, dt=0.01))
    >>> blk.ninputs, blk.noutputs, blk.nstates, blk.dt
    (2, 4, 4, 0.01)
    >>> T = np.arange(5) * 0.01
    >>> u = np.ones(5); y = np.r_[0.0, np.cumsum(0.5 ** np.arange(4))]  # y = q^-1/(1-0.5q^-1) u
    >>> res = control.input_output_response(blk, T, [u, y], X0=blk.x0)
    >>> res.outputs.shape
    (4, 5)
    """
    if not isinstance(model, RecursivePolynomialModel):
        raise ParameterError(
            "The 'model' argument of polynomial_system must be a recursive polynomial model "
            f"(RecursiveARX, ...). Got {type(model).__name__} instead."
        )
    import control

    initial = copy.deepcopy(model)
    core = _Carried(initial)
    d = model.orders.n_params
    has_u = model.orders.has_input
    x0 = model.state()
    states = [f"theta[{i}]" for i in range(d)] + [f"m[{j}]" for j in range(x0.size - d)]

    def updfcn(t, x, inp, params):  # type: ignore[no-untyped-def]
        est = core.bring_to(np.asarray(x, dtype=float))
        est.update(float(inp[-1]), float(inp[0]) if has_u else None)
        return core.done(est)

    def outfcn(t, x, inp, params):  # type: ignore[no-untyped-def]
        y_hat = initial.prediction_from(x, float(inp[0]) if has_u else None)
        return np.concatenate([x[:d], [y_hat, float(inp[-1]) - y_hat]])

    sys = control.nlsys(
        updfcn,
        outfcn,
        inputs=["u", "y"] if has_u else ["y"],
        outputs=[f"theta[{i}]" for i in range(d)] + ["y_hat", "e"],
        states=states,
        dt=model.dt,
        name=name,
    )
    sys.x0 = x0
    return sys


class _Carried:
    """The block's copy of the model, run forward one sample after the other."""

    def __init__(self, initial: RecursivePolynomialModel) -> None:
        self.initial = initial
        self.model = copy.deepcopy(initial)
        self.x0 = initial.state()
        self.last = self.x0.copy()

    def bring_to(self, state: NDArray[np.float64]) -> RecursivePolynomialModel:
        if np.array_equal(state, self.last):
            return self.model
        if np.array_equal(state, self.x0):  # a new simulation from the start
            self.model = copy.deepcopy(self.initial)
            return self.model
        raise SimulationError(
            f"The block of a {type(self.initial).__name__} was handed a state it did not "
            "produce: it runs only forward from its initial state, one sample after the other."
        )

    def done(self, model: RecursivePolynomialModel) -> NDArray[np.float64]:
        self.last = model.state()
        return self.last.copy()
