"""Has a restart of the technique study flattened? Continue the study's search from the best point
of one restart's checkpoint with a smaller first step, and report what more it finds.

    .venv/bin/python bench/continue_restart.py CHECKPOINT [--sigma0 0.003] [--evaluations 5000]
        [--seed 1] [--workers 2]

CHECKPOINT is one restart's run file of `fastbowl optimise technique --checkpoint FILE`
(``FILE-rK.sqlite``, on the built-in bowler). The continuation is the study's own search
(``METHOD_OPTIONS["cmaes"]``: diagonal CMA-ES, the 9.2.1 rows as augmented-Lagrangian
constraints) with ``x0`` the restart's best point and ``sigma0`` the given step. Prints JSON: the
restart's optimum, the continuation's best, its best after each fifth of the budget, wall time.
docs/optimise-studies.md ('Searching until the answer holds') cites its figures.
"""

from __future__ import annotations

import argparse
import json
import sqlite3
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from studies import technique_score  # noqa: E402

from fastbowl.optimise import minimize  # noqa: E402
from fastbowl.studies import optimisation as O  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("checkpoint")
    ap.add_argument("--sigma0", type=float, default=0.003)
    ap.add_argument("--evaluations", type=int, default=5000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    con = sqlite3.connect(f"file:{a.checkpoint}?mode=ro", uri=True)
    x, best = con.execute("SELECT x, score FROM evaluations ORDER BY score LIMIT 1").fetchone()
    con.close()
    with tempfile.TemporaryDirectory() as work:
        score, table = technique_score(work)
        opts = dict(O.METHOD_OPTIONS["cmaes"], sigma0=a.sigma0)
        t0 = time.perf_counter()
        r = minimize(score, table.bounds, method="cmaes", seed=a.seed,
                     max_evaluations=a.evaluations, x0=np.array(json.loads(x)),
                     workers=a.workers, progress=False, **opts)
        wall = time.perf_counter() - t0
    curve = list(zip(r.history_nfev, r.history))
    fifths = [round(-min((b for n, b in curve if n <= k * a.evaluations / 5), default=np.nan), 4)
              for k in range(1, 6)]
    out = {"checkpoint": a.checkpoint, "restart_optimum_mps": -best, "sigma0": a.sigma0,
           "evaluations": int(r.nfev), "best_mps": -float(r.fun), "gain_mps": -float(r.fun) + best,
           "best_by_fifth_mps": fifths, "wall_s": wall}
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
