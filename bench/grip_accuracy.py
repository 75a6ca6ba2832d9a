"""Accuracy and cost of the torque-mode step options on the matched delivery (prints JSON).

    python bench/grip_accuracy.py [--out FILE]

The built-in bowler's matched delivery (torque mode, FFC to release) with the default pair
ark436 at the default tolerance (simulator.RTOL / ATOL), for each combination of

- the grip dampers explicit (the ball's speeds in the explicit table) or implicit
  (``SimConfig.grip_implicit``: the closed-form grip stage, free.grip_stage),
- the wobbling dampers explicit or implicit (``SimConfig.wobble_implicit``: the split stage,
  free.wobble_stage_system), and
- the step controller: beta = 0 (elementary), 0.04, 0.08 (PI, ``Settings.beta``),

against a tight reference: ark548 at rtol 1e-10 / atol 1e-12 with both explicit (no split of
either at all) — and the same reference with both implicit, whose difference from the first is
the reference's own uncertainty. Errors: ball release speed (m/s), release time (s),
COM velocity at release (m/s, largest component), net impulse FFC -> release (N s, largest
component); cost: right-hand sides, steps (rejected), process CPU ms of the integration (median
of 5 runs).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

import numpy as np


def _run(grip: bool, wobble: bool, method: str, rtol: float | None, atol: float | None,
         beta: float | None, repeats: int):
    from fastbowl.simulate import Simulator

    sim = Simulator("felton2014", "torque", method=method, rtol=rtol, atol=atol, beta=beta)
    sim.config = sim.config._replace(grip_implicit=grip, wobble_implicit=wobble)
    r = sim.run(observe="summary")
    cpu = []
    for _ in range(repeats):
        c0 = time.process_time()
        sim.run(observe="none")
        cpu.append((time.process_time() - c0) * 1e3)
    s = r.summary
    return {
        "ball_speed": s["ball_release_speed_mps"], "release_time": s["release_time_s"],
        "com_release": s["com_velocity_release_mps"], "net_impulse": s["net_impulse_Ns"],
        "rhs": s["rhs_evaluations"], "steps": s["steps"], "rejected": s["rejected_steps"],
        "cpu_ms": round(statistics.median(cpu), 2) if cpu else None,
    }


def _errors(r, ref):
    return {
        "ball_speed_mps": abs(r["ball_speed"] - ref["ball_speed"]),
        "release_time_s": abs(r["release_time"] - ref["release_time"]),
        "com_velocity_mps": float(np.max(np.abs(np.subtract(r["com_release"], ref["com_release"])))),
        "net_impulse_Ns": float(np.max(np.abs(np.subtract(r["net_impulse"], ref["net_impulse"])))),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=None, help="also write the JSON here")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    ref = _run(False, False, "ark548", 1e-10, 1e-12, 0.0, 0)
    ref_implicit = _run(True, True, "ark548", 1e-10, 1e-12, 0.0, 0)
    rows = []
    for wobble in (False, True):
        for grip in (False, True):
            for beta in (0.0, 0.04, 0.08):
                r = _run(grip, wobble, "ark436", None, None, beta, args.repeats)
                rows.append({"grip": "implicit" if grip else "explicit",
                             "wobble": "implicit" if wobble else "explicit", "beta": beta,
                             "rhs": r["rhs"], "steps": r["steps"], "rejected": r["rejected"],
                             "cpu_ms": r["cpu_ms"], "ball_speed_mps": r["ball_speed"],
                             "errors": _errors(r, ref)})
    out = {
        "case": "felton2014 matched delivery, torque mode, FFC to release, ark436 at the "
                "default rtol/atol",
        "reference": {"method": "ark548", "rtol": 1e-10, "atol": 1e-12, "grip": "explicit",
                      "wobble": "explicit", **ref},
        "reference_implicit_minus_explicit": {"rhs": ref_implicit["rhs"],
                                              **_errors(ref_implicit, ref)},
        "runs": rows,
        "load_1min": round(os.getloadavg()[0], 2),
    }
    text = json.dumps(out, indent=2)
    print(text)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
