"""Benchmark of the muscle kernels: median ns per joint_torques call (warm), printed as JSON.

Runs the call in a compiled loop over a set of states along a plausible front-foot-contact
trajectory (the thesis bowler's generators and Appendix 11 activations), so the timing is the
kernel's, not Python's. A calibration (ns per math.exp in a compiled loop) is printed beside it,
because the shared machines are loaded unevenly. Usage: python bench/muscles.py [--repeats 7] [--calls 20000]
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np
from numba import njit

from fastbowl.bowler import load_bowler
from fastbowl.muscles.model import (
    initial_cc_angles, joint_torques, pack_torque_model,
)


@njit(cache=True)
def _loop(ts, angs, angvels, ccs, gen, act, pas, tau, dcc):
    s = 0.0
    for k in range(ts.shape[0]):
        joint_torques(ts[k], angs[k], angvels[k], ccs[k], gen, act, pas, tau, dcc)
        s += tau[2] + dcc[0]
    return s


@njit(cache=True)
def _exp_loop(n):
    s = 0.0
    for i in range(n):
        s += math.exp(-1e-9 * i)
    return s


def _ns_per_exp(repeats: int) -> float:
    """Calibration: ns per math.exp in a compiled loop on this machine, now (load varies)."""
    _exp_loop(10)
    best = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        _exp_loop(2_000_000)
        best.append((time.perf_counter() - t0) / 2_000_000 * 1e9)
    return float(np.median(best))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--calls", type=int, default=20000)
    args = ap.parse_args()
    gen, act, pas = pack_torque_model(load_bowler("felton2014")["torque"])
    d = math.pi / 180
    ang0 = np.array([180, 146.5, 170.5, 138.9, 205.7, 322.7, 71.8, 181.63, 207.3, 180, 140, 150, 100]) * d
    vel0 = np.array([0, 105, 193, -140, 0, 521, 239, 28.9, 0, 0, 0, 0, 0]) * d
    cc0 = initial_cc_angles(ang0, vel0, gen, act)
    rng = np.random.default_rng(1)
    n = args.calls
    ts = np.linspace(0.0, 0.15, n)
    angs = ang0 + ts[:, None] * vel0 + rng.normal(0, 0.01, (n, 13))
    angvels = vel0 + rng.normal(0, 0.5, (n, 13))
    ccs = cc0 + ts[:, None] * vel0[[1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 8, 8]] * np.array([1, -1] * 6) \
        + rng.normal(0, 0.01, (n, 12))
    tau, dcc = np.zeros(9), np.zeros(12)
    _loop(ts[:10], angs[:10], angvels[:10], ccs[:10], gen, act, pas, tau, dcc)  # compile / load
    per_call = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        _loop(ts, angs, angvels, ccs, gen, act, pas, tau, dcc)
        per_call.append((time.perf_counter() - t0) / n * 1e9)
    exp_ns = _ns_per_exp(args.repeats)
    med = float(np.median(per_call))
    print(json.dumps({"benchmark": "muscles.joint_torques", "calls_per_repeat": n,
                      "repeats": args.repeats, "median_ns_per_call": med,
                      "min_ns_per_call": float(np.min(per_call)),
                      "calibration_ns_per_exp": exp_ns,
                      "median_call_in_exp_units": med / exp_ns}))


if __name__ == "__main__":
    main()
