"""Benchmark of the optimisation engine, printed as one JSON object.

* ``overhead_us_per_eval``: the engine's own cost per evaluation (ask, tell, bookkeeping) with a
  trivial ``fun`` in this process, per method, without and with an SQLite checkpoint; the median
  over ``--repeats`` runs of (wall time / nfev), minus the cost of the trivial fun itself.
* ``evals_per_s_10ms``: evaluations per second with a 10 ms CPU-bound ``fun`` (a busy loop, so
  cores are really used) for a GA generation stream, on 1 worker and on all cores; the parallel
  efficiency is (rate on all cores / rate on 1) / cores. Median over ``--repeats``.

Usage: python bench/optimise.py [--repeats 5] [--quick]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

from fastbowl.optimise import minimize
from fastbowl.optimise.evaluate import default_workers

N = 10  # parameters


def trivial(x):
    return 0.0 if x[0] > 2.0 else float(x[0])


def busy_10ms(x):
    t_end = time.perf_counter() + 0.010
    s = 0.0
    while time.perf_counter() < t_end:
        s += 1.0
    return float(np.sum((np.asarray(x) - 0.3) ** 2))


def _overhead(method, evals, repeats, checkpoint, opts):
    per = []
    x = np.zeros(N)
    t = time.perf_counter()
    for _ in range(10000):
        trivial(x)
    fun_cost = (time.perf_counter() - t) / 10000
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as tmp:
            ck = Path(tmp) / "run.sqlite" if checkpoint else None
            t = time.perf_counter()
            r = minimize(trivial, [(-1.0, 1.0)] * N, method=method, seed=0, max_evaluations=evals, workers=1,
                         checkpoint=ck, **opts)
            per.append((time.perf_counter() - t) / r.nfev - fun_cost)
    return statistics.median(per) * 1e6


def _rate(workers, evals, repeats):
    rates = []
    for _ in range(repeats):
        t = time.perf_counter()
        r = minimize(busy_10ms, [(-1.0, 1.0)] * N, method="ga", seed=0, max_evaluations=evals, workers=workers,
                     population=41)  # 40 children per generation: an even split over the cores
        rates.append(r.nfev / (time.perf_counter() - t))
    return statistics.median(rates)


def main() -> None:
    # Short SA runs on purpose (this times the engine, not the annealing schedule).
    warnings.filterwarnings("ignore", message="max_evaluations=.*temperature stages", category=RuntimeWarning)
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--quick", action="store_true", help="fewer evaluations (a smoke run)")
    args = ap.parse_args()
    scale = 0.2 if args.quick else 1.0
    methods = {
        "sa": (int(20000 * scale), {"n_t": 5}),
        "ga": (int(20000 * scale), {}),
        "cmaes": (int(5000 * scale), {"cma_options": {"tolfun": 0, "tolx": 0, "tolfunhist": 0, "tolflatfitness": 10**9}}),
    }
    overhead = {}
    for m, (evals, opts) in methods.items():
        _overhead(m, 200, 1, False, opts)  # warm-up: imports (pycma's takes seconds), caches
        overhead[m] = {
            "no_checkpoint": round(_overhead(m, evals, args.repeats, False, opts), 2),
            "sqlite_checkpoint": round(_overhead(m, evals, args.repeats, True, opts), 2),
            "evaluations": evals,
        }
    cores = default_workers()
    evals = int(400 * scale) if args.quick else 400
    one = _rate(1, evals, args.repeats)
    many = _rate(cores, evals, args.repeats) if cores > 1 else one
    out = {
        "benchmark": "optimise",
        "parameters": N,
        "repeats": args.repeats,
        "overhead_us_per_eval": overhead,
        "evals_per_s_10ms": {"workers_1": round(one, 1), f"workers_{cores}": round(many, 1),
                             "ideal_workers_1": 100.0, "evaluations": evals},
        "cores": cores,
        "parallel_efficiency": round(many / one / cores, 3),
        "cpu_load_1min": round(os.getloadavg()[0], 2),
    }
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
