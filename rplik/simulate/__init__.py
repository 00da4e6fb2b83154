"""Closed-loop simulation of the RPP arm with its drives, and its encoder log.

The pieces live where their laws do: the loop builder in :mod:`rplik.ctrl.loop`, the fast
integrators in :mod:`rplik.ctrl.integrate`, the sensor model in :mod:`rplik.noise`, the
result and the log's header in :mod:`rplik.simulate.result`; :func:`simulate` joins them
(:mod:`rplik.simulate.core`). Everything is re-exported here.
"""

from rplik.ctrl.loop import closed_loop
from rplik.ctrl.plant import default_drives
from rplik.noise import SensorNoise
from rplik.simulate.core import CONTROLLERS, simulate
from rplik.simulate.result import LOG_COLUMNS, SimulationResult
from rplik.trajectory import demo_helix

__all__ = [
    "CONTROLLERS",
    "LOG_COLUMNS",
    "SensorNoise",
    "SimulationResult",
    "closed_loop",
    "default_drives",
    "demo_helix",
    "simulate",
]
