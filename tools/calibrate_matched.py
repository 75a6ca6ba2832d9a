"""Calibrate the stand-ins of the built-in bowler so that its torque-driven run is the thesis's
matched trial (issue "The torque-driven bowler", item 5).

The thesis's matched simulation (chapter 8, Appendix 11) used fitted Fourier functions of the trunk
angle for the massless pelvis and shoulder segments and the variable lengths, and one release
angle; none of their values is printed, so the built-in bowler carries stand-ins
(tools/standin_trunk_functions.py: straight lines in trunk angle from the FFC anchors of
Table 9.1 to a stand-in release posture at q3 = 30 deg). This tool varies ONLY those stand-ins —
the release-posture end of each line and the release angle — inside the bounds below, and scores
the torque-driven run against the recorded trial-1 figures with the issue's tolerances:

    ball release speed 35.3 m/s +-3 %        COM velocity at release (2.99, 0.50) m/s +-0.3 m/s
    net impulse (-195, +166) N s +-15 %      no penalties (sections 7.3.2, 8.3.2, Table 8.2)

score = sum over the five figures of (error / tolerance)^2 + penalties (1 per degree outside
Table 8.2, 1 per cm of foot or wobbling excess, 10 per foot take-off); a run that does not
release scores 100 + the degrees its bowling shoulder fell short of the release angle. Every
figure is within its tolerance when each term is <= 1. (With the thesis's printed front-heel
natural length, 0.062 m, the heel started 5.5 cm inside its spring and the front ankle went
11-19 deg beyond its Table 8.2 bound whatever the stand-ins; the built-in bowler reads the heel
natural length as the heel's height at FFC instead: bowler file [contact.front.heel].)

    python tools/calibrate_matched.py --evaluate            # score the built-in bowler as it is
    python tools/calibrate_matched.py --evals 200 --checkpoint runs/calib.sqlite [--resume]
        [--write src/fastbowl/bowlers/felton2014.toml]

Prints the best parameters and the TOML of the calibrated functions. Seeded (CMA-ES, --seed).
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import re
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from standin_trunk_functions import LINES, fit  # noqa: E402

TARGETS = {  # name: (target, tolerance)
    "ball_speed_mps": (35.3, 0.03 * 35.3),
    "com_vx_release_mps": (2.99, 0.3),
    "com_vy_release_mps": (0.50, 0.3),
    "net_impulse_x_Ns": (-195.0, 0.15 * 195.0),
    "net_impulse_y_Ns": (166.0, 0.15 * 166.0),
}

# (name, bounds, unit): the release-posture value of each stand-in line (in the units of LINES),
# and the release angle. Bounds: orientation ends +-40 deg around the stand-in (the stand-in
# itself is a guess of the release posture), lengths between clearly implausible limits.
PARAMS = (
    ("pelvis_orientation", (-120.0, -40.0), "deg"),
    ("shoulder_orientation", (45.0, 125.0), "deg"),
    ("pelvis_length", (0.04, 0.20), "m"),
    ("shoulder_length", (0.15, 0.38), "m"),
    ("trunk_head_length", (0.80, 0.909), "m"),
    ("hip_shoulder_length", (0.55, 0.65), "m"),
    ("release_angle", (130.0, 200.0), "deg"),
)


def apply(data: dict, x) -> dict:
    """A copy of the bowler data with the stand-ins set from parameter vector x."""
    d = copy.deepcopy(data)
    for (name, _, _), v in zip(PARAMS, x):
        if name == "release_angle":
            d["release"]["shoulder_angle"] = math.radians(float(v))
            continue
        f_ffc, _, scale, _ = LINES[name]
        a0, ac, bs, _ = fit(f_ffc, float(v), scale)
        tf = d["trunk_functions"][name]
        tf["a0"], tf["a"], tf["b"] = float(a0), [float(c) for c in ac], [float(c) for c in bs]
    return d


def figures(r) -> dict:
    s = r.summary
    out = {"released": bool(s["released"]), "release_time_s": s["release_time_s"]}
    if s["released"]:
        out["ball_speed_mps"] = s["ball_release_speed_mps"]
        out["com_vx_release_mps"], out["com_vy_release_mps"] = s["com_velocity_release_mps"]
    out["net_impulse_x_Ns"], out["net_impulse_y_Ns"] = s["net_impulse_Ns"]
    out["penalties"] = s["penalties"]
    return out


def penalty_score(p: dict) -> float:
    total = 0.0
    for k, v in p.items():
        if k.endswith("_deg"):
            total += v
        elif k.endswith("_m"):
            total += 100.0 * v
        elif k in ("foot_take_offs", "foot_off_ground_at_end"):
            total += 10.0 * v
    return total


def score_result(r, release_angle_deg: float) -> tuple[float, dict]:
    f = figures(r)
    comps = {"penalties": penalty_score(f["penalties"])}
    if not f["released"]:
        reached = float(np.degrees(np.max(r.joint_angles["bowling_shoulder"])))
        comps["no_release"] = 100.0 + max(0.0, release_angle_deg - reached)
        return comps["no_release"] + comps["penalties"], comps
    for k, (target, tol) in TARGETS.items():
        comps[k] = ((f[k] - target) / tol) ** 2
    return float(sum(comps.values())), comps


class Objective:
    """Picklable score function for the optimisation engine."""

    def __init__(self, data: dict):
        self.data = data

    def __call__(self, x):
        from fastbowl.bowler import Bowler, validate
        from fastbowl.simulate import simulate

        d = apply(self.data, x)
        validate(d, "calibration")
        r = simulate(Bowler(data=d, path="calibration", name="calibration"), "torque")
        if r.summary["status"] != "ok":
            return math.inf
        return score_result(r, float(x[-1]))


def current_x(data: dict) -> list[float]:
    x = []
    for name, _, _ in PARAMS:
        if name == "release_angle":
            x.append(math.degrees(data["release"]["shoulder_angle"]))
        else:
            x.append(data["trunk_functions"][name].get("calibrated_release_value",
                                                        LINES[name][1]))
    return x


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--evaluate", action="store_true", help="score the built-in bowler and stop")
    ap.add_argument("--evals", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--sigma", type=float, default=0.15, help="CMA-ES initial step (unit box)")
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--checkpoint", default=None)
    ap.add_argument("--resume", action="store_true")
    ap.add_argument("--write", default=None, metavar="BOWLER_TOML",
                    help="write the calibrated values into this bowler file (in place; the "
                    "coefficients, calibrated_release_value, calibration note and release angle)")
    ap.add_argument("--x0", default=None, help="start point: comma-separated values in the units of "
                    "PARAMS (default: the bowler's current stand-ins)")
    args = ap.parse_args(argv)

    from fastbowl.bowler import load_bowler
    from fastbowl.simulate import simulate

    base = load_bowler("felton2014")
    if args.evaluate:
        r = simulate(base, "torque")
        total, comps = score_result(r, math.degrees(base["release"]["shoulder_angle"]))
        print(json.dumps({"score": total, "components": comps, "figures": figures(r)}, indent=1))
        return 0

    from fastbowl.optimise import minimize

    x0 = [float(v) for v in args.x0.split(",")] if args.x0 else current_x(base.data)
    res = minimize(Objective(base.data), bounds=[b for _, b, _ in PARAMS], method="cmaes",
                   seed=args.seed, max_evaluations=args.evals, workers=args.workers,
                   checkpoint=args.checkpoint, resume=args.resume, x0=x0, sigma0=args.sigma)
    print(json.dumps({"score": res.fun, "components": res.components, "nfev": res.nfev,
                      "x": {n: float(v) for (n, _, _), v in zip(PARAMS, res.x)}}, indent=1))
    d = apply(base.data, res.x)
    for (name, _, _), v in zip(PARAMS, res.x):
        if name == "release_angle":
            print(f"[release]\nshoulder_angle = {d['release']['shoulder_angle']!r}\n")
            continue
        tf = d["trunk_functions"][name]
        print(f"[trunk_functions.{name}]\na0 = {tf['a0']!r}\na = {tf['a']!r}\nb = {tf['b']!r}\n"
              f"calibrated_release_value = {float(v)!r}\n")
    if args.write:
        write_calibration(Path(args.write), d, res.x, res.nfev, args.seed)
    return 0


def _set_key(text: str, table: str, key: str, value: str) -> str:
    """Replace `key = ...` (one line) inside [table] of a TOML text."""
    start = text.index(f"[{table}]\n")
    nxt = re.search(r"^\[", text[start + 1:], re.M)
    end = start + 1 + nxt.start() if nxt else len(text)
    block, n = re.subn(rf"^{key} = .*$", lambda _: f"{key} = {value}", text[start:end], count=1,
                       flags=re.M)
    if n != 1:
        raise SystemExit(f"{table}.{key} not found in the bowler file")
    return text[:start] + block + text[end:]


def write_calibration(path: Path, d: dict, x, nfev: int, seed: int) -> None:
    text = path.read_text()
    for (name, (lo, hi), unit), v in zip(PARAMS, x):
        if name == "release_angle":
            text = _set_key(text, "release", "shoulder_angle", repr(d["release"]["shoulder_angle"]))
            text = _set_key(text, "release", "reasoning", json.dumps(
                f"calibrated with the trunk functions (tools/calibrate_matched.py, CMA-ES seed {seed}, "
                f"{nfev} torque-driven runs): {float(v):.1f} deg of the anatomical bowling-shoulder "
                "angle (AHSE), first guess 150 deg; the thesis chose it inside the window of recorded "
                "shoulder angles before release (section 7.2.2.2); max_time bounds a simulation that "
                "never releases"))
            continue
        table = f"trunk_functions.{name}"
        tf = d["trunk_functions"][name]
        text = _set_key(text, table, "a0", repr(tf["a0"]))
        text = _set_key(text, table, "a", repr(tf["a"]))
        text = _set_key(text, table, "b", repr(tf["b"]))
        text = _set_key(text, table, "calibrated_release_value", repr(float(v)))
        shown = f"{float(v):.4g} {unit}"
        text = _set_key(text, table, "calibration", json.dumps(
            f"calibrated: tools/calibrate_matched.py (CMA-ES, seed {seed}, {nfev} torque-driven "
            "runs) moved the release-posture end of the stand-in line so that the torque-driven run "
            "matches the recorded trial-1 ball speed, COM velocity at release and net impulse with no "
            f"penalties (README, matched trial); value at q3 = 30 deg: {shown} (bounds {lo:g} to "
            f"{hi:g})"))
    path.write_text(text)


if __name__ == "__main__":
    raise SystemExit(main())
