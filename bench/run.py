"""Simulator benchmark: prints one JSON object (medians; single core unless stated).

    python bench/run.py [--runs 20]

rhs_us: one right-hand side (kinematics, forces, mass matrix, reduction, solve) of the
torque-driven model with its muscles, warm; rhs_stage_us: the same as an implicit stage of the
IMEX pair (hg > 0: the CC stage solves and the implicit grip stage, free.grip_stage). simulate_angle_ms / simulate_torque_ms: one
reference simulation from front foot contact to ball release (both modes release when the bowling
shoulder reaches the bowler's release angle; torque mode is the matched trial, Appendix 11
activations), integration only; the built-in bowler holds its front MTP locked (README), and
simulate_torque_spring_mtp_ms is the same run with the thesis's 95868 Nm/rad MTP spring.
run_overhead_ms / run_overhead_angle_ms: a prepared Simulator's run(observe="summary") wall time
minus its integration (initial state, parameter set-up, the compiled summary observation and the
penalty quantities); the _cpu figures: thread CPU of each run minus that of its own integrate()
call (at least 40 runs). sims_per_s_all_cores / sims_per_s_all_cores_torque: angle- / torque-mode
runs per second of prepared simulators, one process per core (each builds its Simulator once).
Both wall and process-CPU medians are printed: on a shared machine the CPU figure is the
steadier one; ``load_1min`` gives the 1-minute load average at the start of each figure.

    python bench/run.py --fresh-jit

also measures the first ``fastbowl simulate`` (torque, the CLI's default) after a fresh install:
every ``*.nbi``/``*.nbc`` under src/fastbowl and the kernel stamp deleted first, in a fresh
interpreter (``first_run_s``: wall; ``first_run_s_cpu``: the child's user + system CPU, its own
children's included; the same figures also as ``fresh_install_first_simulate_s`` / ``_cpu_s``),
before the other figures (which then compile what they use). ``FASTBOWL_PARALLEL_JIT=1`` in
the environment measures it compiling in two child processes (fastbowl.simulate.precompile;
off by default).

    python bench/run.py --baseline PATH [--fresh-jit]

runs the same measurements on the tree at PATH (a worktree of the commit to compare with, e.g.
``git worktree add --detach ../base COMMIT``; its src/ goes first on PYTHONPATH, the
interpreter and this script are this tree's), this tree first, then that one, back to back in
child processes, and prints {"this": ..., "baseline": ..., "ratio": this / baseline}.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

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
        def loop(kd, sim, w, y, x0, dy, n, muscles, hg):
            for _ in range(n):
                I.rhs(kd, sim, w, 0.01, y, x0, True, dy, hg, muscles)

        muscles = I.muscles_arg(sim)
        # hg = 0: an explicit evaluation; torque mode also an IMEX stage (hg > 0: the CC
        # stage solves and, where the integrator has it, the implicit grip stage)
        for key, hg in ((mode, 0.0),) + (((mode + "_stage", 1e-4),) if mode == "torque" else ()):
            loop(ft, sim, w, y, x0, dy, 10, muscles, hg)
            wall, cpu = [], []
            for _ in range(repeats):
                t0, c0 = time.perf_counter(), time.process_time()
                loop(ft, sim, w, y, x0, dy, n_calls, muscles, hg)
                wall.append((time.perf_counter() - t0) / n_calls * 1e6)
                cpu.append((time.process_time() - c0) / n_calls * 1e6)
            out[key] = (statistics.median(wall), statistics.median(cpu))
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
    """Medians of run(observe="summary") minus its own integration, ms: (wall - integration
    wall, thread CPU of run() - thread CPU of the integrate() call inside it, per run)."""
    from fastbowl.simulate import integrator as I
    from fastbowl.simulate.simulator import Simulator

    sim = Simulator("felton2014", mode)
    sim.run()
    # Simulator.run calls integrate's compiled entry point, sim._integrate (older trees: the
    # module's I.integrate): wrapped to time the integration's own thread CPU
    own = getattr(sim, "_integrate", None) is not None
    integrate = sim._integrate if own else I.integrate
    inner = [0.0]

    def timed(*args):
        c0 = time.thread_time()
        r = integrate(*args)
        inner[0] = time.thread_time() - c0
        return r

    if own:
        sim._integrate = timed
    else:
        I.integrate = timed
    over, cpu = [], []
    try:
        for _ in range(max(runs, 40)):
            t0, c0 = time.perf_counter(), time.thread_time()
            r = sim.run()
            cpu.append(time.thread_time() - c0 - inner[0])
            over.append((time.perf_counter() - t0 - r.summary["wall_time_s"]) * 1e3)
    finally:
        if own:
            sim._integrate = integrate
        else:
            I.integrate = integrate
    return statistics.median(over), statistics.median(cpu) * 1e3


def _clear_caches(src: Path) -> int:
    n = 0
    for pat in ("*.nbi", "*.nbc"):
        for f in (src / "fastbowl").rglob(pat):
            f.unlink()
            n += 1
    (src / "fastbowl" / "simulate" / "__pycache__" / "fastbowl-kernel.stamp").unlink(
        missing_ok=True)
    return n


def _fresh_jit(src: Path):
    """First ``fastbowl simulate`` (torque) with every numba cache of the tree deleted:
    (wall s, child user + system CPU s, cache files deleted)."""
    n = _clear_caches(src)
    out = Path(tempfile.mkdtemp(prefix="fastbowl-bench-"))
    env = dict(os.environ, PYTHONPATH=str(src))
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", "import sys; from fastbowl.cli import main; "
                    "sys.exit(main())", "simulate", "--out", str(out / "run")],
                   check=True, env=env, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    shutil.rmtree(out, ignore_errors=True)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return wall, cpu, n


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


def _load() -> float:
    return round(os.getloadavg()[0], 2)


def measure(runs: int, fresh_jit: bool) -> dict:
    import fastbowl

    src = Path(fastbowl.__file__).resolve().parent.parent
    load = {}
    out = {}
    if fresh_jit:
        load["fresh_jit"] = _load()
        wall, cpu, n = _fresh_jit(src)
        out["first_run_s"] = round(wall, 2)
        out["first_run_s_cpu"] = round(cpu, 2)
        out["fresh_install_first_simulate_s"] = round(wall, 2)
        out["fresh_install_first_simulate_cpu_s"] = round(cpu, 2)
        out["fresh_install_cache_files_deleted"] = n
    load["first_simulation"] = _load()
    t0 = time.perf_counter()
    from fastbowl.simulate import simulate

    simulate("felton2014", "angle", observe=False)
    first = time.perf_counter() - t0
    load["rhs"] = _load()
    rhs = _rhs_us(2000, 15)
    load["simulate"] = _load()
    a_wall, a_cpu, a_rhs, a_rel, a_t = _sim_ms("angle", runs, None)
    t_wall, t_cpu, t_rhs, t_rel, t_t = _sim_ms("torque", runs, None)
    s_wall, s_cpu, s_rhs, _, _ = _sim_ms("torque", max(5, runs // 4), None, _spring_bowler())
    load["run_overhead"] = _load()
    o_wall, o_cpu = _overhead_ms("torque", runs)
    oa_wall, oa_cpu = _overhead_ms("angle", runs)
    load["throughput"] = _load()
    n_par = 8 * (os.cpu_count() or 1)
    out.update({
        "rhs_us": round(rhs["torque"][0], 2),
        "rhs_us_cpu": round(rhs["torque"][1], 2),
        "rhs_stage_us": round(rhs["torque_stage"][0], 2),
        "rhs_stage_us_cpu": round(rhs["torque_stage"][1], 2),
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
        "run_overhead_ms": round(o_wall, 3),
        "run_overhead_ms_cpu": round(o_cpu, 3),
        "run_overhead_angle_ms": round(oa_wall, 3),
        "run_overhead_angle_ms_cpu": round(oa_cpu, 3),
        "sims_per_s_all_cores": round(_throughput(n_par, "angle"), 2),
        "sims_per_s_all_cores_torque": round(_throughput(n_par, "torque"), 2),
        "first_simulation_s_incl_import_and_jit_load": round(first, 2),
        "runs": runs,
        "cpu_count": os.cpu_count(),
        "load_1min": load,
        "load_average_1min": os.getloadavg()[0],
        "machine": platform.machine(),
        "python": platform.python_version(),
        "source": str(src),
    })
    return out


def _child(tree: Path, args) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree / "src"))
    cmd = [sys.executable, str(Path(__file__).resolve()), "--runs", str(args.runs), "--child"]
    if args.fresh_jit:
        cmd.append("--fresh-jit")
    r = subprocess.run(cmd, env=env, check=True, capture_output=True, text=True)
    return json.loads(r.stdout)


def _commit(tree: Path) -> str:
    r = subprocess.run(["git", "-C", str(tree), "rev-parse", "--short", "HEAD"],
                       capture_output=True, text=True)
    dirty = subprocess.run(["git", "-C", str(tree), "status", "--porcelain",
                            "--untracked-files=no"], capture_output=True, text=True).stdout.strip()
    return r.stdout.strip() + ("+changes" if dirty else "")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--fresh-jit", action="store_true",
                    help="also time the first `fastbowl simulate` with every numba cache deleted")
    ap.add_argument("--baseline", type=Path, default=None,
                    help="a tree (worktree of another commit) to measure back to back with "
                         "this one")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.baseline is None:
        print(json.dumps(measure(args.runs, args.fresh_jit), indent=2))
        return
    here = Path(__file__).resolve().parent.parent
    base = args.baseline.resolve()
    if not (base / "src" / "fastbowl").is_dir():
        sys.exit(f"--baseline {base}: no src/fastbowl there")
    this = _child(here, args)
    before = _child(base, args)
    ratio = {k: round(this[k] / before[k], 3) for k in this
             if isinstance(this[k], float) and isinstance(before.get(k), float) and before[k]}
    print(json.dumps({"this": this, "this_commit": _commit(here), "baseline": before,
                      "baseline_commit": _commit(base), "ratio": ratio}, indent=2))


if __name__ == "__main__":
    main()
