"""Write tests/data/adaptive_reference.npz: short runs of the sampled adaptive loop.

Run from the repository root with the checkout of commit 6297736 in a folder (``git worktree add
/tmp/rplik-6297736 6297736``): ``python tests/data/make_adaptive_reference.py /tmp/rplik-6297736``.
That commit's controllers ran their per-sample step in numpy (before the compiled steps of
issue 19), so tests/test_adaptive_reference.py checks that the compiled controllers reproduce
the numpy ones. The earlier checkout runs with today's reference sampling
(``_old_checkout.use_reference_spline``, the fix of issue 24), so the stored runs differ from
that commit's only by it. Every 10th controller sample is stored. Without a folder, the
script runs this checkout (to see what the test compares).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
EARLIER = __name__ == "__main__" and len(sys.argv) > 1  # a folder holding another rplik
sys.path.insert(0, sys.argv[1] if EARLIER else str(REPO))

from rplik.simulate import make_scenario, simulate_adaptive  # noqa: E402
from rplik.trajectory import helix  # noqa: E402

DURATION = 3.0
LAWS = ("rls", "slotine-li")
EVERY = 10


def run(law: str):  # type: ignore[no-untyped-def]
    """The 3 s payload run of ``law`` (seed 0, half a count of position noise)."""
    tr = helix(duration=DURATION, rate_hz=1000.0)
    pay = make_scenario("payload", duration=DURATION)
    return simulate_adaptive(
        tr.t, tr.q, tr.qd, tr.qdd, adapt=law, scenario=pay, seed=0, position_noise=0.5
    )


def fields(res) -> dict[str, np.ndarray]:  # type: ignore[no-untyped-def]
    """What is stored of one run."""
    out = {
        "theta": res.theta[::EVERY],
        "q": res.log.q[::EVERY],
        "T_cmd": res.log.T_cmd[::EVERY],
        "alarms_t": np.array([ev.t for ev in res.events]),
    }
    if res.log.metadata["adaptive"]["law"] == "rls":  # the others have no innovations
        out["innovations"] = res.innovations[::EVERY]
        out["statistic"] = res.statistic[::EVERY]
    return out


if __name__ == "__main__":
    if EARLIER:
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        from _old_checkout import use_reference_spline

        print("reference spline patched into", use_reference_spline())
    arrays = {f"{law}/{k}": v for law in LAWS for k, v in fields(run(law)).items()}
    np.savez_compressed(REPO / "tests" / "data" / "adaptive_reference.npz", **arrays)
