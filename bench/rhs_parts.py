"""Where a torque-mode right-hand side goes: warm medians (µs per call, process CPU) of its parts
at the matched trial's initial state, each in its own compiled loop, printed as JSON.

    python bench/rhs_parts.py [--calls 2000] [--repeats 15]

set_state: free q, u into the full vectors, the trunk functions and the driven joints;
muscle_torques: anatomical angles, the 12 CC solves, the bowling-shoulder extensor and the
passive torques; free_system: kinematics, contact/spring/grip forces, M_r and F_r;
solve: the envelope Cholesky solve (free_system_and_solve minus free_system); rhs: the whole
right-hand side (integrator.rhs), an explicit evaluation; rhs_stage: the same as an implicit
stage of the IMEX pair (hg > 0: the CC stage solves, the implicit grip and wobbling stages),
grip_stage: what the grip stage adds (rhs_stage minus the same stage with the grip explicit),
and wobble_stage: what the wobbling stage adds (free.wobble_stage_system and _rates), at the
matched trial's state 50 ms after FFC (at the initial state every wobbling spring has zero
length and the stage skips them): rhs_stage_mid minus the same stage with the wobbling dampers
explicit.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

import numpy as np
from numba import njit

from fastbowl.simulate import integrator as I
from fastbowl.simulate.kernel import envelope_cholesky_solve, free_system


@njit
def _set_state(kd, sim, w, y, n):
    for _ in range(n):
        I.set_state(kd, sim, w, 0.01, y)


@njit
def _muscles(kd, sim, w, y, n):
    for _ in range(n):
        I.muscle_torques(sim, w, 0.01, y, 0.0)


@njit
def _free_system(kd, sim, w, x0, n):
    for _ in range(n):
        free_system(kd, w, x0, True, sim.contact_on)


@njit
def _system_solve(kd, sim, w, x0, n):
    nf = sim.free.shape[0]
    for _ in range(n):
        free_system(kd, w, x0, True, sim.contact_on)
        envelope_cholesky_solve(w.Mr, w.Fr, kd.env, nf, w.x, w.G)


@njit
def _rhs(kd, sim, w, y, x0, dy, n, muscles, hg):
    for _ in range(n):
        I.rhs(kd, sim, w, 0.01, y, x0, True, dy, hg, muscles)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--calls", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=15)
    args = ap.parse_args()
    from fastbowl.simulate.simulator import Simulator

    sim = Simulator("felton2014", "torque")
    kd, cfg, w = sim.observer.ft, sim.config, sim.work
    y = sim.initial_state()
    x0 = np.full(6, np.nan)
    dy = np.zeros_like(y)
    mus = sim.observer.muscles
    I.rhs(kd, cfg, w, 0.01, y, x0, True, dy, 0.0, mus)  # w at the state
    grip = cfg._replace(grip_implicit=False) if hasattr(cfg, "grip_implicit") else cfg
    wob = cfg._replace(wobble_implicit=False) if hasattr(cfg, "wobble_implicit") else cfg
    sim.run(observe="none")
    y_mid = sim.outputs.y[int(round(0.05 / (sim.outputs.t[1] - sim.outputs.t[0])))].copy()  # 50 ms
    parts = {
        "set_state": lambda n: _set_state(kd, cfg, w, y, n),
        "muscle_torques": lambda n: _muscles(kd, cfg, w, y, n),
        "free_system": lambda n: _free_system(kd, cfg, w, x0, n),
        "free_system_and_solve": lambda n: _system_solve(kd, cfg, w, x0, n),
        "rhs": lambda n: _rhs(kd, cfg, w, y, x0, dy, n, mus, 0.0),
        "rhs_stage": lambda n: _rhs(kd, cfg, w, y, x0, dy, n, mus, 1e-4),
        "rhs_stage_grip_explicit": lambda n: _rhs(kd, grip, w, y, x0, dy, n, mus, 1e-4),
        "rhs_stage_mid": lambda n: _rhs(kd, cfg, w, y_mid, x0, dy, n, mus, 1e-4),
        "rhs_stage_mid_wobble_explicit": lambda n: _rhs(kd, wob, w, y_mid, x0, dy, n, mus, 1e-4),
    }
    out = {}
    for name, f in parts.items():
        f(10)
        cpu = []
        for _ in range(args.repeats):
            c0 = time.process_time()
            f(args.calls)
            cpu.append((time.process_time() - c0) / args.calls * 1e6)
        out[name + "_us_cpu"] = round(statistics.median(cpu), 3)
    out["solve_us_cpu"] = round(out["free_system_and_solve_us_cpu"] - out["free_system_us_cpu"], 3)
    out["grip_stage_us_cpu"] = round(out["rhs_stage_us_cpu"] - out["rhs_stage_grip_explicit_us_cpu"], 3)
    out["wobble_stage_us_cpu"] = round(out["rhs_stage_mid_us_cpu"]
                                       - out["rhs_stage_mid_wobble_explicit_us_cpu"], 3)
    out["load_1min"] = round(os.getloadavg()[0], 2)
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
