"""How far the matched delivery moves when its inputs move by one ulp (docs/simulator.md "How far
two installs may differ").

Two installs (library versions, libm, CPU features) differ from each other in the last bits of
some intermediate value; through the adaptive step control that is the same as a one-ulp change
of an input. This tool measures the spread of the pinned figures of the built-in bowler's matched
run (``fastbowl simulate --bowler felton2014 --mode torque``) under

- each component of the initial state moved by one ulp up and down (``np.nextafter``);
- each (non-zero) activation parameter of the torque generators moved by one ulp up;
- rtol moved by one ulp (a different step-size sequence from the first step on),

and prints, as JSON, the reference figures, the largest relative change of each figure, how many
perturbed runs took a different number of right-hand sides, and the spread of that number.

    python tools/portability.py [--out FILE.json] [--limit N]

Run it under several CPU descriptions to see the machine's share (numba compiles anew for each):

    NUMBA_CPU_NAME=generic python tools/portability.py --limit 0
    NUMBA_CPU_FEATURES=-fma,-avx512f python tools/portability.py --limit 0
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys

import numpy as np

#: the figures tests/simulate/test_torque_mode.py and tests/studies/test_match_builtin.py pin
FIGURES = ("ball_release_speed_mps", "com_velocity_release_mps", "net_impulse_Ns",
           "release_time_s", "peak_grf_N", "landing_distance_m")


def figures(summary: dict) -> dict:
    out = {k: summary[k] for k in FIGURES}
    out["rhs_evaluations"] = summary["rhs_evaluations"]
    return out


def rel_change(a, b) -> float:
    a, b = np.atleast_1d(np.asarray(a, float)), np.atleast_1d(np.asarray(b, float))
    return float(np.max(np.abs(a - b) / np.maximum(np.abs(b), 1e-300)))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", help="also write the JSON here")
    ap.add_argument("--limit", type=int, default=None,
                    help="at most this many perturbed runs of each kind (0: the reference only)")
    args = ap.parse_args(argv)

    from fastbowl.provenance import versions
    from fastbowl.simulate.simulator import Simulator

    sim = Simulator("felton2014", "torque")
    ref = figures(sim.run(observe="summary").summary)
    y0 = sim.initial_state(None)
    runs: list[tuple[str, dict]] = []
    lim = args.limit

    def take(seq):
        return seq if lim is None else seq[:lim]

    for i in take(list(range(y0.size))):
        for direction in (np.inf, -np.inf):
            y = y0.copy()
            y[i] = np.nextafter(y[i], direction)
            runs.append((f"y0[{i}]{'+' if direction > 0 else '-'}1ulp",
                         figures(sim.run(y0=y).summary)))
    act0 = np.array(sim._base["act"], dtype=float)
    for i, j in take([(i, j) for i in range(act0.shape[0]) for j in range(act0.shape[1])
                      if act0[i, j] != 0.0]):
        a = act0.copy()
        a[i, j] = np.nextafter(a[i, j], np.inf)
        runs.append((f"activations[{i},{j}]+1ulp", figures(sim.run(activations=a).summary)))
    if lim != 0:
        from fastbowl.simulate import api

        s2 = Simulator("felton2014", "torque", rtol=float(np.nextafter(api.RTOL, np.inf)))
        runs.append(("rtol+1ulp", figures(s2.run(observe="summary").summary)))

    rhs = np.array([r["rhs_evaluations"] for _, r in runs] or [ref["rhs_evaluations"]])
    changed = [(n, r) for n, r in runs if r["rhs_evaluations"] != ref["rhs_evaluations"]]
    worst = {k: max((rel_change(r[k], ref[k]) for _, r in runs), default=0.0) for k in FIGURES}
    worst_same_rhs = {k: max((rel_change(r[k], ref[k]) for _, r in runs
                              if r["rhs_evaluations"] == ref["rhs_evaluations"]), default=0.0)
                      for k in FIGURES}
    doc = {
        "versions": versions(),
        "cpu": next((ln.split(":", 1)[1].strip() for ln in open("/proc/cpuinfo")
                     if ln.startswith("model name")), platform.processor()),
        "numba_cpu_name": os.environ.get("NUMBA_CPU_NAME"),
        "numba_cpu_features": os.environ.get("NUMBA_CPU_FEATURES"),
        "reference": ref,
        "perturbed_runs": len(runs),
        "runs_with_other_rhs_count": len(changed),
        "rhs_min_max": [int(rhs.min()), int(rhs.max())],
        "max_rel_change": worst,
        "max_rel_change_same_rhs_count": worst_same_rhs,
        "examples_other_rhs": [{"what": n, "rhs": r["rhs_evaluations"],
                                "ball_rel_change": rel_change(r["ball_release_speed_mps"],
                                                              ref["ball_release_speed_mps"])}
                               for n, r in changed[:8]],
    }
    text = json.dumps(doc, indent=2, default=float)
    print(text)
    if args.out:
        with open(args.out, "w") as fh:
            fh.write(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
