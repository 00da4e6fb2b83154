"""Coverage of the recursive estimates' 2σ intervals over 30 seeds, with and without the profile.

The systems and settings of ``tests/polynomial/test_coverage.py`` (which asserts the "with"
column); this prints both columns, the figures ``docs/polynomial-models.md`` quotes.

Run: ``python docs/scripts/polynomial_coverage.py`` (about a minute on one core).
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from rplik.exceptions import StabilityWarning
from rplik.polynomial import RecursiveARMAX, RecursiveARX, RecursiveBJ, RecursiveOE
from tests.polynomial.systems import simulate

CLASSES = {"arx": RecursiveARX, "armax": RecursiveARMAX, "oe": RecursiveOE, "bj": RecursiveBJ}


def coverage(family: str, profile: tuple[float, float] | None) -> tuple[float, float]:
    """Fractions of ``|θ̂ - θ| / σ̂`` below 2 and below 1 over 30 seeds of 2,000 samples."""
    z = []
    for seed in range(30):
        r = simulate(family, seed, 2000)
        kw = {"P0": 10.0} if family in ("oe", "bj") else {}
        model = CLASSES[family](**r.orders, lam_profile=profile, **kw)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", StabilityWarning)
            model.batch_filter(r.y, r.u)
        z.append(np.abs(model.x - r.theta) / model.std_)
    z = np.array(z)
    return float(np.mean(z < 2.0)), float(np.mean(z < 1.0))


def main() -> None:
    print("| family | lam_profile | within 2σ | within 1σ |")
    print("|---|---|---|---|")
    for family in CLASSES:
        for profile in (None, (0.95, 0.995)):
            two, one = coverage(family, profile)
            print(f"| {family.upper()} | {profile} | {100 * two:.1f} % | {100 * one:.1f} % |")


if __name__ == "__main__":
    main()
