"""Does a gradient refinement of a study's optimum pay? A trust-region SQP step on forward
finite differences, measured.

    .venv/bin/python bench/refine.py STUDY_DIR [--h 0.005] [--delta 0.005] [--margin 0.3]
        [--evaluations 2500] [--workers 2] [--out F.json]

Starts from STUDY_DIR's optimum (its bowler.toml and study.json: a technique or configuration
study), in the unit cube of the study's parameter table. Each iteration: the gradient of the
ball speed and of each 9.2.1 constraint row (g = |per_unit| x (quantity - bound), m/s; the rows
the search's augmented Lagrangian sees) by forward differences of step ``h`` (n evaluations);
the step d maximises the linearised ball speed inside an L2 trust region of radius ``delta``
with each row within ``margin`` below its linearised bound (scipy SLSQP on the linear model,
no evaluation); the trial is kept if the thesis's penalised objective (ball speed + penalties)
rises, the radius doubles when the gain is above 3/4 of the predicted one, halves below 1/4
and on a rejected trial. Prints JSON: per trial the radius, the step length, the predicted and
the actual gain, the largest linearised and actual constraint value; per iteration the
objective and evaluations. docs/optimise-studies.md ('Speed') cites its figures.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np
from scipy.optimize import minimize as sp_minimize

from fastbowl.optimise.evaluate import ProcessEvaluator
from fastbowl.studies import optimisation as O


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("study_dir")
    ap.add_argument("--h", type=float, default=5e-3)
    ap.add_argument("--delta", type=float, default=5e-3)
    ap.add_argument("--margin", type=float, default=0.3)
    ap.add_argument("--evaluations", type=int, default=2500)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out")
    a = ap.parse_args(argv)
    score, table = O.study_score(a.study_dir)
    sim = score.sim
    lo, hi = table.bounds[:, 0], table.bounds[:, 1]
    u = (table.start(sim) - lo) / (hi - lo)
    n = len(u)
    ev = ProcessEvaluator(score, a.workers)
    count = [0]

    def batch(U):
        out = ev(lo + np.clip(np.array(U), 0.0, 1.0) * (hi - lo))
        count[0] += len(U)
        # (penalised objective, ball speed, constraint values), m/s
        return [(-r[0], -r[1]["al_objective"], np.array(r[1]["al_constraints"])) for r in out]

    t0 = time.perf_counter()
    load0 = os.getloadavg()[0]
    cur = batch([u])[0]
    start = cur[0]
    delta = a.delta
    trials, iterations = [], []
    while count[0] < a.evaluations and delta > 1e-5:
        steps = np.where(u + a.h <= 1.0, a.h, -a.h)
        R = batch([u + np.eye(n)[i] * steps[i] for i in range(n)])
        grad = np.array([(r[1] - cur[1]) / s for r, s in zip(R, steps)])
        J = np.array([(r[2] - cur[2]) / s for r, s in zip(R, steps)]).T
        near = cur[2] > -10.0
        while count[0] < a.evaluations:
            lb = np.maximum(0.0, u - delta) - u
            ub = np.minimum(1.0, u + delta) - u
            cons_ = [{"type": "ineq", "fun": lambda d, r=delta: r * r - d @ d,
                      "jac": lambda d: -2.0 * d}]
            if near.any():
                Ja, ga = J[near], cur[2][near]
                cons_.append({"type": "ineq", "fun": lambda d: -(ga + a.margin) - Ja @ d,
                              "jac": lambda d: -Ja})
            d0 = grad / (np.linalg.norm(grad) + 1e-300) * delta * 0.1
            sp = sp_minimize(lambda d: -grad @ d, d0, jac=lambda d: -grad, method="SLSQP",
                             bounds=list(zip(lb, ub)), constraints=cons_,
                             options={"maxiter": 200})
            d = np.clip(sp.x, lb, ub)
            pred = float(grad @ d)
            trial = batch([u + d])[0]
            trials.append({"delta": delta, "step": float(np.linalg.norm(d)),
                           "predicted_gain_mps": pred, "gain_mps": trial[0] - cur[0],
                           "linearised_g_max": float((cur[2] + J @ d)[near].max()) if near.any() else None,
                           "g_max": float(trial[2][near].max()) if near.any() else None})
            rho = (trial[0] - cur[0]) / pred if pred > 1e-12 else -1.0
            if trial[0] > cur[0]:
                u, cur = np.clip(u + d, 0.0, 1.0), trial
                delta = delta * 2 if rho > 0.75 else (delta / 2 if rho < 0.25 else delta)
                break
            delta /= 2
            if delta < 1e-5:
                break
        iterations.append({"evaluations": count[0], "objective_mps": cur[0], "radius": delta})
    ev.close()
    which = json.loads((Path(a.study_dir) / "study.json").read_text())["study"]
    out = {"study_dir": str(a.study_dir), "study": which, "parameters": n,
           "h": a.h, "margin_mps": a.margin, "start_objective_mps": start,
           "end_objective_mps": cur[0], "gain_mps": cur[0] - start, "evaluations": count[0],
           "wall_s": time.perf_counter() - t0, "load_1min": load0,
           "iterations": iterations, "trials": trials}
    text = json.dumps(out, indent=1)
    if a.out:
        Path(a.out).write_text(text + "\n")
    print(text)


if __name__ == "__main__":
    main()
