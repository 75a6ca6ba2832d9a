"""Simulation: the compiled core, the integrator and the Python entry point ``simulate``."""

from fastbowl.simulate.jitcache import ensure_fresh

ensure_fresh()

from fastbowl.simulate.api import SimulationResult, simulate  # noqa: E402

__all__ = ["SimulationResult", "simulate"]
