"""Where the torque-driven run spends its steps, and why (docs/simulator.md, "Torque mode stiffness").

    python bench/torque_stiffness.py [--method dopri5] [--t-max 0.12]

Steps the built-in bowler in torque mode from Python with the compiled step (the same step
formula and error norm as integrate(), rtol 1e-7 / atol 1e-8, contact bookkeeping, no release),
logging every try; then, at each accepted state, each generator's activation, T_theta, whether
the CC solve is clamped, and its stiffness k_SEC / (A T_theta |dP/domega|) (1/s). Prints JSON
lines: the step log per time window (accepted, rejected, median step, the error norm's largest
component) and the largest stiffness per generator and window. Slow (Python loop): ~1 min for
dopri5 over 0.12 s.
"""

from __future__ import annotations

import argparse
import json
import math
from collections import Counter

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--method", default="dopri5")
    ap.add_argument("--t-max", type=float, default=0.12)
    args = ap.parse_args()

    from fastbowl.bowler import load_bowler
    from fastbowl.model import build_model
    from fastbowl.model import layout as L
    from fastbowl.muscles.activation import activation_level
    from fastbowl.muscles.layout import GENERATORS
    from fastbowl.muscles.model import generator_angle
    from fastbowl.muscles.sec import solve_omega_cc
    from fastbowl.muscles.torque_surface import KSEC, WHI, WLO, p_and_dp, t_theta
    from fastbowl.simulate import api
    from fastbowl.simulate import integrator as I
    from fastbowl.simulate.kernel import anatomical_angles, free_tables, new_work
    from fastbowl.simulate.tableaus import METHODS

    from numba import njit

    # the integrator's internal kernels are compiled without a Python entry point (JIT time):
    # callable copies of them for this Python loop
    step, initial_contact, contact_update, imex_first_stage = (
        njit(f.py_func) for f in (I._step, I.initial_contact, I._contact_update, I._imex_first_stage))

    model = build_model(load_bowler("felton2014"), "torque")
    sim = api.make_config(model, "torque", None, True, False)
    w = new_work()
    y = api.initial_state(model, sim, w)
    kd = free_tables(model.kd, sim.free, sim.driven)  # the integrator runs on the free path
    tab = METHODS[args.method]()
    s, p_ord = tab.b.size, tab.order
    n, nf = y.size, sim.free.shape[0]
    c0 = 2 * nf + I.N_IMPULSE
    names = ([f"q:{L.COORDS[c]}" for c in sim.free] + [f"u:{L.COORDS[c]}" for c in sim.free]
             + ["impulse"] * 4 + [f"cc:{g}" for g in GENERATORS])
    k = np.zeros((s, n))
    ytmp, ynew, err = np.zeros(n), np.zeros(n), np.zeros(n)
    x0 = np.full(6, np.nan)
    inside = np.zeros(6, np.bool_)
    pen_prev, xprev = np.zeros(6), np.zeros(6)
    bounces = np.zeros(6, np.int64)
    muscles = I.muscles_arg(sim)
    I.rhs(kd, sim, w, 0.0, y, x0, True, k[0], 0.0, muscles)
    initial_contact(kd, w, x0, inside, pen_prev, xprev)
    I.rhs(kd, sim, w, 0.0, y, x0, True, k[0], 0.0, muscles)
    t, h, rtol, atol, T = 0.0, 1e-5, 1e-7, 1e-8, args.t_max
    log, states = [], []
    while t < T - 1e-14:
        last = t + h >= T
        if last:
            h = T - t
        step(kd, sim, w, tab, t, y, h, k, x0, True, ytmp, ynew, err, muscles)
        sc = atol + rtol * np.maximum(np.abs(y), np.abs(ynew))
        r = err / sc
        en = math.sqrt(float((r * r).mean()))
        fac = 0.9 * en ** (-1.0 / (p_ord + 1)) if en > 0 else 5.0
        log.append((t, h, en <= 1.0, int(np.argmax(np.abs(r)))))
        if en > 1.0:
            h *= max(0.2, fac)
            continue
        t += h
        y[:] = ynew
        if tab.fsal:
            k[0] = k[s - 1]
        else:
            I.rhs(kd, sim, w, t, y, x0, True, k[0], 0.0, muscles)
            imex_first_stage(sim, tab, k)
        states.append((t, y.copy()))
        if contact_update(kd, sim, w, x0, inside, pen_prev, xprev, bounces):
            I.rhs(kd, sim, w, t, y, x0, True, k[0], 0.0, muscles)
            imex_first_stage(sim, tab, k)
        if not last:
            h = min(h * min(5.0, max(0.2, fac)), 1e-3)
    lt = np.array([r[0] for r in log])
    lh = np.array([r[1] for r in log])
    la = np.array([r[2] for r in log])
    edges = [0.0, 0.005, 0.01, 0.015, 0.02, 0.03, 0.05, 0.08, 0.12, 0.2, 0.3, 0.5]
    edges = [e for e in edges if e < T] + [T]
    print(json.dumps({"method": args.method, "accepted": int(la.sum()), "rejected": int((~la).sum()),
                      "largest_error_component_rejected":
                          Counter(names[r[3]] for r in log if not r[2]).most_common(3)}))
    for a, b in zip(edges, edges[1:]):
        m = (lt >= a) & (lt < b)
        print(json.dumps({"window_ms": [a * 1e3, b * 1e3], "accepted": int((m & la).sum()),
                          "rejected": int((m & ~la).sum()),
                          "median_step_s": float(np.median(lh[m & la])) if (m & la).any() else None,
                          "largest_error_component":
                              Counter(names[r[3]] for r, mm in zip(log, m) if mm).most_common(2)}))
    ts = np.array([st[0] for st in states])
    lam = np.zeros((len(states), 12))
    ttheta0 = np.zeros(12, np.int64)
    clamped = np.zeros(12, np.int64)
    for si, (tt, yy) in enumerate(states):
        I.set_state(kd, sim, w, tt, yy)
        anatomical_angles(w)
        for i in range(12):
            p = sim.gen[i]
            th = generator_angle(i, w.ang, sim.gen)
            act = activation_level(tt, sim.act[i])
            g = act * t_theta(th, p)
            om = solve_omega_cc(act, th, yy[c0 + i], p)
            _, dp = p_and_dp(om, p)
            ttheta0[i] += g == 0.0
            if om <= p[WLO] or om >= p[WHI]:
                clamped[i] += 1
            elif g * dp != 0.0:
                lam[si, i] = -p[KSEC] / (g * dp)   # > 0: stable (P decreasing)
    for i, gname in enumerate(GENERATORS):
        row = {"generator": gname, "T_theta_zero_states": int(ttheta0[i]),
               "clamped_states": int(clamped[i]), "rising_branch_states": int((lam[:, i] < 0).sum())}
        for a, b in zip(edges, edges[1:]):
            m = (ts >= a) & (ts < b)
            row[f"max_stiffness_{a * 1e3:g}-{b * 1e3:g}ms"] = (
                float(np.abs(lam[m, i]).max()) if m.any() else None)
        print(json.dumps(row))


if __name__ == "__main__":
    main()
