"""Simulated ARX, ARMAX, OE and BJ systems: the recursive estimates lie within 2σ of the truth.

Over 30 seeds each, ``(θ̂ - θ) / σ̂`` with ``σ̂`` the model's own ``std_`` (``noise_variance_ × P``)
should behave like a standard normal: about 95 % of the entries within 2 and 68 % within 1.
The test asks for at least 85 % within 2σ (the uncertainty is not understated) and at most
90 % within 1σ (nor overstated). ARX runs plain RLS at λ = 1; ARMAX, OE and BJ, which start
cold with a regressor built from poor estimates, run the forgetting profile (0.95, 0.995)
(``rplik.polynomial.recursive``), as practice recommends: without it the transient of the
first samples stays in ``P`` (2σ coverage 91 %, 88 % and 57 % on this test's data;
``python docs/scripts/polynomial_coverage.py`` prints both columns).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from rplik.exceptions import StabilityWarning
from rplik.polynomial import RecursiveARMAX, RecursiveARX, RecursiveBJ, RecursiveOE
from tests.polynomial.systems import simulate

CASES = {
    "arx": lambda o: RecursiveARX(**o),
    "armax": lambda o: RecursiveARMAX(**o, lam_profile=(0.95, 0.995)),
    "oe": lambda o: RecursiveOE(**o, P0=10.0, lam_profile=(0.95, 0.995)),
    "bj": lambda o: RecursiveBJ(**o, P0=10.0, lam_profile=(0.95, 0.995)),
}


@pytest.mark.slow
@pytest.mark.parametrize("family", list(CASES))
def test_recursive_estimates_within_two_sigma_over_30_seeds(family, record_property):
    z = []
    for seed in range(30):
        r = simulate(family, seed, 2000)
        model = CASES[family](r.orders)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", StabilityWarning)
            model.batch_filter(r.y, r.u)
        z.append((model.x - r.theta) / model.std_)
    z = np.abs(np.array(z))
    within2, within1 = float(np.mean(z < 2.0)), float(np.mean(z < 1.0))
    record_property("coverage", {"2sigma": within2, "1sigma": within1})
    assert within2 >= 0.85, (within2, z.max(axis=0))
    assert within1 <= 0.90, within1
