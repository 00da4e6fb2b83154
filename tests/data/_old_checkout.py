"""Run an earlier rplik checkout with today's reference sampling, to write a stored reference.

The stored references of tests/test_simulate_reference.py and tests/test_adaptive_reference.py
are runs of rplik as it was before a restructuring (the commits their scripts name), so that the
tests compare today's code with the code it replaced. Those checkouts read the reference
trajectory with a plain ``scipy.interpolate.CubicSpline``, whose values at the knots carry
rounding residues whose sign depends on the SciPy release (issue 24). :func:`use_reference_spline`
replaces it, in the modules of the earlier checkout that build one, by today's
:class:`rplik.ctrl.reference.ReferenceSpline` loaded from this repository's file, so the stored
runs differ from the earlier code only by that fix.
"""

from __future__ import annotations

import importlib
import importlib.util
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

#: The modules of the earlier checkouts that build a spline of the reference.
SPLINE_MODULES = ("rplik.simulate", "rplik.simulate.adaptive", "rplik.ctrl.integrate")


def use_reference_spline() -> list[str]:
    """Patch ``CubicSpline`` in the imported checkout's modules; the names of those patched."""
    spec = importlib.util.spec_from_file_location(
        "_today_reference", REPO / "rplik" / "ctrl" / "reference.py"
    )
    assert spec is not None and spec.loader is not None
    today = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(today)

    def spline(t, values, axis=0):  # type: ignore[no-untyped-def]
        assert axis == 0, "the earlier checkouts build their splines along axis 0"
        return today.ReferenceSpline(t, values)

    patched = []
    for name in SPLINE_MODULES:
        try:
            module = importlib.import_module(name)
        except ImportError:
            continue
        if hasattr(module, "CubicSpline"):
            module.CubicSpline = spline
            patched.append(name)
    return patched
