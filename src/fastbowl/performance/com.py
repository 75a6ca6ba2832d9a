"""Whole-body centre of mass from joint centres and the bowler's segment parameters (5.6.5).

Each segment's COM lies on the line from its proximal to its distal joint centre at the
fraction ``com / length`` of the bowler file (docs/bowler-format.md), applied to the measured
segment, so a marker set whose segment lengths differ slightly from the bowler file still puts
each COM at the right place along the segment. Special cases, as in the model:

- feet: the MTP–ankle–heel triangle; COM at ``com_along_heel`` from the MTP along MTP→heel and
  ``com_normal`` perpendicular to it, towards the ankle (absolute distances, m);
- trunk+head: along the trunk line (hip centre→shoulder centre, angle q3) at the fraction
  ``com / length`` of the measured trunk+head length (hip centre→top of head);
- wobbling masses at their rest positions: on their segment's line at ``com`` from the proximal
  joint centre (as a fraction of the rigid segment's length; the trunk's as a fraction of its
  ``length``, the hip→shoulder distance).

The ball is: the model's whole-body COM (what ``fastbowl simulate`` reports and S2 scores)
counts every body of the model, the ball included, held or in flight; with a ``ball`` point
and the bowler's ``[ball] mass`` the ball is added at its marker.
"""

from __future__ import annotations

import numpy as np

# segment → (proximal point, distal point); "hip_centre"/"shoulder_centre" are derived.
_LINES = {
    "front_toes": ("front_mtp", "front_toe"),
    "front_shank": ("front_knee", "front_ankle"),
    "front_thigh": ("front_hip", "front_knee"),
    "front_upper_arm": ("front_shoulder", "front_elbow"),
    "front_forearm_hand": ("front_elbow", "front_hand"),
    "bowling_upper_arm": ("bowling_shoulder", "bowling_elbow"),
    "bowling_forearm": ("bowling_elbow", "bowling_wrist"),
    "bowling_hand": ("bowling_wrist", "bowling_hand_end"),
    "back_thigh": ("back_hip", "back_knee"),
    "back_shank": ("back_knee", "back_ankle"),
    "back_toes": ("back_mtp", "back_toe"),
}
_FEET = {"front_foot": ("front_mtp", "front_ankle", "front_heel"),
         "back_foot": ("back_mtp", "back_ankle", "back_heel")}


def _perp(u: np.ndarray) -> np.ndarray:
    return np.column_stack([-u[:, 1], u[:, 0]])


def segment_coms(p: dict[str, np.ndarray], bowler: dict) -> dict[str, tuple[float, np.ndarray]]:
    """name → (mass kg, COM position (n, 2) m) for every rigid segment and wobbling mass."""
    seg = bowler["segments"]
    wob = bowler.get("wobbling", {})
    hc = 0.5 * (p["front_hip"] + p["back_hip"])
    sc = 0.5 * (p["front_shoulder"] + p["bowling_shoulder"])
    out = {}
    for name, (a, b) in _LINES.items():
        s = seg[name]
        out[name] = (float(s["mass"]), p[a] + (s["com"] / s["length"]) * (p[b] - p[a]))
    for name, (mtp, ankle, heel) in _FEET.items():
        s = seg[name]
        d = p[heel] - p[mtp]
        u = d / np.linalg.norm(d, axis=1, keepdims=True)
        n = _perp(u)
        side = np.sign(np.sum((p[ankle] - p[mtp]) * n, axis=1, keepdims=True))
        side[side == 0] = 1.0
        out[name] = (float(s["mass"]), p[mtp] + s["com_along_heel"] * u + s["com_normal"] * side * n)
    th = seg["trunk_head"]
    e = sc - hc
    e1 = e / np.linalg.norm(e, axis=1, keepdims=True)
    le = np.linalg.norm(p["head_top"] - hc, axis=1, keepdims=True)
    out["trunk_head"] = (float(th["mass"]), hc + (th["com"] / th["length"]) * le * e1)
    for name, w in wob.items():
        if name == "trunk":
            frac = w["com"] / w.get("length", seg["trunk_head"]["length"])
            out["wobbling_trunk"] = (float(w["mass"]), hc + frac * e)
        else:
            a, b = _LINES[name]
            out[f"wobbling_{name}"] = (float(w["mass"]), p[a] + (w["com"] / seg[name]["length"]) * (p[b] - p[a]))
    return out


def whole_body_com(p: dict[str, np.ndarray], bowler: dict) -> tuple[np.ndarray, float]:
    """(COM position (n, 2) m, total mass kg) of the bowler (rigid + wobbling + the ball, when
    ``p`` has a ``ball`` point and the bowler a ``[ball]`` mass)."""
    parts = segment_coms(p, bowler)
    if "ball" in p and "mass" in bowler.get("ball", {}):
        parts["ball"] = (float(bowler["ball"]["mass"]), p["ball"])
    m = sum(v[0] for v in parts.values())
    com = sum(v[0] * v[1] for v in parts.values()) / m
    return com, m
