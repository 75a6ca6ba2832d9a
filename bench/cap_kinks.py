"""How smooth is a study's optimum? Central and one-sided differences of the ball speed and of
the 9.2.1 angular-velocity caps, one parameter at a time.

    .venv/bin/python bench/cap_kinks.py STUDY_DIR [--h 1e-4] [--workers 2] [--out F.json]

Starts from STUDY_DIR's optimum (its bowler.toml and study.json: a technique or configuration
study) in the unit cube of the study's parameter table and scores it with each parameter moved
by +h and -h of its range (2n + 1 evaluations). Prints JSON: the caps' constraint values at the
optimum (g = |per_unit| x (peak - cap), m/s; <= 0 inside), how many parameters move anything,
the objective's and the caps' central differences (per unit range: largest, median), how many
parameters have a "kinked" cap (forward and backward differences differing by more than half,
the larger above 10 deg/s per unit range) and per moving parameter its differences.
docs/optimise-studies.md ('Why the search settles short') cites its figures.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from fastbowl.optimise.evaluate import ProcessEvaluator
from fastbowl.studies import optimisation as O

CAPS = ("bowling_shoulder_peak_angular_velocity_deg_s", "bowling_wrist_peak_angular_velocity_deg_s")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("study_dir")
    ap.add_argument("--h", type=float, default=1e-4)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    d = Path(a.study_dir)
    score, table = O.study_score(d)
    sim = score.sim
    caps = [i for i, row in enumerate(score.rules) if row.quantity in CAPS]
    lo, hi = table.bounds[:, 0], table.bounds[:, 1]
    u0 = (table.start(sim) - lo) / (hi - lo)
    n, h = len(u0), a.h
    points = [u0]
    for i in range(n):
        for s in (h, -h):
            v = u0.copy()
            v[i] = np.clip(v[i] + s, 0.0, 1.0)
            points.append(v)
    ev = ProcessEvaluator(score, a.workers)
    try:
        res = ev([lo + u * (hi - lo) for u in points])
    finally:
        ev.close()
    f = np.array([-r[1]["al_objective"] for r in res])
    g = np.array([[r[1]["al_constraints"][i] for i in caps] for r in res])
    rows = []
    for i in range(n):
        fp, fm, gp, gm = f[1 + 2 * i], f[2 + 2 * i], g[1 + 2 * i], g[2 + 2 * i]
        if fp == f[0] and fm == f[0] and np.all(gp == g[0]) and np.all(gm == g[0]):
            continue
        fwd, bwd = (gp - g[0]) / h, (g[0] - gm) / h
        kinked = any(abs(x - y) > 0.5 * max(abs(x), abs(y)) and max(abs(x), abs(y)) > 10
                     for x, y in zip(fwd, bwd))
        rows.append({"parameter": table.names[i], "u": float(u0[i]),
                     "objective_central": float((fp - fm) / (2 * h)),
                     "caps_forward": fwd.tolist(), "caps_backward": bwd.tolist(),
                     "kinked": bool(kinked)})
    df = np.array([abs(r["objective_central"]) for r in rows])
    dg = np.array([np.max(np.abs(np.add(r["caps_forward"], r["caps_backward"]) / 2)) for r in rows])
    out = {"study_dir": str(d), "objective_mps": float(f[0]), "h": h,
           "caps": [score.rules[i].quantity for i in caps], "caps_g_mps": g[0].tolist(),
           "parameters": n, "moving": len(rows), "kinked": int(sum(r["kinked"] for r in rows)),
           "objective_central_max": float(df.max()) if len(df) else None,
           "objective_central_median": float(np.median(df)) if len(df) else None,
           "caps_central_max": float(dg.max()) if len(dg) else None,
           "caps_central_median": float(np.median(dg)) if len(dg) else None,
           "rows": rows}
    print(json.dumps({k: v for k, v in out.items() if k != "rows"}))
    if a.out:
        Path(a.out).write_text(json.dumps(out, indent=1))
    return out


if __name__ == "__main__":
    main()
