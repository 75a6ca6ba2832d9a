"""Penalty quantities of the thesis (sections 7.3.2, 8.3.2; Table 8.2), from a simulation.

Each value is how far the run went beyond a limit (0 when inside), in the unit of its name;
the scoring layer weighs them (1% per degree in matching, -1 per degree in optimisation).
"""

from __future__ import annotations

import math

import numpy as np

from fastbowl.model import layout as L

FOOT_VERTICAL_LIMIT_M = 0.06     # front ankle movement from first contact (section 7.3.2)
FOOT_HORIZONTAL_LIMIT_M = 0.09
WOBBLING_LIMITS_M = {"front_shank": 0.045, "back_shank": 0.045, "front_thigh": 0.07,
                     "back_thigh": 0.07, "trunk": 0.10}
_WOBBLE_COORDS = {"front_shank": "wc", "front_thigh": "wd", "trunk": "we", "back_thigh": "wk",
                  "back_shank": "wl"}
#: Table 8.2 anatomical bounds (deg): (lower, upper), None = no bound
ANGLE_BOUNDS_DEG = {"front_ankle": (None, 150.0), "front_knee": (None, 200.0),
                    "front_hip": (None, 210.0), "bowling_elbow": (None, 194.0),
                    "bowling_wrist": (90.0, 225.0)}


def penalties(result, t_end: float) -> dict[str, float]:
    """Penalty quantities over [0, t_end] (release, or the end of the run)."""
    t = result.time
    upto = t <= t_end + 1e-12
    out: dict[str, float] = {}
    grf_y = sum(result.grf[f"front_{p}"][:, 1] for p in ("toe", "mtp", "heel"))
    loaded = grf_y > 0.0
    if loaded[upto].any():
        i0 = int(np.argmax(loaded))
        ank = result.points["front_ankle"]
        d = ank[upto][i0:] - ank[i0]
        out["foot_vertical_excess_m"] = max(0.0, float(np.abs(d[:, 1]).max()) - FOOT_VERTICAL_LIMIT_M)
        out["foot_horizontal_excess_m"] = max(0.0, float(np.abs(d[:, 0]).max()) - FOOT_HORIZONTAL_LIMIT_M)
        lo = loaded[upto][i0:]
        out["foot_take_offs"] = float(np.sum(lo[:-1] & ~lo[1:]))
        out["foot_off_ground_at_end"] = float(not lo[-1])
    else:
        out["foot_vertical_excess_m"] = 0.0
        out["foot_horizontal_excess_m"] = 0.0
        out["foot_take_offs"] = 0.0
        out["foot_off_ground_at_end"] = 1.0
    for name, key in _WOBBLE_COORDS.items():
        a = result.q[upto, L.CI[f"{key}_along"]]
        p = result.q[upto, L.CI[f"{key}_perp"]]
        out[f"wobbling_{name}_excess_m"] = max(0.0, float(np.hypot(a, p).max(initial=0.0)) - WOBBLING_LIMITS_M[name])
    for joint, (lo_, hi_) in ANGLE_BOUNDS_DEG.items():
        a = np.degrees(result.joint_angles[joint][upto])
        ex = 0.0
        if hi_ is not None:
            ex = max(ex, float(a.max(initial=-math.inf)) - hi_)
        if lo_ is not None:
            ex = max(ex, lo_ - float(a.min(initial=math.inf)))
        out[f"{joint}_beyond_range_deg"] = max(0.0, ex)
    return out
