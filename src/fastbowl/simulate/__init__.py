"""Simulation: the compiled core, the integrator, the prepared ``Simulator`` and ``simulate``."""

from fastbowl.simulate.jitcache import ensure_fresh

ensure_fresh()

from fastbowl.simulate.api import simulate  # noqa: E402
from fastbowl.simulate.observe import SimulationResult  # noqa: E402
from fastbowl.simulate.simulator import Simulator  # noqa: E402

__all__ = ["SimulationResult", "Simulator", "simulate"]
