"""What simulated annealing reaches at its default settings within a budget, printed as JSON.

Shifted test functions (the tests' own, ``tests/optimise/optimise_testfuns.py``, each built from
a seed) on [-5, 5]^n (Rastrigin: [-5.12, 5.12]^n), minimum 0: ``minimize(f, bounds, method="sa",
seed=s, max_evaluations=N)`` with the default budget schedule, beside Corana's fixed schedule
(``schedule="corana"``, N_T = max(100, 5n), r_T = 0.85) at the same budget. One row per
(function, n, budget): the f reached for each seed, their median and worst, the evaluations
used (the run may stop earlier by Corana's rule) and the wall time per run.

Usage: python bench/sa_budget.py [--seeds 3] [--quick] [--only NAME ...] [--no-corana]
                                 [--n-t N] [--t-final F]

``--n-t`` and ``--t-final`` run the budget schedule with another N_T or T_final (how the defaults
were chosen: docs/optimise.md).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "optimise"))

from optimise_testfuns import Ellipsoid, Rastrigin, Rosenbrock  # noqa: E402

from fastbowl.optimise import minimize  # noqa: E402

#: (name, n, budget, the function built from a seed)
PROBLEMS = [
    ("sphere", 6, 10_000, lambda s: Ellipsoid(6, cond=1.0, seed=s, rotate=False)),
    ("sphere", 6, 100_000, lambda s: Ellipsoid(6, cond=1.0, seed=s, rotate=False)),
    ("sphere", 10, 100_000, lambda s: Ellipsoid(10, cond=1.0, seed=s, rotate=False)),
    ("ellipsoid cond 1e3", 6, 100_000, lambda s: Ellipsoid(6, cond=1e3, seed=s, rotate=False)),
    ("rotated ellipsoid cond 1e3", 10, 100_000, lambda s: Ellipsoid(10, cond=1e3, seed=s)),
    ("rotated ellipsoid cond 1e6", 10, 200_000, lambda s: Ellipsoid(10, cond=1e6, seed=s)),
    ("rosenbrock", 6, 100_000, lambda s: Rosenbrock(6, seed=s)),
    ("rosenbrock", 10, 200_000, lambda s: Rosenbrock(10, seed=s)),
    ("rastrigin", 4, 200_000, lambda s: Rastrigin(4, seed=s)),
]


def _run(make, budget, seeds, schedule, **options):
    fs, nfev, wall = [], [], []
    for s in range(seeds):
        f = make(s)
        t = time.perf_counter()
        r = minimize(f, f.bounds, method="sa", seed=s, max_evaluations=budget, workers=1, schedule=schedule,
                     **options)
        wall.append(time.perf_counter() - t)
        fs.append(float(f"{r.fun:.3g}"))
        nfev.append(r.nfev)
    return {"f": fs, "f_median": statistics.median(fs), "f_worst": max(fs), "nfev": nfev,
            "wall_s_per_run": round(statistics.median(wall), 2)}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=3, help="seeds 0..S-1, each its own shift and SA seed")
    ap.add_argument("--quick", action="store_true", help="the first two problems only, no Corana column")
    ap.add_argument("--only", nargs="+", metavar="NAME", help="problems whose name starts with one of these")
    ap.add_argument("--no-corana", action="store_true", help="the budget schedule only")
    ap.add_argument("--n-t", type=int, help="N_T of the budget schedule (default: the package's)")
    ap.add_argument("--t-final", type=float, help="T_final of the budget schedule (default: the package's)")
    args = ap.parse_args()
    warnings.filterwarnings("ignore", message="max_evaluations=.*temperature stages", category=RuntimeWarning)
    options = {k: v for k, v in (("n_t", args.n_t), ("T_final", args.t_final)) if v is not None}
    problems = PROBLEMS[:2] if args.quick else PROBLEMS
    if args.only:
        problems = [p for p in problems if p[0].startswith(tuple(args.only))]
    rows = []
    for name, n, budget, make in problems:
        row = {"function": name, "n": n, "evaluations": budget,
               "budget": _run(make, budget, args.seeds, "budget", **options)}
        if not (args.quick or args.no_corana):
            row["corana"] = _run(make, budget, args.seeds, "corana")
        rows.append(row)
        print(json.dumps(row), file=sys.stderr, flush=True)
    print(json.dumps({"benchmark": "sa_budget", "seeds": args.seeds, "budget_options": options, "rows": rows,
                      "cpu_load_1min": round(os.getloadavg()[0], 2)}, indent=1))


if __name__ == "__main__":
    main()
