"""One state on the full-coordinate path, for the observation of a simulation's output.

The integration runs on the free-coordinate path (kernel.free_dynamics); the output needs what
only the full path gives -- full rows of M and F for the torques the driven joints need -- so it
evaluates kinematics, assemble, reduce_system and cholesky_solve, inlined here into one compiled
function (each separately compiled function costs seconds of JIT for its tuple arguments).
"""

from __future__ import annotations

from numba import njit

from fastbowl.simulate.integrator import _torques, set_state
from fastbowl.simulate.kernel import assemble, cholesky_solve, kinematics, reduce_system


@njit(cache=True)
def sample_full(kd, sim, w, t, y, x0, ball_on):
    """At (t, y): w.q, w.u, kinematics, the table torques in w.tau, the full M and F in w.M, w.F,
    and the free accelerations (state order) in w.x[:nf]. ``kd`` is the model's KernelData.
    Returns False if the reduced mass matrix could not be factorised."""
    nf = sim.free.shape[0]
    set_state(kd, sim, w, t, y)
    kinematics(kd, w)
    _torques(sim, t, w.tau)
    assemble(kd, w, x0, ball_on, sim.contact_on)
    reduce_system(w, sim.free, nf, sim.driven, sim.driven.shape[0])
    return cholesky_solve(w.Mr, w.Fr, nf, w.x)
