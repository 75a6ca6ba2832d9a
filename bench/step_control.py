"""What limits the torque-mode step: the matched trial (built-in bowler, ark436, default
tolerances) against a tight reference, printed as JSON.

    python bench/step_control.py

``tolerance``: right-hand sides, steps and rejections of ark436 / ark324 / ark548 from rtol 1e-3
to 1e-6 (atol = rtol / 10): a step count that barely changes with the tolerance is set by the
explicit table's stability, not by its accuracy. ``pi_control``: the same run with the PI
step-size controller at beta 0 (the elementary controller), 0.04 (the simulator's default,
simulator.BETA), 0.08 and 0.12 (integrator.Settings.beta) and its errors against ark548 at rtol 1e-11 / atol 1e-13 (ball speed, net impulse x and
y, release time). ``damping``: the step count with one group of the model's damping or
stiffness parameters scaled by 0.25 (a diagnosis only: the scaled model is another model):
the group whose scaling removes the most steps is the stiff mode that sets the step (beta 0;
the grip dampers implicit, as the simulator runs: SimConfig.grip_implicit).
"""

from __future__ import annotations

import json
import os

import numpy as np

from fastbowl.simulate import integrator as I
from fastbowl.simulate.simulator import Simulator


def _figures(r):
    s = r.summary
    return (np.array([s["ball_release_speed_mps"], *s["net_impulse_Ns"], s["release_time_s"]]),
            s["rhs_evaluations"], s["steps"], s["rejected_steps"])


def main() -> None:
    out = {"load_1min_start": round(os.getloadavg()[0], 2)}
    ref = Simulator("felton2014", "torque", method="ark548", rtol=1e-11, atol=1e-13)
    r_ref, n_ref, _, _ = _figures(ref.run())
    out["reference"] = {"method": "ark548", "rtol": 1e-11, "atol": 1e-13, "rhs": n_ref,
                        "ball_speed_mps": r_ref[0], "net_impulse_Ns": r_ref[1:3].tolist(),
                        "release_time_s": r_ref[3]}
    tol = []
    for rt in (1e-3, 1e-4, 1e-5, 1e-6):
        for m in ("ark436", "ark324", "ark548"):
            _, n, st, rej = _figures(Simulator("felton2014", "torque", method=m, rtol=rt,
                                               atol=rt / 10).run())
            tol.append({"method": m, "rtol": rt, "rhs": n, "steps": st, "rejected": rej})
    out["tolerance"] = tol
    sim = Simulator("felton2014", "torque")
    pi = []
    for beta in (0.0, 0.04, 0.08, 0.12):
        sim.settings = sim.settings._replace(beta=beta)
        v, n, st, rej = _figures(sim.run())
        e = np.abs(v - r_ref)
        pi.append({"beta": beta, "rhs": n, "steps": st, "rejected": rej,
                   "ball_speed_error_mps": float(e[0]),
                   "impulse_error_Ns": [float(e[1]), float(e[2])],
                   "release_time_error_s": float(e[3])})
    out["pi_control"] = pi
    sim.settings = sim.settings._replace(beta=0.0)
    ft = sim.observer.ft
    y0 = sim.initial_state()
    groups = {"none": (ft.sc_f, (0,), 1.0),
              "hand-ball grip damping": (ft.sc_f, (2,), 0.25),
              "hand-ball grip stiffness": (ft.sc_f, (1,), 0.25),
              "wobbling damping": (ft.spring_f, (slice(None), 1), 0.25),
              "wobbling stiffness": (ft.spring_f, (slice(None), 0), 0.25),
              "contact vertical damping": (ft.contact_par, (slice(None), 2), 0.25),
              "contact vertical stiffness": (ft.contact_par, (slice(None), 1), 0.25),
              "contact horizontal damping": (ft.contact_par, (slice(None), 4), 0.25),
              "contact horizontal stiffness": (ft.contact_par, (slice(None), 3), 0.25)}
    damp = []
    for name, (arr, idx, f) in groups.items():
        old = np.array(arr[idx], copy=True)
        arr[idx] = old * f
        r = I.integrate(ft, sim.config, sim.work, sim.tableau, y0, sim.settings, sim.outputs,
                        sim.scratch, sim.observer.muscles)
        arr[idx] = old
        damp.append({"scaled": name, "factor": f, "rhs": int(r[3]), "steps": int(r[4]),
                     "rejected": int(r[5])})
    out["damping"] = damp
    out["load_1min_end"] = round(os.getloadavg()[0], 2)
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
