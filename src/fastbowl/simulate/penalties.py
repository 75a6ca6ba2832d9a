"""Penalty quantities of the thesis (sections 7.3.2, 8.3.2; Table 8.2), from a simulation.

Each value is how far the run went beyond a limit (0 when inside), in the unit of its name;
the scoring layer weighs them (1% per degree in matching, -1 per degree in optimisation).
The law is written once, in the compiled ``penalty_values``: the summary observation calls it
on its sampled arrays (no Python per run), ``penalties`` on a result's time series.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, typeof
from numba.core import types

from fastbowl.model import layout as L
from fastbowl.bowler import JOINTS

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
#: the keys of penalties(), in penalty_values' order
PENALTY_NAMES = (("foot_vertical_excess_m", "foot_horizontal_excess_m", "foot_take_offs",
                  "foot_off_ground_at_end")
                 + tuple(f"wobbling_{n}_excess_m" for n in _WOBBLE_COORDS)
                 + tuple(f"{j}_beyond_range_deg" for j in ANGLE_BOUNDS_DEG))
N_PENALTIES = len(PENALTY_NAMES)
#: joints whose anatomical angle is reduced to [0, 2 pi) (they follow a trunk function)
WRAPPED = ("front_hip", "back_hip", "front_shoulder", "bowling_shoulder")
#: penalty_values' tables: wobbling coordinates (along, perp) and limits; bounded joints, their
#: column in an angle array (bowler.JOINTS order), whether it is wrapped,
#: lower and upper bounds in degrees (-inf / inf: none)
_WOB = np.array([[L.CI[f"{k}_along"], L.CI[f"{k}_perp"]] for k in _WOBBLE_COORDS.values()],
                np.int64)
_WOB_LIM = np.array([WOBBLING_LIMITS_M[n] for n in _WOBBLE_COORDS])
_ANG = np.array([JOINTS.index(j) for j in ANGLE_BOUNDS_DEG], np.int64)
_ANG_WRAP = np.array([j in WRAPPED for j in ANGLE_BOUNDS_DEG], np.bool_)
_ANG_LO = np.array([-math.inf if lo is None else lo for lo, _ in ANGLE_BOUNDS_DEG.values()])
_ANG_HI = np.array([math.inf if hi is None else hi for _, hi in ANGLE_BOUNDS_DEG.values()])
_FRONT = np.array([k for k, (_, foot, _p) in enumerate(L.CONTACTS) if foot == "front"], np.int64)
_TWO_PI = 2.0 * math.pi
_DEG = 180.0 / math.pi   # np.degrees' factor (the same bits)


@njit(cache=True, no_cfunc_wrapper=True, _nrt=False)
def penalty_values(times, t_end, grf, front, pos, ankle, q, ang, wob, wob_lim, ang_col, ang_wrap,
                   ang_lo, ang_hi, out):
    """The penalty quantities over [0, t_end] into out[N_PENALTIES] (PENALTY_NAMES order).

    times [n] s (ascending); grf [n, 6, 2] N per contact point (front: its front-foot rows);
    pos [n, k, 2] m, ankle: the front ankle's column; q [n, NQ]; ang [n, >= 13] rad anatomical
    angles, bowler.JOINTS order (the WRAPPED ones reduced here, as the output does: reducing
    an angle already in [0, 2 pi) again gives its own bits)."""
    n = 0
    while n < times.shape[0] and times[n] <= t_end + 1e-12:
        n += 1
    i0 = -1
    was = False
    offs = 0.0
    for i in range(n):
        fy = 0.0 + grf[i, front[0], 1] + grf[i, front[1], 1] + grf[i, front[2], 1]
        if fy > 0.0:
            if i0 < 0:
                i0 = i
            was = True
        elif i0 >= 0:
            if was:
                offs += 1.0
            was = False
    if i0 >= 0:
        dv = 0.0
        dh = 0.0
        for i in range(i0, n):
            # numpy's max: a NaN, once met, stays ("not v <= m" takes a NaN v)
            v = abs(pos[i, ankle, 0] - pos[i0, ankle, 0])
            if dh == dh and not v <= dh:
                dh = v
            v = abs(pos[i, ankle, 1] - pos[i0, ankle, 1])
            if dv == dv and not v <= dv:
                dv = v
        # Python's max(0.0, x): 0 for x <= 0 and for NaN
        x = dv - FOOT_VERTICAL_LIMIT_M
        out[0] = x if x > 0.0 else 0.0
        x = dh - FOOT_HORIZONTAL_LIMIT_M
        out[1] = x if x > 0.0 else 0.0
        out[2] = offs
        out[3] = 0.0 if was else 1.0
    else:
        out[0] = 0.0
        out[1] = 0.0
        out[2] = 0.0
        out[3] = 1.0
    k = 4
    for j in range(wob.shape[0]):
        m = 0.0
        for i in range(n):
            v = math.hypot(q[i, wob[j, 0]], q[i, wob[j, 1]])
            if m == m and not v <= m:
                m = v
        x = m - wob_lim[j]
        out[k] = x if x > 0.0 else 0.0
        k += 1
    for j in range(ang_col.shape[0]):
        hi = -math.inf
        lo = math.inf
        for i in range(n):
            a = ang[i, ang_col[j]]
            if ang_wrap[j]:
                a = a % _TWO_PI
            if hi == hi and not a <= hi:
                hi = a
            if lo == lo and not a >= lo:
                lo = a
        ex = 0.0
        if ang_hi[j] < math.inf:
            x = hi * _DEG - ang_hi[j]
            ex = x if x > 0.0 else 0.0
        if ang_lo[j] > -math.inf:
            d = ang_lo[j] - lo * _DEG
            ex = d if d > ex else ex
        out[k] = ex if ex > 0.0 else 0.0
        k += 1


def penalty_array(times, t_end, grf, pos, ankle, q, ang) -> np.ndarray:
    """penalty_values on arrays (see there): float64[N_PENALTIES]."""
    out = np.empty(N_PENALTIES)
    penalty_values(times, float(t_end), grf, _FRONT, pos, ankle, q, ang, _WOB, _WOB_LIM, _ANG,
                   _ANG_WRAP, _ANG_LO, _ANG_HI, out)
    return out


def penalty_types() -> tuple:
    """penalty_values' argument types as penalty_array calls it (for compiling it ahead)."""
    a1, a2, a3 = (typeof(np.zeros((1,) * d)) for d in (1, 2, 3))
    T = typeof
    return (a1, types.float64, a3, T(_FRONT), a3, types.int64, a2, a2, T(_WOB), T(_WOB_LIM),
            T(_ANG), T(_ANG_WRAP), T(_ANG_LO), T(_ANG_HI), a1)


def as_dict(values) -> dict[str, float]:
    """{name: value} of a penalty_values array."""
    return dict(zip(PENALTY_NAMES, values.tolist()))


def penalties(result, t_end: float) -> dict[str, float]:
    """Penalty quantities over [0, t_end] (release, or the end of the run) of a result's series."""
    n = result.time.shape[0]
    grf = np.empty((n, L.N_CONTACT, 2))
    for k, (_, foot, pt) in enumerate(L.CONTACTS):
        grf[:, k] = result.grf[f"{foot}_{pt}"]
    pos = np.ascontiguousarray(result.points["front_ankle"], dtype=float).reshape(n, 1, 2)
    ang = np.zeros((n, len(JOINTS)))
    for j in ANGLE_BOUNDS_DEG:
        ang[:, JOINTS.index(j)] = result.joint_angles[j]
    q = np.ascontiguousarray(result.q, dtype=float)
    return as_dict(penalty_array(np.ascontiguousarray(result.time, dtype=float), t_end, grf, pos,
                                 0, q, ang))
