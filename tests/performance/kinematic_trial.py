"""A kinematic stand-in for a simulation result: the model's chain driven by known angles.

Built from the Autolev chain of conventions.md §3 (positions from the front toe) with smooth
prescribed q-values, so a test knows the true anatomical angles (conventions.md §5, computed
here from the q-values, not from positions), the true ball release and the true forces. It has
the attributes of ``fastbowl.simulate`` results that ``synth`` uses.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

DEG = np.pi / 180


def _u(theta):
    return np.column_stack([np.cos(theta), np.sin(theta)])


#: Known trunk-angle functions (bowler-format Fourier form, omega 1.5/rad): the fake's pelvis and
#: shoulder orientations and variable lengths ARE these functions of its trunk angle.
TRUE_FUNCTIONS = {
    "pelvis_orientation": (-0.05, [0.10, 0.02, 0.0], [0.30, 0.0, 0.01]),
    "shoulder_orientation": (0.40, [-0.30, 0.05, 0.0], [-0.80, 0.03, 0.0]),
    "pelvis_length": (0.15, [0.02, 0.0, 0.0], [0.03, 0.004, 0.0]),
    "shoulder_length": (0.33, [0.03, 0.0, 0.002], [0.02, 0.0, 0.0]),
    "trunk_head_length": (0.88, [0.02, 0.003, 0.0], [0.01, 0.0, 0.0]),
    "hip_shoulder_length": (0.62, [0.015, 0.0, 0.0], [0.02, 0.002, 0.0]),
}
TRUE_OMEGA = 1.5


def true_function(name: str, q3):
    a0, a, b = TRUE_FUNCTIONS[name]
    n = np.arange(1, 4)
    arg = np.multiply.outer(np.asarray(q3), n * TRUE_OMEGA)
    return a0 + np.cos(arg) @ np.asarray(a) + np.sin(arg) @ np.asarray(b)


def kinematic_result(dt: float = 1 / 1500, release: float = 0.085, after: float = 0.05,
                     g: float = -9.81, trunk_rate_deg: float = -300.0) -> SimpleNamespace:
    t = np.arange(0.0, release + after + 1e-12, dt)

    def path(q0, w0, acc=0.0, jerk=0.0):
        return q0 * DEG + w0 * DEG * t + 0.5 * acc * DEG * t ** 2 + jerk * DEG * t ** 3 / 6

    q = {
        "q3": path(93.6, trunk_rate_deg, -8000),
        "q21": path(0, 0, 4000, -80000), "q22": path(-33.5, 105, -2000),
        "q23": path(9.5, -193, 6000), "q24": path(51, 140, 2000),
        "q25": path(-242.4, -2.6, 3000), "q26": path(50.9, 521, -3000),
        "q27": path(-27.3, 0, 8000), "q28": path(-1.63, -28.9, 2000),
        "q29": path(-200, 239, 60000),
        "AXM": path(17, 0, 2000), "AML": path(-25, 50, -1000), "ALK": path(40, 100, -3000),
        "AGF": path(60, -200, 1000),
    }
    q["ARE"] = -np.pi / 2 + true_function("pelvis_orientation", q["q3"])
    q["ASE"] = np.pi / 2 + true_function("shoulder_orientation", q["q3"])
    L = {"la": 0.073, "lb1": 0.142, "lb2": 0.212, "thF": 0.628, "lc": 0.492, "ld": 0.443,
         "lf": 0.353, "lg": 0.508, "lh": 0.358, "li": 0.297, "lj": 0.196, "lk": 0.462,
         "ll": 0.471, "lm1": 0.139, "lm2": 0.211, "lx": 0.071, "ball": 0.152}
    lr = true_function("pelvis_length", q["q3"])
    ls = true_function("shoulder_length", q["q3"])
    lsr = true_function("hip_shoulder_length", q["q3"])
    le = true_function("trunk_head_length", q["q3"])

    th = {"e": q["q3"]}
    th["r"] = th["e"] - q["ARE"]
    th["s"] = th["e"] - q["ASE"]
    th["d"] = th["r"] - q["q24"]
    th["c"] = th["d"] - q["q23"]
    th["b"] = th["c"] - q["q22"]
    th["a"] = th["b"] - q["q21"]
    th["k"] = th["r"] - q["q25"]
    th["l"] = th["k"] - q["ALK"]
    th["m"] = th["l"] - q["AML"]
    th["x"] = th["m"] - q["AXM"]
    th["f"] = th["s"] - q["q26"]
    th["g"] = th["f"] - q["AGF"]
    th["h"] = th["s"] - q["q29"]
    th["i"] = th["h"] - q["q28"]
    th["j"] = th["i"] - q["q27"]

    p = {"front_toe": np.tile([0.826, 0.028], (t.size, 1))}
    p["front_mtp"] = p["front_toe"] + L["la"] * _u(th["a"])
    p["front_ankle"] = p["front_mtp"] + L["lb1"] * _u(th["b"])
    p["front_heel"] = p["front_mtp"] + L["lb2"] * _u(th["b"] + L["thF"])
    p["front_knee"] = p["front_ankle"] + L["lc"] * _u(th["c"])
    p["front_hip"] = p["front_knee"] + L["ld"] * _u(th["d"])
    p["hip_centre"] = p["front_hip"] + (lr / 2)[:, None] * _u(th["r"])
    p["back_hip"] = p["front_hip"] + lr[:, None] * _u(th["r"])
    p["shoulder_centre"] = p["hip_centre"] + lsr[:, None] * _u(th["e"])
    p["head_top"] = p["hip_centre"] + le[:, None] * _u(th["e"])
    p["front_shoulder"] = p["shoulder_centre"] + (ls / 2)[:, None] * _u(th["s"])
    p["bowling_shoulder"] = p["shoulder_centre"] - (ls / 2)[:, None] * _u(th["s"])
    p["front_elbow"] = p["front_shoulder"] + L["lf"] * _u(th["f"])
    p["front_hand"] = p["front_elbow"] + L["lg"] * _u(th["g"])
    p["bowling_elbow"] = p["bowling_shoulder"] + L["lh"] * _u(th["h"])
    p["bowling_wrist"] = p["bowling_elbow"] + L["li"] * _u(th["i"])
    p["bowling_hand_end"] = p["bowling_wrist"] + L["lj"] * _u(th["j"])
    p["back_knee"] = p["back_hip"] - L["lk"] * _u(th["k"])
    p["back_ankle"] = p["back_knee"] - L["ll"] * _u(th["l"])
    p["back_mtp"] = p["back_ankle"] - L["lm1"] * _u(th["m"])
    p["back_heel"] = p["back_mtp"] + L["lm2"] * _u(th["m"] + L["thF"])
    p["back_toe"] = p["back_mtp"] - L["lx"] * _u(th["x"])
    ball = p["bowling_wrist"] + L["ball"] * _u(th["j"])
    vel = {k: np.gradient(v, t, axis=0) for k, v in p.items()}
    vb = np.gradient(ball, t, axis=0)
    ir = int(round(release / dt))
    tt = t[ir:] - t[ir]
    ball[ir:] = ball[ir] + np.outer(tt, vb[ir]) + np.outer(0.5 * g * tt ** 2, [0.0, 1.0])
    p["ball"] = ball
    vel["ball"] = np.gradient(ball, t, axis=0)
    vel["ball"][ir:] = vb[ir] + np.outer(g * tt, [0.0, 1.0])

    fy = 2600.0 * np.sin(np.pi * np.clip(t / 0.16, 0, 1)) ** 2 + 900.0 * np.exp(-((t - 0.012) / 0.005) ** 2) * (t > 0)
    fx = -1400.0 * np.sin(np.pi * np.clip(t / 0.16, 0, 1)) ** 2
    front = np.column_stack([fx, fy])

    pi = np.pi
    truth = {
        "front_mtp": pi + q["q21"], "front_ankle": pi + q["q22"], "front_knee": pi - q["q23"],
        "front_hip": q["ARE"] + q["q24"] - pi, "back_hip": q["ARE"] + q["q25"] - pi,
        "front_shoulder": pi + q["ASE"] + q["q26"], "bowling_shoulder": pi + q["ASE"] + q["q29"],
        "bowling_wrist": pi - q["q27"], "bowling_elbow": pi - q["q28"],
        "back_mtp": pi + q["AXM"], "back_ankle": pi + q["AML"], "back_knee": pi - q["ALK"],
        "front_elbow": pi - q["AGF"], "trunk": q["q3"],
    }
    truth = {k: np.mod(v, 2 * pi) if k != "trunk" else v for k, v in truth.items()}
    lengths = {"pelvis_length": lr, "shoulder_length": ls, "hip_shoulder_length": lsr,
               "trunk_head_length": le}
    return SimpleNamespace(time=t, points=p, velocities=vel, grf={"front_total": front},
                           release_time=float(t[ir]), joint_angles=truth, q=q, lengths=lengths,
                           summary={})
