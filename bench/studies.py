"""Evaluations to a thesis-level gain on the technique study: GA, CMA-ES on the penalised
objective, and CMA-ES with the 9.2.1 rows as constraints (augmented Lagrangian).

    .venv/bin/python bench/studies.py [--evaluations 3000] [--methods cmaes,ga]
        [--constraints none,al] [--covariance full,diagonal] [--sigma0 0.02] [--seeds 1]
        [--workers 2] [--out F.json]

Runs the technique study's score (fastbowl.studies.optimisation: 91 activation parameters,
9.2.1 penalties, 9.1 release rule) with each method from the matched bowler, and reports per
method, constraint handling (CMA-ES: ``none`` ranks by the penalised ball speed, ``al`` by
pycma's augmented Lagrangian on the ball speed and the rows as constraints), covariance
(CMA-ES: ``full``, or ``diagonal``: pycma's ``CMA_diagonal``, separable CMA-ES) and seed the best
objective (always the thesis's penalised ball speed) after each generation and the evaluations
needed to reach +0.5, +1, +2, +3, +5, +8 % and the thesis's +9.8 % over the baseline ball speed
(None: not reached), with the wall time, CPU time and load average. The default method of
`fastbowl optimise` comes from these figures (docs/optimise-studies.md 'Speed').
"""

from __future__ import annotations

import argparse
import json
import os
import time

from pathlib import Path

from fastbowl.optimise import minimize
from fastbowl.simulate.simulator import Simulator
from fastbowl.studies import optimisation as O
from fastbowl.studies.release import with_landing_rule

GAINS = (0.5, 1.0, 2.0, 3.0, 5.0, 8.0, 9.8)


def technique_score(work: str):
    src = O.bowler_file_of("felton2014")
    matched = Simulator(str(src), "torque")
    cons = O.matched_constraints(matched)
    f = Path(work) / "base.toml"
    with_landing_rule(src, cons.landing_distance_m, ground_height=cons.ground_height_m, dest=f)
    sim = Simulator(str(f), "torque")
    table = O.study_table("technique", cons)
    return O.BallSpeedScore(sim, table, cons), table


def _cpu() -> float:
    """CPU seconds of this process and its (finished or running) workers."""
    t = os.times()
    own = t.user + t.system + t.children_user + t.children_system
    try:
        import psutil

        return own + sum(sum(c.cpu_times()[:2]) for c in psutil.Process().children(recursive=True))
    except Exception:   # psutil missing or a child gone: the finished children are counted
        return own


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--evaluations", type=int, default=3000)
    ap.add_argument("--methods", default="cmaes,ga")
    ap.add_argument("--seeds", default="1")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--sigma0", default="0.02", help="CMA-ES initial steps (comma list)")
    ap.add_argument("--constraints", default="none,al",
                    help="CMA-ES constraint handling (comma list of none, al)")
    ap.add_argument("--covariance", default="full",
                    help="CMA-ES covariance (comma list of full, diagonal: pycma's CMA_diagonal)")
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    import tempfile

    with tempfile.TemporaryDirectory() as work:
        score, table = technique_score(work)
        x0 = table.start(score.sim)
        base = -score(x0)[0]
        rows = []
        cases = []
        for method in a.methods.split(","):
            for opt in ([{"sigma0": float(v), "constraints": None if c == "none" else c,
                          "cma_options": {"CMA_diagonal": cov == "diagonal"}}
                         for v in a.sigma0.split(",") for c in a.constraints.split(",")
                         for cov in a.covariance.split(",")]
                        if method == "cmaes" else [{}]):
                cases.append((method, opt))
        for method, opt in cases:
            for seed in (int(s) for s in a.seeds.split(",")):
                t0, c0 = time.perf_counter(), _cpu()
                res = minimize(score, table.bounds, method=method, seed=seed,
                               max_evaluations=a.evaluations, workers=a.workers, x0=x0,
                               progress=False, **opt)
                wall, cpu = time.perf_counter() - t0, _cpu() - c0
                best = [-h for h in res.history]
                reach = {}
                for g in GAINS:
                    target = base * (1 + g / 100)
                    hit = [n for n, b in zip(res.history_nfev, best) if b >= target]
                    reach[f"+{g:g}%"] = int(hit[0]) if hit else None
                row = dict(method=method, options=opt, seed=seed, evaluations=int(res.nfev), wall_s=wall,
                           cpu_s=cpu, load_average=os.getloadavg(),
                           evaluations_per_s=res.nfev / wall, best_objective_mps=-float(res.fun),
                           gain_percent=100 * (-float(res.fun) - base) / base,
                           evaluations_to_gain=reach,
                           curve=[[int(n), float(b)] for n, b in zip(res.history_nfev, best)])
                rows.append(row)
                print(json.dumps({k: v for k, v in row.items() if k != "curve"}), flush=True)
    out = dict(study="technique", baseline_ball_speed_mps=base, thesis_gain_percent=9.8,
               workers=a.workers, cpus=len(os.sched_getaffinity(0)), runs=rows)
    if a.out:
        with open(a.out, "w") as fh:
            json.dump(out, fh, indent=1)
    return out


if __name__ == "__main__":
    main()
