"""The front foot at contact: candidate readings of the thesis's foot numbers (docs/front-foot.md).

Each reading is the built-in bowler's data with the thesis's printed foot numbers (Appendix 8
natural lengths toe 0.028, MTP 0.060, heel 0.062 m; Appendix 12 foot triangle lb1 = 0.142,
lb2 = 0.212 m, thetaF = 0.628 rad; Appendix 9/11 initial state) read one way. For each it prints
(JSON) the height of the toe, MTP and heel at t = 0 against its natural length and, simulated in
torque mode from the bowler's initial state, the touchdown time of each front contact point (the
height crossing its natural length, interpolated between 0.1 ms samples), the front vertical force
at t = 0, its peak and the time of the peak, the minimum between the peak and release (the thesis's
"almost decays to zero", 10.1.1), the release time, ball speed, COM velocity at release and the
penalties incurred.

    python tools/front_foot_reading.py [--only NAME ...] [--no-simulate] [--flip] [--out FILE]

The heel's place in the foot is set through the bowler's own keys ([segments.front_foot]
mtp_heel, triangle_angle), with the foot's COM kept where the thesis puts it (com_along_heel,
com_normal re-expressed in the new triangle frame) unless the reading mirrors the triangle.
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import sys
import tomllib

import numpy as np

from fastbowl.bowler import Bowler, builtin_path, validate
from fastbowl.simulate import simulate

PRINTED_NATURAL = {"toe": 0.028, "mtp": 0.060, "heel": 0.062}     # Appendix 8
FFC_THRESHOLD_N = 25.0                                            # section 5.5.1
POINTS = ("toe", "mtp", "heel")


def builtin_data() -> dict:
    with open(builtin_path("felton2014"), "rb") as fh:
        return tomllib.load(fh)


def _e(angle: float) -> np.ndarray:
    return np.array([math.cos(angle), math.sin(angle)])


def foot_frame(foot: dict) -> tuple[np.ndarray, np.ndarray]:
    """Heel and COM of the front foot in the foot frame b (x along B1 = MTP->ankle), from the MTP (m)."""
    th = foot["triangle_angle"]
    heel = foot["mtp_heel"] * _e(th)
    com = foot["com_along_heel"] * _e(th) - foot["com_normal"] * _e(th + math.pi / 2)
    return heel, com


def set_heel(foot: dict, heel_b: np.ndarray, com_b: np.ndarray | None = None) -> None:
    """Put the heel point at ``heel_b`` (foot frame b, from the MTP) and the COM at ``com_b``
    (default: where it is now), in the bowler's keys: the triangle angle is taken in (0, 2 pi)."""
    _, com_now = foot_frame(foot)
    com = com_now if com_b is None else com_b
    th = math.atan2(heel_b[1], heel_b[0]) % (2 * math.pi)
    foot["mtp_heel"] = float(np.hypot(*heel_b))
    foot["triangle_angle"] = th
    foot["com_along_heel"] = float(com @ _e(th))
    foot["com_normal"] = float(-(com @ _e(th + math.pi / 2)))


def _natural(d: dict, value: float) -> None:
    d["contact"]["front"]["heel"]["natural_length"] = value


def _printed(d: dict) -> None:
    """The printed numbers: the heel natural length and the foot's printed values (its thesis_value)."""
    _natural(d, PRINTED_NATURAL["heel"])
    f = d["segments"]["front_foot"]
    f.update(f.pop("thesis_value", {}))
    f.pop("reasoning", None)


def _triangle_negated(d: dict) -> None:
    """thetaF read as -0.628 rad: the triangle mirrored about B1 (heel and COM on the other side)."""
    _printed(d)
    f = d["segments"]["front_foot"]
    heel, com = foot_frame(f)
    set_heel(f, heel * [1, -1], com * [1, -1])


def _flip_ankle(d: dict) -> None:
    """q22 read with the opposite sign (theta_c = theta_b - q22): initial angle and velocity negated."""
    j = d["initial"]["joints"]["front_ankle"]
    j["angle"], j["velocity"] = -j["angle"], -j["velocity"]


def _ankle_flipped(d: dict) -> None:
    _printed(d)
    _flip_ankle(d)


def _both_flipped(d: dict) -> None:
    _triangle_negated(d)
    _flip_ankle(d)


def _heel_from_ankle(d: dict) -> None:
    """The heel hung from the ankle (P4 = P3 + lb2 tf1) instead of the MTP (Appendix 12: P2 + lb2 tf1)."""
    _printed(d)
    f = d["segments"]["front_foot"]
    heel, _ = foot_frame(f)
    set_heel(f, heel + np.array([f["length"], 0.0]))


def _lengths_swapped(d: dict) -> None:
    """lb1 and lb2 swapped (the constants' comment 'from MTP to HEEL AND ANKLE'): ankle 0.212, heel 0.142."""
    _printed(d)
    f = d["segments"]["front_foot"]
    f["length"], f["mtp_heel"] = f["mtp_heel"], f["length"]


def _angle_at_heel(d: dict) -> None:
    """thetaF = 0.628 read as the triangle's angle at the heel, not at the MTP (sine rule)."""
    _printed(d)
    f = d["segments"]["front_foot"]
    lb1, lb2, th = f["length"], f["mtp_heel"], f["triangle_angle"]
    # angle at the ankle from lb2 / sin(heel angle) = lb1 / sin(ankle angle); the obtuse/acute root
    # that gives the smaller MTP angle (the heel nearer the sole line)
    ankle = math.pi - math.asin(min(1.0, lb2 * math.sin(th) / lb1))
    mtp = math.pi - th - ankle
    heel_len = lb1 * math.sin(ankle) / math.sin(th)
    set_heel(f, heel_len * _e(mtp))


def _ocr(value: float):
    def apply(d: dict) -> None:
        _printed(d)
        _natural(d, value)
    return apply


def _initial_geometry(d: dict) -> dict:
    """Foot angles and MTP velocity at t = 0 of the bowler's initial state (0.1 ms of simulation
    are not needed: the t = 0 sample is the initial state)."""
    r = simulate(_bowler(d), "torque", t_max=0.0, output_dt=1e-4)
    p = {k: r.points[f"front_{k}"][0] for k in ("toe", "mtp", "ankle")}
    theta_a = math.atan2(*(p["mtp"] - p["toe"])[::-1])
    theta_b = math.atan2(*(p["ankle"] - p["mtp"])[::-1])
    return {"theta_a": theta_a, "theta_b": theta_b, "toe": p["toe"],
            "mtp_vy": float(r.velocities["front_mtp"][0][1])}


def least_triangle_angle(d: dict) -> float:
    """The largest foot-triangle angle (3 decimals, as printed) for which the heel is still at or
    above its printed natural length when the MTP's spring reaches the 25 N FFC threshold, the foot
    turning about the toe at the initial MTP angle (docs/front-foot.md, 'The chosen reading')."""
    g = _initial_geometry(d)
    c = d["contact"]["front"]
    la = d["segments"]["front_toes"]["length"]
    lb2 = d["segments"]["front_foot"]["mtp_heel"]
    k, cv = c["mtp"]["vertical_stiffness"], c["mtp"]["vertical_damping"]
    depth = FFC_THRESHOLD_N / (k + cv * abs(g["mtp_vy"]))     # R = k d + c d |v| at the threshold
    mtp_y = PRINTED_NATURAL["mtp"] - depth
    theta_a = math.pi - math.asin((mtp_y - g["toe"][1]) / la)   # toe -> MTP pointing back and up
    theta_b = theta_a + (g["theta_b"] - g["theta_a"])          # q21 held at its initial angle
    heel_dir = math.pi - math.asin((PRINTED_NATURAL["heel"] - mtp_y) / lb2)
    return math.floor((heel_dir - theta_b) * 1000) / 1000


def _least_triangle(d: dict) -> None:
    _printed(d)
    f = d["segments"]["front_foot"]
    heel, com = foot_frame(f)
    th = least_triangle_angle(d)
    set_heel(f, f["mtp_heel"] * _e(th), com)


def _heel_at_natural_triangle(d: dict) -> None:
    """thetaF that puts the heel exactly at its printed natural length at t = 0 (the edge)."""
    _printed(d)
    g = _initial_geometry(d)
    f = d["segments"]["front_foot"]
    mtp_y = g["toe"][1] + d["segments"]["front_toes"]["length"] * math.sin(g["theta_a"])
    heel_dir = math.pi - math.asin((PRINTED_NATURAL["heel"] - mtp_y) / f["mtp_heel"])
    _, com = foot_frame(f)
    set_heel(f, f["mtp_heel"] * _e(heel_dir - g["theta_b"]), com)


def _ankle_change(d: dict, keep_toes: bool) -> None:
    """Change the initial ankle angle q22 (the toe, the root, stays where Appendix 9 puts it) until
    the heel is at its printed natural length; with ``keep_toes`` the MTP angle q21 turns back by
    the same amount, so that the toe segment, and the MTP's height, stay as printed."""
    _printed(d)
    f = d["segments"]["front_foot"]
    g = _initial_geometry(d)
    la, lb2, th = d["segments"]["front_toes"]["length"], f["mtp_heel"], f["triangle_angle"]

    def heel_y(tb):
        ta = g["theta_a"] if keep_toes else tb - (g["theta_b"] - g["theta_a"])
        return g["toe"][1] + la * math.sin(ta) + lb2 * math.sin(tb + th)

    lo, hi = g["theta_b"] - 0.6, g["theta_b"]     # heel_y falls with theta_b on this interval
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if heel_y(mid) > PRINTED_NATURAL["heel"] else (lo, mid)
    turn = g["theta_b"] - lo
    d["initial"]["joints"]["front_ankle"]["angle"] += turn          # theta_b = theta_c - q22
    if keep_toes:
        d["initial"]["joints"]["front_mtp"]["angle"] -= turn        # theta_a = theta_b - q21


def _ankle_least(d: dict) -> None:
    _ankle_change(d, keep_toes=False)


def _ankle_and_mtp(d: dict) -> None:
    _ankle_change(d, keep_toes=True)


READINGS = {
    "printed": ("Appendix 8 natural lengths, Appendix 12 foot triangle, Appendix 9/11 initial state", _printed),
    "heel_0.0068": ("printed foot, heel natural length read as its height at FFC (the built-in bowler before docs/front-foot.md)", lambda d: (_printed(d), _natural(d, 0.0068))),
    "triangle_negated": ("thetaF = -0.628 rad (triangle mirrored about MTP->ankle)", _triangle_negated),
    "ankle_sign_flipped": ("q22 with the opposite sign (ankle 213.5 deg by ABCF = pi + q22)", _ankle_flipped),
    "both_flipped": ("thetaF and q22 both negated", _both_flipped),
    "heel_from_ankle": ("heel = ankle + lb2 tf1 instead of MTP + lb2 tf1", _heel_from_ankle),
    "lb1_lb2_swapped": ("MTP->ankle 0.212 m, MTP->heel 0.142 m", _lengths_swapped),
    "thetaF_at_heel_vertex": ("0.628 rad read as the triangle's angle at the heel", _angle_at_heel),
    "ocr_heel_0.002": ("printed foot, heel natural length 0.002 m (OCR '6' for '0')", _ocr(0.002)),
    "ocr_heel_0.0062": ("printed foot, heel natural length 0.0062 m (OCR dropped a zero)", _ocr(0.0062)),
    "thetaF_heel_at_natural": ("least change, the edge: thetaF putting the heel at 0.062 m at t = 0", _heel_at_natural_triangle),
    "thetaF_least_25N": ("least change, chosen: thetaF so the heel stays clear until the MTP carries 25 N", _least_triangle),
    "ankle_q22_least": ("least ankle change: q22 putting the heel at 0.062 m at t = 0", _ankle_least),
    "ankle_q22_and_mtp_q21": ("q22 as ankle_q22_least, q21 turned back so toe and MTP keep their heights", _ankle_and_mtp),
    "builtin": ("the built-in bowler as shipped (the chosen reading, [segments.front_foot])", lambda d: None),
}


def _bowler(d: dict) -> Bowler:
    validate(d, "front_foot_reading")
    return Bowler(data=d, path="front_foot_reading", name="felton2014")


def reading_data(name: str) -> dict:
    d = copy.deepcopy(builtin_data())
    READINGS[name][1](d)
    return d


def _crossing(t: np.ndarray, h: np.ndarray, level: float) -> float | None:
    """First time the height h(t) is at or below level, linearly interpolated; None if never."""
    below = h <= level
    if not below.any():
        return None
    i = int(np.argmax(below))
    if i == 0:
        return 0.0
    f = (h[i - 1] - level) / (h[i - 1] - h[i])
    return float(t[i - 1] + f * (t[i] - t[i - 1]))


def changes(d: dict) -> dict:
    """Keys of the reading that differ from the printed values (heel natural length 0.062)."""
    base = reading_data("printed")
    out = {}
    f0, f1 = base["segments"]["front_foot"], d["segments"]["front_foot"]
    for k in ("length", "mtp_heel", "triangle_angle", "com_along_heel", "com_normal"):
        if abs(f0[k] - f1[k]) > 1e-12:
            out[f"segments.front_foot.{k}"] = [f0[k], f1[k]]
    for p in POINTS:
        a, b = base["contact"]["front"][p]["natural_length"], d["contact"]["front"][p]["natural_length"]
        if abs(a - b) > 1e-12:
            out[f"contact.front.{p}.natural_length"] = [a, b]
    for j in ("front_mtp", "front_ankle"):
        for k in ("angle", "velocity"):
            a, b = base["initial"]["joints"][j][k], d["initial"]["joints"][j][k]
            if abs(a - b) > 1e-12:
                out[f"initial.joints.{j}.{k}"] = [a, b]
    return out


def evaluate(d: dict, run: bool = True) -> dict:
    """Heights at t = 0 and, with ``run``, the torque-driven run's contact and force figures."""
    nat = {p: d["contact"]["front"][p]["natural_length"] for p in POINTS}
    out: dict = {"natural_length_m": nat}
    if not run:
        r = simulate(_bowler(d), "torque", t_max=0.0, output_dt=1e-4)
    else:
        r = simulate(_bowler(d), "torque", output_dt=1e-4)
    y0 = {p: float(r.points[f"front_{p}"][0][1]) for p in POINTS}
    out["height_t0_m"] = y0
    out["clearance_t0_m"] = {p: y0[p] - nat[p] for p in POINTS}
    out["sole_angle_t0_deg"] = math.degrees(math.atan2(*(r.points["front_heel"][0] - r.points["front_mtp"][0])[::-1]))
    out["front_vertical_force_t0_N"] = float(r.grf["front_total"][0, 1])
    if not run:
        return out
    s = r.summary
    t = r.time
    t_end = s["release_time_s"] if s["released"] else s["end_time_s"]
    td = {p: _crossing(t, r.points[f"front_{p}"][:, 1], nat[p]) for p in POINTS}
    out["touchdown_s"] = td
    landed = sorted((v, p) for p, v in td.items() if v is not None)
    out["contact_order"] = [p for _, p in landed]
    fy = r.grf["front_total"][:, 1]
    upto = t <= t_end + 1e-12
    i_pk = int(np.argmax(np.where(upto, fy, -np.inf)))
    out["peak_front_vertical_N"] = float(fy[i_pk])
    out["peak_time_s"] = float(t[i_pk])
    after = np.where(upto & (t > t[i_pk]), fy, np.inf)
    if np.isfinite(after).any():
        i_mn = int(np.argmin(after))
        out["min_after_peak_N"] = float(fy[i_mn])
        out["min_time_s"] = float(t[i_mn])
        later = np.where(upto & (t > t[i_mn]), fy, -np.inf)
        if np.isfinite(later).any():
            out["max_after_min_N"] = float(later.max())
            out["max_after_min_time_s"] = float(t[int(np.argmax(later))])
    out["peak_point_N"] = {p: float(r.grf[f"front_{p}"][upto, 1].max()) for p in POINTS}
    out["status"] = s["status"]
    out["release_time_s"] = s["release_time_s"]
    out["ball_release_speed_mps"] = s["ball_release_speed_mps"]
    out["ball_release_velocity_mps"] = s["ball_release_velocity_mps"]
    out["com_velocity_release_mps"] = s["com_velocity_release_mps"]
    out["net_impulse_Ns"] = s["net_impulse_Ns"]
    out["penalties_incurred"] = {k: v for k, v in s.get("penalties", {}).items() if v > 0}
    out["front_ankle_max_deg"] = float(np.degrees(r.joint_angles["front_ankle"][upto].max()))
    return out


def order_flip_triangle_angle(lo: float = 0.30, hi: float = 0.628, tol: float = 1e-4) -> list[float]:
    """Bracket (to ``tol`` rad) of the triangle angle at which the torque-driven run from the
    printed initial state stops landing the MTP before the heel (printed numbers otherwise)."""
    def mtp_first(th: float) -> bool:
        d = reading_data("printed")
        f = d["segments"]["front_foot"]
        _, com = foot_frame(f)
        set_heel(f, f["mtp_heel"] * _e(th), com)
        r = simulate(_bowler(d), "torque", t_max=0.01, output_dt=1e-5)
        nat = {p: d["contact"]["front"][p]["natural_length"] for p in POINTS}
        td = {p: _crossing(r.time, r.points[f"front_{p}"][:, 1], nat[p]) for p in ("mtp", "heel")}
        return td["heel"] is None or td["mtp"] < td["heel"]

    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if mtp_first(mid) else (lo, mid)
    return [lo, hi]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", choices=sorted(READINGS), help="readings to evaluate")
    ap.add_argument("--no-simulate", action="store_true", help="heights at t = 0 only")
    ap.add_argument("--out", help="also write the JSON here")
    ap.add_argument("--flip", action="store_true",
                    help="also bracket the triangle angle at which the MTP stops landing first")
    a = ap.parse_args(argv)
    res: dict = {}
    if a.flip:
        res["order_flip_triangle_angle_rad"] = order_flip_triangle_angle()
    for name in a.only or READINGS:
        d = reading_data(name)
        res[name] = {"reading": READINGS[name][0], "changed_from_print": changes(d),
                     **evaluate(d, run=not a.no_simulate)}
        print(f"{name}: done", file=sys.stderr, flush=True)
    text = json.dumps(res, indent=1)
    print(text)
    if a.out:
        with open(a.out, "w") as fh:
            fh.write(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
