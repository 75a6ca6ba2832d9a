"""Sagittal segment angles, Autolev q-values and the thesis's anatomical joint angles.

All angles are radians, counter-clockwise about the model z axis from +x (conventions.md §1).
Absolute segment angles θ (conventions.md §1, §3) are directions of joint-centre vectors:

    θa toe→MTP, θb MTP→ankle, θc ankle→knee, θd knee→hip, θr front hip→back hip,
    q3 = θe hip centre→shoulder centre, θs bowling shoulder→front shoulder,
    θf front shoulder→elbow, θg front elbow→hand, θh bowling shoulder→elbow,
    θi elbow→wrist, θj wrist→hand end, θk back knee→back hip, θl back ankle→knee,
    θm back MTP→ankle, θx back toe→MTP.

Anatomical angles (conventions.md §5): front MTP AABF = π + q21, front ankle ABCF = π + q22,
front knee ACDF = π − q23, front hip ADRF = q3 − θd − π, back hip AKRF = q3 − θk − π, front
shoulder AFSE = π + q3 − θf, bowling shoulder AHSE = π + q3 − θh, wrist AJIF = π − q27,
bowling elbow AIHF = π − q28; and for the angle-driven joints back MTP = π + AXM, back ankle =
π + AML, back knee = π − ALK, front elbow = π − AGF. Massless segments: ARE = q3 − θr (pelvis),
ASE = q3 − θs (shoulders).

Each time series is unwrapped in time; its 2π branch is chosen so that the value at the
reference frame (front foot contact) lies in [0, 2π) for anatomical angles and in (−π, π] for
q-values, ARE and ASE.
"""

from __future__ import annotations

import numpy as np

from fastbowl.model import layout as L

#: The thirteen joints, in the simulator's order (fastbowl.model.layout.JOINTS).
JOINTS = L.JOINTS

#: Joint → Autolev q-value symbol (conventions.md §2); angle-driven joints use the prescribed names.
Q_NAMES = {"front_mtp": "q21", "front_ankle": "q22", "front_knee": "q23", "front_hip": "q24",
           "back_hip": "q25", "front_shoulder": "q26", "bowling_wrist": "q27", "bowling_elbow": "q28",
           "bowling_shoulder": "q29", "back_mtp": "AXM", "back_ankle": "AML", "back_knee": "ALK",
           "front_elbow": "AGF"}

LENGTHS = ("pelvis_length", "shoulder_length", "trunk_head_length", "hip_shoulder_length")


def direction(p_from: np.ndarray, p_to: np.ndarray) -> np.ndarray:
    """(n,) angle (rad) of the vector p_from→p_to, both (n, 2); unwrapped in time."""
    d = p_to - p_from
    return np.unwrap(np.arctan2(d[:, 1], d[:, 0]))


def _branch(a: np.ndarray, ref: int, low: float) -> np.ndarray:
    """Unwrap ``a`` and shift it by 2πk so that a[ref] lies in [low, low + 2π)."""
    a = np.unwrap(a)
    k = np.floor((a[ref] - low) / (2 * np.pi))
    return a - 2 * np.pi * k


def segment_angles(p: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Absolute segment angles θ (rad) from model points p[name] (n, 2) m; see module docstring."""
    hc = 0.5 * (p["front_hip"] + p["back_hip"])
    sc = 0.5 * (p["front_shoulder"] + p["bowling_shoulder"])
    return {
        "a": direction(p["front_toe"], p["front_mtp"]),
        "b": direction(p["front_mtp"], p["front_ankle"]),
        "c": direction(p["front_ankle"], p["front_knee"]),
        "d": direction(p["front_knee"], p["front_hip"]),
        "r": direction(p["front_hip"], p["back_hip"]),
        "e": direction(hc, sc),
        "s": direction(p["bowling_shoulder"], p["front_shoulder"]),
        "f": direction(p["front_shoulder"], p["front_elbow"]),
        "g": direction(p["front_elbow"], p["front_hand"]),
        "h": direction(p["bowling_shoulder"], p["bowling_elbow"]),
        "i": direction(p["bowling_elbow"], p["bowling_wrist"]),
        "j": direction(p["bowling_wrist"], p["bowling_hand_end"]),
        "k": direction(p["back_knee"], p["back_hip"]),
        "l": direction(p["back_ankle"], p["back_knee"]),
        "m": direction(p["back_mtp"], p["back_ankle"]),
        "x": direction(p["back_toe"], p["back_mtp"]),
    }


def q_values(th: dict[str, np.ndarray], ref: int) -> dict[str, np.ndarray]:
    """Autolev relative angles (rad) per joint name (conventions.md §3), branch at ``ref``."""
    q = {
        "front_mtp": th["b"] - th["a"], "front_ankle": th["c"] - th["b"],
        "front_knee": th["d"] - th["c"], "front_hip": th["r"] - th["d"],
        "back_hip": th["r"] - th["k"], "back_knee": th["k"] - th["l"],
        "back_ankle": th["l"] - th["m"], "back_mtp": th["m"] - th["x"],
        "front_shoulder": th["s"] - th["f"], "front_elbow": th["f"] - th["g"],
        "bowling_shoulder": th["s"] - th["h"], "bowling_elbow": th["h"] - th["i"],
        "bowling_wrist": th["i"] - th["j"],
    }
    return {k: _branch(v, ref, -np.pi) for k, v in q.items()}


def anatomical(th: dict[str, np.ndarray], ref: int) -> dict[str, np.ndarray]:
    """The thirteen anatomical joint angles (rad, conventions.md §5), branch at ``ref``: the
    q-values and the massless segments' orientations through fastbowl.model.layout.ANATOMICAL."""
    q = q_values(th, ref)
    fun = {"ARE": th["e"] - th["r"], "ASE": th["e"] - th["s"]}
    a = {}
    for k in JOINTS:
        f = L.ANATOMICAL[k][2]
        a[k] = L.anatomical_angle(k, q[k], 0.0 if f is None else fun[f])
    return {k: _branch(a[k], ref, 0.0) for k in JOINTS}


def trunk_and_massless(p: dict[str, np.ndarray], th: dict[str, np.ndarray], ref: int) -> dict[str, np.ndarray]:
    """Trunk angle q3, pelvis ARE and shoulder ASE orientations (rad) and the variable lengths (m).

    Lengths are sagittal distances: pelvis = front hip–back hip (lr), shoulders = bowling–front
    shoulder (ls), trunk+head = hip centre–top of head (le), hip centre–shoulder centre (lsr).
    """
    hc = 0.5 * (p["front_hip"] + p["back_hip"])
    sc = 0.5 * (p["front_shoulder"] + p["bowling_shoulder"])
    q3 = _branch(th["e"], ref, 0.0)
    return {
        "trunk": q3,
        "pelvis_orientation": _branch(q3 - th["r"], ref, -np.pi),
        "shoulder_orientation": _branch(q3 - th["s"], ref, -np.pi),
        "pelvis_length": np.linalg.norm(p["back_hip"] - p["front_hip"], axis=1),
        "shoulder_length": np.linalg.norm(p["front_shoulder"] - p["bowling_shoulder"], axis=1),
        "trunk_head_length": np.linalg.norm(p["head_top"] - hc, axis=1),
        "hip_shoulder_length": np.linalg.norm(sc - hc, axis=1),
    }
