"""Where a torque-mode right-hand side goes: warm medians (µs per call, process CPU) of its parts
at the matched trial's initial state, each in its own compiled loop, printed as JSON.

    python bench/rhs_parts.py [--calls 2000] [--repeats 15] [--baseline TREE [--rounds 2]]
    python bench/rhs_parts.py --ab TREE [--calls 2000] [--repeats 31]

set_state: free q, u into the full vectors, the trunk functions and the driven joints;
muscle_torques: anatomical angles, the 12 CC solves, the bowling-shoulder extensor and the
passive torques; free_system: kinematics, contact/spring/grip forces, M_r and F_r, split into
kinematics (free._free_kinematics without the Jacobians: angles, their cosines and sines,
points' positions and velocities), jacobians (the same with the Jacobians over the free columns
and the bias accelerations, minus kinematics) and assembly (free_system minus both: the forces,
M_r and F_r);
solve: the envelope Cholesky solve (free_system_and_solve minus free_system); rhs: the whole
right-hand side (integrator.rhs), an explicit evaluation; rhs_stage: the same as an implicit
stage of the IMEX pair (hg > 0: the CC stage solves, the implicit grip and wobbling stages),
grip_stage: what the grip stage adds (rhs_stage minus the same stage with the grip explicit),
and wobble_stage: what the wobbling stage adds (free.wobble_stage_system and _rates), at the
matched trial's state 50 ms after FFC (at the initial state every wobbling spring has zero
length and the stage skips them): rhs_stage_mid minus the same stage with the wobbling dampers
explicit.

``--baseline TREE`` (a worktree of another commit): child processes with TREE/src first on
PYTHONPATH and with this tree's, alternating (this tree first), ``--rounds`` times each; prints
{"this": [...], "baseline": [...], "median_ratio": this / baseline of the rounds' medians}.
Under load, compare only figures of the same invocation.

``--ab TREE``: both trees' compiled code in one process, alternating call loops (what resolves a
few per cent on a loaded machine, where two child processes of one tree differ by more): TREE's
simulate/free.py, linalg.py and integrator.py are loaded as side modules (their imports of each
other pointed at the side copies, everything else this tree's), and the Jacobian loop,
free_system, free_system + solve and the explicit rhs are timed for both, ``--repeats`` rounds
of ``--calls`` calls; prints medians and minima (us, process CPU) and whether the two trees'
accelerations and dy/dt are equal bit for bit.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

from fastbowl.simulate import free as FR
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
def _kinematics(kd, w, n, jac):
    for _ in range(n):
        FR._free_kinematics(kd, w, jac)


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


def _matched():
    """The matched trial's prepared simulator at its initial state: (simulator, tables, config,
    work, state, x0, dy scratch, muscles argument)."""
    from fastbowl.simulate.simulator import Simulator

    sim = Simulator("felton2014", "torque")
    y = sim.initial_state()
    return (sim, sim.observer.ft, sim.config, sim.work, y, np.full(6, np.nan),
            np.zeros_like(y), sim.observer.muscles)


def measure(calls: int, repeats: int) -> dict:
    sim, kd, cfg, w, y, x0, dy, mus = _matched()
    I.rhs(kd, cfg, w, 0.01, y, x0, True, dy, 0.0, mus)  # w at the state
    grip = cfg._replace(grip_implicit=False) if hasattr(cfg, "grip_implicit") else cfg
    wob = cfg._replace(wobble_implicit=False) if hasattr(cfg, "wobble_implicit") else cfg
    sim.run(observe="none")
    y_mid = sim.outputs.y[int(round(0.05 / (sim.outputs.t[1] - sim.outputs.t[0])))].copy()  # 50 ms
    parts = {
        "set_state": lambda n: _set_state(kd, cfg, w, y, n),
        "muscle_torques": lambda n: _muscles(kd, cfg, w, y, n),
        "kinematics": lambda n: _kinematics(kd, w, n, False),
        "kinematics_jac": lambda n: _kinematics(kd, w, n, True),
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
        for _ in range(repeats):
            c0 = time.process_time()
            f(calls)
            cpu.append((time.process_time() - c0) / calls * 1e6)
        out[name + "_us_cpu"] = round(statistics.median(cpu), 3)
    out["solve_us_cpu"] = round(out["free_system_and_solve_us_cpu"] - out["free_system_us_cpu"], 3)
    out["grip_stage_us_cpu"] = round(out["rhs_stage_us_cpu"] - out["rhs_stage_grip_explicit_us_cpu"], 3)
    out["wobble_stage_us_cpu"] = round(out["rhs_stage_mid_us_cpu"]
                                       - out["rhs_stage_mid_wobble_explicit_us_cpu"], 3)
    out["jacobians_us_cpu"] = round(out["kinematics_jac_us_cpu"] - out["kinematics_us_cpu"], 3)
    out["assembly_us_cpu"] = round(out["free_system_us_cpu"] - out["kinematics_jac_us_cpu"], 3)
    out["load_1min"] = round(os.getloadavg()[0], 2)
    return out


def _side_modules(tree: Path):
    """TREE's free.py, linalg.py and integrator.py as modules beside this tree's."""
    import atexit
    import importlib.util
    import shutil
    import tempfile

    src = tree / "src" / "fastbowl" / "simulate"
    tmp = Path(tempfile.mkdtemp(prefix="rhs_parts_ab_"))
    atexit.register(shutil.rmtree, tmp, True)

    def load(name, text):
        path = tmp / f"{name}.py"
        path.write_text(text)
        spec = importlib.util.spec_from_file_location(name, path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)
        return mod

    linalg = load("ab_base_linalg", (src / "linalg.py").read_text())
    free = load("ab_base_free", (src / "free.py").read_text().replace(
        "from fastbowl.simulate.linalg import", "from ab_base_linalg import"))
    text = (src / "integrator.py").read_text().replace("from fastbowl.simulate.free import",
                                                        "from ab_base_free import")
    integ = load("ab_base_integrator", text)
    # numba reads a module's globals when it compiles, i.e. at the first call (below)
    integ.free_system = free.free_system
    integ.envelope_cholesky_solve = linalg.envelope_cholesky_solve
    return free, linalg, integ


def _ab(tree: Path, calls: int, repeats: int) -> dict:
    from fastbowl.simulate import linalg as NL

    bf, bl, bi = _side_modules(tree)

    def loops(free, chol, integ):
        @njit
        def kin(kd, w, n):
            for _ in range(n):
                free._free_kinematics(kd, w, True)

        @njit
        def fs(kd, w, x0, n, c):
            for _ in range(n):
                free.free_system(kd, w, x0, True, c)

        @njit
        def fss(kd, w, x0, n, c, nf):
            for _ in range(n):
                free.free_system(kd, w, x0, True, c)
                chol(w.Mr, w.Fr, kd.env, nf, w.x, w.G)

        @njit
        def rhs(kd, sim, w, y, x0, dy, n, mus):
            for _ in range(n):
                integ.rhs(kd, sim, w, 0.01, y, x0, True, dy, 0.0, mus)
        return kin, fs, fss, rhs

    _, kd, cfg, w, y, x0, dy, mus = _matched()
    nf = cfg.free.shape[0]
    trees = {"baseline": loops(bf, bl.envelope_cholesky_solve, bi),
             "this": loops(FR, NL.envelope_cholesky_solve, I)}
    same = {}
    for tag, (_, _, fss, rhs) in trees.items():
        rhs(kd, cfg, w, y, x0, dy, 1, mus)
        fss(kd, w, x0, 1, cfg.contact_on, nf)
        same[tag] = (w.x[:nf].copy(), dy.copy())
    parts = {}
    for tag, (kin, fs, fss, rhs) in trees.items():
        parts[f"kinematics_jac_{tag}"] = lambda n, f=kin: f(kd, w, n)
        parts[f"free_system_{tag}"] = lambda n, f=fs: f(kd, w, x0, n, cfg.contact_on)
        parts[f"free_system_and_solve_{tag}"] = lambda n, f=fss: f(kd, w, x0, n, cfg.contact_on, nf)
        parts[f"rhs_{tag}"] = lambda n, f=rhs: f(kd, cfg, w, y, x0, dy, n, mus)
    cpu = {k: [] for k in parts}
    for f in parts.values():
        f(10)
    for _ in range(repeats):
        for k, f in parts.items():
            c0 = time.process_time()
            f(calls)
            cpu[k].append((time.process_time() - c0) / calls * 1e6)
    out = {k + "_us_cpu": [round(statistics.median(v), 3), round(min(v), 3)] for k, v in cpu.items()}
    out["accelerations_equal_bitwise"] = bool(np.array_equal(same["this"][0], same["baseline"][0]))
    out["dydt_equal_bitwise"] = bool(np.array_equal(same["this"][1], same["baseline"][1]))
    out["load_1min"] = round(os.getloadavg()[0], 2)
    return out


def _child(tree: Path, args) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree / "src"))
    cmd = [sys.executable, str(Path(__file__).resolve()), "--calls", str(args.calls),
           "--repeats", str(args.repeats)]
    r = subprocess.run(cmd, env=env, check=True, capture_output=True, text=True)
    return json.loads(r.stdout)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--calls", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--baseline", type=Path, default=None,
                    help="a tree (worktree of another commit) to measure alternately with this one")
    ap.add_argument("--rounds", type=int, default=2, help="children per tree with --baseline")
    ap.add_argument("--ab", type=Path, default=None,
                    help="a tree to time in this process, alternating with this one")
    args = ap.parse_args()
    if args.ab is not None:
        if not (args.ab / "src" / "fastbowl").is_dir():
            sys.exit(f"--ab {args.ab}: no src/fastbowl there")
        print(json.dumps(_ab(args.ab.resolve(), args.calls, args.repeats)))
        return
    if args.baseline is None:
        print(json.dumps(measure(args.calls, args.repeats), indent=2))
        return
    here = Path(__file__).resolve().parent.parent
    base = args.baseline.resolve()
    if not (base / "src" / "fastbowl").is_dir():
        sys.exit(f"--baseline {base}: no src/fastbowl there")
    this, before = [], []
    for _ in range(args.rounds):
        this.append(_child(here, args))
        before.append(_child(base, args))
    ratio = {k: round(statistics.median(t[k] for t in this) / statistics.median(b[k] for b in before), 3)
             for k in this[0] if k.endswith("_us_cpu") and all(b.get(k) for b in before)}
    print(json.dumps({"this": this, "baseline": before, "median_ratio": ratio}, indent=2))


if __name__ == "__main__":
    main()
