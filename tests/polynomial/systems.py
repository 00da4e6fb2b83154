"""Simulated polynomial systems of known parameters, one per family, seeded."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import lfilter

#: True parameters in θ's order [a, b, c, d, f] of each family, and the noise polynomials.
TRUE = {
    "arx": {"orders": {"na": 2, "nb": 2, "nk": 1}, "theta": [-1.5, 0.7, 1.0, 0.5]},
    "armax": {"orders": {"na": 2, "nb": 2, "nc": 1, "nk": 1}, "theta": [-1.5, 0.7, 1.0, 0.5, 0.5]},
    "oe": {"orders": {"nb": 2, "nf": 2, "nk": 1}, "theta": [1.0, 0.5, -1.5, 0.7]},
    "bj": {
        "orders": {"nb": 2, "nc": 1, "nd": 1, "nf": 2, "nk": 1},
        "theta": [1.0, 0.5, 0.3, -0.8, -1.5, 0.7],
    },
}


@dataclass(frozen=True)
class Record:
    """One simulated record: input, output, noise, true parameters."""

    family: str
    orders: dict
    theta: np.ndarray
    u: np.ndarray
    y: np.ndarray
    e: np.ndarray


def simulate(family: str, seed: int, n: int, sigma: float = 0.2) -> Record:
    """``n`` samples of the family's true system, white unit input, noise of std ``sigma``.

    The systems share ``B = q⁻¹ + 0.5 q⁻²`` and the denominator ``1 - 1.5 q⁻¹ + 0.7 q⁻²``
    (poles 0.75 ± 0.37j); ARMAX adds ``C = 1 + 0.5 q⁻¹``, BJ the noise ``(1 + 0.3 q⁻¹) /
    (1 - 0.8 q⁻¹)``.
    """
    rng = np.random.default_rng(seed)
    u = rng.normal(size=n)
    e = sigma * rng.normal(size=n)
    B, den = [0.0, 1.0, 0.5], [1.0, -1.5, 0.7]
    if family == "arx":
        y = lfilter(B, den, u) + lfilter([1.0], den, e)
    elif family == "armax":
        y = lfilter(B, den, u) + lfilter([1.0, 0.5], den, e)
    elif family == "oe":
        y = lfilter(B, den, u) + e
    else:
        y = lfilter(B, den, u) + lfilter([1.0, 0.3], [1.0, -0.8], e)
    spec = TRUE[family]
    return Record(family, dict(spec["orders"]), np.array(spec["theta"]), u, y, e)
