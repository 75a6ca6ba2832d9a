"""Choose the integrator by measurement: error against a tight reference, and cost.

    python bench/integrators.py

For the angle-driven built-in bowler (FFC -> release) and the torque-driven one with zero joint
torques (0.12 s), each method runs at a few tolerances (fixed steps for rk4); the error is the
largest difference from a dopri5 reference at rtol 1e-12 in the ball release velocity (angle
mode) or the final COM velocity and front-foot impulse (torque mode). Prints JSON lines.
"""

from __future__ import annotations

import json
import time

import numpy as np

from fastbowl.simulate import simulate


def metrics(r, mode):
    s = r.summary
    if mode == "angle":
        return np.array(s["ball_release_velocity_mps"] + s["impulse_Ns"])
    return np.array(s["com_velocity_end_mps"] + s["impulse_Ns"])


def main():
    cases = {"angle": dict(mode="angle"), "torque_zero": dict(mode="torque", muscles=False, release=False, t_max=0.12)}
    for name, kw in cases.items():
        mode = kw["mode"]
        ref = metrics(simulate("felton2014", method="dopri5", rtol=1e-12, atol=1e-13, observe=False, **kw), mode)
        runs = [("dopri5", t) for t in (1e-5, 1e-7, 1e-9)] + [("kutta_merson", t) for t in (1e-5, 1e-7, 1e-9)] \
            + [("bs3", t) for t in (1e-5, 1e-7)] + [("rk4", h) for h in (2e-4, 1e-4, 5e-5)]
        for method, tol in runs:
            extra = dict(rtol=tol, atol=tol / 10) if method != "rk4" else dict(hmax=tol)
            simulate("felton2014", method=method, observe=False, **kw, **extra)
            t0 = time.process_time()
            r = simulate("felton2014", method=method, observe=False, **kw, **extra)
            cpu = time.process_time() - t0
            err = float(np.abs(metrics(r, mode) - ref).max()) if r.summary["status"] == "ok" else None
            print(json.dumps({"case": name, "method": method, "rtol_or_step": tol, "status": r.summary["status"],
                              "max_error": err, "rhs_evaluations": r.summary["rhs_evaluations"],
                              "cpu_ms": round(1e3 * cpu, 1)}))


if __name__ == "__main__":
    main()
