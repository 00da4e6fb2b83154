"""One law, two engines: a plain numpy function and its compiled twin for an inner loop.

rplik writes each physical law once, as a plain function of floats or arrays with numpy
semantics (the transmission's efficiency, the drive lag, the arm's inertia and bias, ...).
Vectorised callers run it as it is, on ``(n, 3)`` arrays; a compiled inner loop (the
sampled-data plant, the controller's per-sample step) calls :func:`law_kernel` of the *same*
function, compiled by numba for scalars. There is no second copy of the law to keep in step.

numba's ``exp`` and ``tanh`` are not numpy's (numpy dispatches to its own SIMD versions), so
the compiled twin can differ from the numpy function in the last bit (2.2e-16 relative on the
efficiency law): tests compare the two at a relative tolerance of a few ulps, never bit for bit.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

from numba import njit

__all__ = ["law_kernel"]

F = TypeVar("F", bound=Callable[..., object])


def law_kernel(law: F) -> F:
    """The compiled twin of a law written with numpy: ``numba.njit`` with rplik's options.

    Compiled lazily, for the argument types of its first call, and cached on disk
    (``cache=True``) so that later processes load it instead of compiling; ``nogil`` lets
    threads run it in parallel; ``error_model="numpy"`` makes a division by zero give inf or
    nan as numpy does, instead of raising.

    Parameters
    ----------
    law : callable
        A module-level function of floats or arrays that numba's nopython mode can compile.

    Returns
    -------
    callable
        The compiled function (a numba dispatcher), callable from Python and from other
        compiled functions.

    Examples
    --------
    >>> import numpy as np
    >>> from rplik.drives.transmission import smooth_efficiency
    >>> fast = law_kernel(smooth_efficiency)
    >>> args = (-12.0, np.log(0.9), 5.0)
    >>> bool(abs(fast(*args) - smooth_efficiency(*args)) < 1e-15)
    True
    """
    return njit(cache=True, nogil=True, error_model="numpy")(law)  # type: ignore[return-value]
