"""``simulate(bowler, mode)``: one run of a bowler, ``Simulator(bowler, mode, ...).run(observe="full")``.

The run and its observation belong to fastbowl.simulate.simulator (and .observe); this module is
the one-call entry point the CLI and the tests use, and re-exports the names callers of the
earlier ``api`` module read (SimulationResult, make_config, initial_state, RTOL, ATOL).
"""

from __future__ import annotations

import numpy as np

from fastbowl.simulate.observe import SimulationResult  # noqa: F401
from fastbowl.simulate.simulator import (ATOL, RTOL, Simulator, com_velocity,  # noqa: F401
                                         initial_state, make_config, muscle_arrays, release_rule)


def simulate(bowler, mode: str = "torque", *, method: str = "auto", rtol: float = RTOL,
             atol: float = ATOL, output_dt: float = 1e-3, after_release_s: float = 0.0,
             t_max: float | None = None, torques: np.ndarray | None = None, contact: bool = True,
             release: bool = True, y0: np.ndarray | None = None, hmax: float = 1e-3,
             max_steps: int = 2_000_000, observe: bool = True, muscles: bool | None = None,
             activations: dict | None = None, allow_out_of_bounds: bool = False) -> SimulationResult:
    """Simulate from front foot contact to ball release.

    mode: "angle" (every joint driven by its history; reports the torques the motion needs) or
    "torque" (the torque-driven joints free, moved by the torque generators and passive torques
    of the bowler's [torque] section with its activation profiles — or ``activations`` — and/or
    by ``torques``: rows of [t, tau_1..tau_13], Nm in the q-positive sense, linearly
    interpolated). ``muscles=False`` switches the generators off.
    """
    sim = Simulator(bowler, mode, method=method, rtol=rtol, atol=atol, output_dt=output_dt,
                    after_release_s=after_release_s, t_max=t_max, torques=torques,
                    contact=contact, release=release, hmax=hmax, max_steps=max_steps,
                    muscles=muscles, activations=activations,
                    allow_out_of_bounds=allow_out_of_bounds)
    return sim.run(y0=y0, observe="full" if observe else "none")
