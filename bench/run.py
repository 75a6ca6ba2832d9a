"""Simulator benchmark: prints one JSON object (medians; single core unless stated).

    python bench/run.py [--runs 20]

rhs_us: one right-hand side (kinematics, forces, mass matrix, reduction, solve) of the
torque-driven model with its muscles, warm. simulate_angle_ms / simulate_torque_ms: one
reference simulation from front foot contact to ball release (both modes release when the bowling
shoulder reaches the bowler's release angle; torque mode is the matched trial, Appendix 11
activations), integration only; the built-in bowler holds its front MTP locked (README), and
simulate_torque_spring_mtp_ms is the same run with the thesis's 95868 Nm/rad MTP spring.
run_overhead_ms / run_overhead_angle_ms: a prepared Simulator's run(observe="summary") wall time
minus its integration (initial state, parameter set-up, the compiled summary observation and the
penalty quantities). sims_per_s_all_cores / sims_per_s_all_cores_torque: angle- / torque-mode
runs per second of prepared simulators, one process per core (each builds its Simulator once).
Both wall and process-CPU medians are printed: on a shared machine the CPU figure is the
steadier one.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import platform
import statistics
import time

import numpy as np


def _rhs_us(n_calls: int, repeats: int):
    from numba import njit

    from fastbowl.bowler import load_bowler
    from fastbowl.model import build_model
    from fastbowl.simulate import api
    from fastbowl.simulate import integrator as I
    from fastbowl.simulate.kernel import free_tables, new_work

    b = load_bowler("felton2014")
    out = {}
    for mode in ("torque", "angle"):
        m = build_model(b, mode)
        sim = api.make_config(m, mode, None, True)
        w = new_work()
        y = api.initial_state(m, sim, w)
        ft = free_tables(m.kd, sim.free, sim.driven)
        dy = np.zeros_like(y)
        x0 = np.full(6, np.nan)

        @njit
        def loop(kd, sim, w, y, x0, dy, n, muscles):
            for _ in range(n):
                I.rhs(kd, sim, w, 0.01, y, x0, True, dy, 0.0, muscles)

        muscles = I.muscles_arg(sim)
        loop(ft, sim, w, y, x0, dy, 10, muscles)
        wall, cpu = [], []
        for _ in range(repeats):
            t0, c0 = time.perf_counter(), time.process_time()
            loop(ft, sim, w, y, x0, dy, n_calls, muscles)
            wall.append((time.perf_counter() - t0) / n_calls * 1e6)
            cpu.append((time.process_time() - c0) / n_calls * 1e6)
        out[mode] = (statistics.median(wall), statistics.median(cpu))
    return out


def _spring_bowler():
    """The built-in bowler with the thesis's front MTP spring instead of the locked joint."""
    import copy

    from fastbowl.bowler import Bowler, load_bowler

    d = copy.deepcopy(load_bowler("felton2014").data)
    d["torque"]["passive"]["front_mtp_model"] = "spring"
    return Bowler(data=d, path="felton2014 (front MTP spring)", name="felton2014-spring")


def _sim_ms(mode: str, runs: int, t_max: float | None, bowler=None):
    from fastbowl.bowler import load_bowler
    from fastbowl.simulate import simulate

    b = bowler if bowler is not None else load_bowler("felton2014")
    simulate(b, mode, observe=False, t_max=t_max)  # warm (JIT)
    wall, cpu, rhs = [], [], 0
    for _ in range(runs):
        c0 = time.process_time()
        r = simulate(b, mode, observe=False, t_max=t_max)
        cpu.append((time.process_time() - c0) * 1e3)
        wall.append(r.summary["wall_time_s"] * 1e3)
        rhs = r.summary["rhs_evaluations"]
        released = r.summary["released"]
        t_end = r.summary["release_time_s"] or r.summary["end_time_s"]
    return statistics.median(wall), statistics.median(cpu), rhs, released, t_end


def _overhead_ms(mode: str, runs: int):
    """Median of run(observe="summary") wall minus its integration wall, ms."""
    from fastbowl.simulate.simulator import Simulator

    sim = Simulator("felton2014", mode)
    sim.run()
    over = []
    for _ in range(runs):
        t0 = time.perf_counter()
        r = sim.run()
        over.append((time.perf_counter() - t0 - r.summary["wall_time_s"]) * 1e3)
    return statistics.median(over)


_SIM = {}


def _one(mode):
    # a study prepares its simulator once and runs it many times: so does each worker here
    from fastbowl.simulate.simulator import Simulator

    if mode not in _SIM:
        _SIM[mode] = Simulator("felton2014", mode)
    return _SIM[mode].run().summary["released"]


def _throughput(n: int, mode: str) -> float:
    ctx = mp.get_context("fork")
    procs = os.cpu_count() or 1
    with ctx.Pool(procs) as pool:
        pool.map(_one, [mode] * procs)  # warm each worker
        t0 = time.perf_counter()
        pool.map(_one, [mode] * n, chunksize=1)
        return n / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=20)
    args = ap.parse_args()
    t0 = time.perf_counter()
    from fastbowl.simulate import simulate

    simulate("felton2014", "angle", observe=False)
    first = time.perf_counter() - t0
    rhs = _rhs_us(2000, 15)
    a_wall, a_cpu, a_rhs, a_rel, a_t = _sim_ms("angle", args.runs, None)
    t_wall, t_cpu, t_rhs, t_rel, t_t = _sim_ms("torque", args.runs, None)
    s_wall, s_cpu, s_rhs, _, _ = _sim_ms("torque", max(5, args.runs // 4), None, _spring_bowler())
    out = {
        "rhs_us": round(rhs["torque"][0], 2),
        "rhs_us_cpu": round(rhs["torque"][1], 2),
        "rhs_angle_mode_us": round(rhs["angle"][0], 2),
        "rhs_angle_mode_us_cpu": round(rhs["angle"][1], 2),
        "simulate_angle_ms": round(a_wall, 2),
        "simulate_angle_ms_cpu": round(a_cpu, 2),
        "simulate_angle_rhs_evaluations": a_rhs,
        "simulate_angle_released": a_rel,
        "simulate_torque_ms": round(t_wall, 2),
        "simulate_torque_ms_cpu": round(t_cpu, 2),
        "simulate_torque_rhs_evaluations": t_rhs,
        "simulate_torque_released": t_rel,
        "simulate_torque_spring_mtp_ms": round(s_wall, 2),
        "simulate_torque_spring_mtp_ms_cpu": round(s_cpu, 2),
        "simulate_torque_spring_mtp_rhs_evaluations": s_rhs,
        "simulated_duration_angle_s": a_t,
        "simulated_duration_torque_s": t_t,
        "run_overhead_ms": round(_overhead_ms("torque", args.runs), 3),
        "run_overhead_angle_ms": round(_overhead_ms("angle", args.runs), 3),
        "sims_per_s_all_cores": round(_throughput(8 * (os.cpu_count() or 1), "angle"), 2),
        "sims_per_s_all_cores_torque": round(_throughput(8 * (os.cpu_count() or 1), "torque"), 2),
        "first_simulation_s_incl_import_and_jit_load": round(first, 2),
        "runs": args.runs,
        "cpu_count": os.cpu_count(),
        "load_average_1min": os.getloadavg()[0],
        "machine": platform.machine(),
        "python": platform.python_version(),
    }
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
