"""The first run after an install: the core's kernels compiled in parallel child processes.

With numba's cache empty, the first ``Simulator`` (and so the first ``fastbowl simulate``)
compiles the core: ~20 s of compile CPU in one process. The kernels that compiled code calls
through ``jitcache.call`` are compiled in their own modules and reach each other by symbol, so
each can be compiled without the others: ``precompile(simulator)`` splits them over two child
processes (``PARTS``), each compiling its part into numba's cache while the kernels of the
other part are only declared (``jitcache.deferred``), then the parent loads them all from the
cache. Wall time, not CPU, is what it saves: the children each import the package, and the
small helpers both parts call are compiled in each.

It is off unless the environment sets ``FASTBOWL_PARALLEL_JIT=1``: measured on the 2-CPU
machine this was written on, it never won (docs/simulator.md, "Figures, compile once": the two
children's wall time never fell below their CPU time). With it on, it runs where numba's cache
holds no ``integrate`` for this configuration, the machine has at least two CPUs and the
process is not itself a child (checked once per process and configuration). A child that
fails leaves the rest to the parent's own compilation (the result is the same; only the time
differs).
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
import tempfile
import warnings

import numpy as np
from numba import typeof
from numba.core import types

from fastbowl.muscles.model import initial_cc_kernel
from fastbowl.simulate import integrator as I
from fastbowl.simulate import jitcache
from fastbowl.simulate import observe as O

_CHILD = "FASTBOWL_PRECOMPILE_CHILD"
_CHECKED: set = set()  # the configurations wanted() has looked at in this process


def kernels(simulator) -> dict[str, tuple]:
    """Each compiled kernel a run of ``simulator`` calls, with the argument types it is called
    with ({"module.name": (dispatcher, argtypes)}): the integration's (integrator.kernel_types)
    and the summary observation's (observe.kernel_types), typed from the Simulator's arrays."""
    obs = simulator.observer
    ks = I.kernel_types(obs.ft, simulator.config, simulator.work, simulator.tableau,
                        simulator.settings, simulator.outputs, simulator.scratch, obs.muscles)
    ks.update(O.kernel_types(obs, simulator.config, simulator.work))
    if simulator.config.muscles_on:  # the initial state's CC angles (simulator.initial_state)
        a1, a2 = typeof(np.zeros(1)), typeof(np.zeros((1, 1)))
        ks[initial_cc_kernel] = (types.float64, a1, a1, a2, a2, a1)
    return {f"{d.py_func.__module__}.{d.py_func.__qualname__}": (d, args)
            for d, args in ks.items()}


#: the two children's kernels, balanced by their compile CPU (bench/jit_profile.py); the summary
#: observation's sample_states (~7 s with free_kinematics) is left to the process that runs it
#: (``fastbowl simulate`` observes in full and never compiles it)
PARTS = (("fastbowl.simulate.free.free_system", "fastbowl.simulate.integrator.integrate",
          "fastbowl.forces.contact.contact_update", "fastbowl.forces.contact.initial_contact",
          "fastbowl.simulate.integrator._hermite", "fastbowl.muscles.model.initial_cc_kernel",
          "fastbowl.simulate.observe.front_peak"),
         ("fastbowl.simulate.integrator.muscle_torques", "fastbowl.simulate.free.grip_stage",
          "fastbowl.simulate.integrator.rhs", "fastbowl.simulate.integrator._step",
          "fastbowl.simulate.integrator.release_g", "fastbowl.simulate.penalties.penalty_values"))


def _cached(disp, argtypes) -> bool:
    """Whether numba's cache holds ``disp`` for ``argtypes`` (True if that cannot be told)."""
    try:
        c = disp._cache
        return c._index_key(argtypes, disp.targetctx.codegen()) in c._cache_file._load_index()
    except Exception:  # noqa: BLE001 - numba internals: never precompile on doubt
        return True


def wanted(simulator) -> bool:
    """Whether precompile(simulator) would start children (see the module docstring). Checked
    once per process and configuration (with or without torque generators)."""
    if os.environ.get(_CHILD) or os.environ.get("FASTBOWL_PARALLEL_JIT") != "1":
        return False
    if (os.cpu_count() or 1) < 2:
        return False
    key = simulator.observer.muscles is None
    if key in _CHECKED:
        return False
    _CHECKED.add(key)
    args = I.kernel_types(simulator.observer.ft, simulator.config, simulator.work,
                          simulator.tableau, simulator.settings, simulator.outputs,
                          simulator.scratch, simulator.observer.muscles)[I.integrate]
    return not _cached(I.integrate, args)


def precompile(simulator) -> bool:
    """Compile the kernels of a run of ``simulator`` into numba's cache in two child processes,
    if wanted(simulator); returns whether it did (every child exited cleanly)."""
    if not wanted(simulator):
        return False
    state = pickle.dumps(simulator)
    env = dict(os.environ, **{_CHILD: "1"})
    procs = []
    for part in range(len(PARTS)):
        err = tempfile.TemporaryFile()
        p = subprocess.Popen([sys.executable, "-c", "from fastbowl.simulate.precompile import "
                              f"child; child({part})"], stdin=subprocess.PIPE,
                             stdout=subprocess.DEVNULL, stderr=err, env=env)
        p.stdin.write(state)
        p.stdin.close()
        procs.append((p, err))
    ok = True
    for p, err in procs:  # wait for every child (none left running), then report failures
        if p.wait() != 0:
            ok = False
            err.seek(0)
            tail = err.read().decode(errors="replace").strip().splitlines()[-3:]
            warnings.warn("fastbowl: a parallel compilation child failed (the run compiles "
                          "what is missing itself): " + " | ".join(tail), RuntimeWarning,
                          stacklevel=2)
        err.close()
    return ok


def child(part: int) -> None:
    """A child's work: the Simulator pickled on stdin, its part of kernels() compiled."""
    simulator = pickle.loads(sys.stdin.buffer.read())  # a Simulator: prepared, not compiled
    ks = kernels(simulator)
    mine = [n for n in PARTS[part] if n in ks]
    jitcache.defer(set(ks) - set(mine))
    for name in mine:
        disp, args = ks[name]
        disp.compile(args)

