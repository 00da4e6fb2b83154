"""Closed-loop simulation of a robot (the RPP arm or any serial robot) with its drives, and its log.

The pieces live where their laws do: the loop builder in :mod:`rplik.ctrl.loop`, the fast
integrators in :mod:`rplik.ctrl.integrate`, the sensor model in :mod:`rplik.noise`, the
result and the log's header in :mod:`rplik.simulate.result`; :func:`simulate` joins them
(:mod:`rplik.simulate.core`). :func:`simulate_adaptive` runs adaptive computed torque in the
sampled loop (:mod:`rplik.simulate.adaptive`) in the scenarios of
:mod:`rplik.simulate.scenarios`. Everything is re-exported here.
"""

from rplik.ctrl.loop import closed_loop
from rplik.ctrl.plant import default_drives
from rplik.noise import SensorNoise
from rplik.simulate.adaptive import ADAPT_LAWS, AdaptiveResult, simulate_adaptive
from rplik.simulate.core import CONTROLLERS, FEEDBACK, simulate
from rplik.simulate.reference import fourier_reference
from rplik.simulate.result import LOG_COLUMNS, SimulationResult, log_columns
from rplik.simulate.scenarios import SCENARIOS, Scenario, make_scenario
from rplik.trajectory import demo_helix

__all__ = [
    "ADAPT_LAWS",
    "CONTROLLERS",
    "FEEDBACK",
    "LOG_COLUMNS",
    "SCENARIOS",
    "AdaptiveResult",
    "Scenario",
    "SensorNoise",
    "SimulationResult",
    "closed_loop",
    "default_drives",
    "demo_helix",
    "fourier_reference",
    "log_columns",
    "make_scenario",
    "simulate",
    "simulate_adaptive",
]
