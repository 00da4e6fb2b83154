"""What the forgetting-factor least squares share: their hyper-parameters and their gains.

:class:`~rplik.filters.RecursiveLeastSquares` (explicit ``P``), its PSO-tuned subclass and
:class:`~rplik.filters.SquareRootRLS` (a factor of ``P``) are one estimator computed two ways:
the same constructor, the same ``lam`` and ``max_trace`` (retuned alone, from the next step on,
so a forgetting profile can change ``lam`` every sample) and the same checks.
"""

from __future__ import annotations

from typing import Any

from numpy.typing import ArrayLike

from rplik._validation import check_in_interval, check_positive
from rplik.exceptions import ParameterError
from rplik.filters._estimator import Estimator
from rplik.filters._params import HyperParameter

__all__ = ["ForgettingLS"]


class ForgettingLS(Estimator):
    """Base of the least squares with a forgetting factor (not public)."""

    __slots__ = ()

    lam = HyperParameter("Forgetting factor in (0, 1] as given by the user.")
    P0 = HyperParameter("Initial covariance as given by the user.")
    x0 = HyperParameter("Initial estimate as given by the user (None: zeros).")
    max_trace = HyperParameter("Anti-windup bound on trace(P) (None: off).")

    #: Gains a running loop retunes alone (a forgetting profile changes ``lam`` every sample):
    #: only they are checked and replaced, not the layout, the prior or the workspaces.
    _gains = frozenset({"lam", "max_trace"})

    def __init__(
        self,
        dim_x: int,
        dim_z: int = 1,
        *,
        lam: float = 1.0,
        P0: Any = 1000.0,
        x0: ArrayLike | None = None,
        shared_regressor: bool = False,
        max_trace: float | None = None,
    ) -> None:
        super().__init__(
            dim_x=dim_x,
            dim_z=dim_z,
            lam=lam,
            P0=P0,
            x0=x0,
            shared_regressor=shared_regressor,
            max_trace=max_trace,
        )

    def _run_lam(self) -> float:
        """The forgetting factor the filter runs with (the user's ``lam`` here)."""
        return self.lam

    def _checked_gains(self, owner: str) -> tuple[float, float]:
        """``(lam, max_trace)`` validated (``max_trace`` 0 when off)."""
        lam_in = self._run_lam()
        if isinstance(lam_in, (str, bytes)):  # float("0.9") would accept it silently
            raise ParameterError(
                f"The 'lam' parameter of {owner} must be a float in (0, 1]. Got {lam_in!r} instead."
            )
        lam = check_in_interval(lam_in, "lam", 0.0, 1.0, owner, closed="right")
        max_trace = (
            0.0 if self.max_trace is None else check_positive(self.max_trace, "max_trace", owner)
        )
        return lam, max_trace
