"""Drive the angle-driven model with a recorded delivery (a `fastbowl process` folder).

The thesis's angle-driven model (section 4.5, chapter 7) was driven by the joint-angle time
histories of the performance and started from its initial conditions. This builds that bowler:
every joint's driver from the folder's smoothed anatomical angles (rows from FFC on), its
recorded trunk angle as the reference along which the hips and shoulders are driven, the
initial conditions from its ``initial`` table, and the release angle from the recorded bowling
shoulder angle at the start of the release window (section 7.2.2.2), so release happens there. The trunk
functions stay the bowler's (fit your own with `fastbowl fourier`).
"""

from __future__ import annotations

import copy

import numpy as np

from fastbowl.bowler import JOINTS, Bowler, validate
from fastbowl.errors import InputError


def bowler_with_performance(bowler: Bowler, folder: str) -> Bowler:
    from fastbowl.performance.folder import read_folder

    perf = read_folder(folder)
    info = perf["performance"]
    ang = perf["angles"]
    t = np.asarray(ang["time"], float)
    keep = t >= -1e-9
    if keep.sum() < 6:
        raise InputError(folder, "angles.csv", "fewer than 6 samples after front foot contact")
    data = copy.deepcopy(bowler.data)
    drivers = data.setdefault("drivers", {})
    for j in JOINTS:
        if j not in ang:
            raise InputError(folder, f"angles.csv:{j}", "missing column")
        drivers[j] = {
            "time": [float(x) for x in t[keep]],
            "angle": [float(x) for x in np.asarray(ang[j], float)[keep]],
            "used_in": drivers.get(j, {}).get("used_in", "angle"),
            "source": f"performance folder {folder} (angles.csv, smoothed)",
        }
    # the recorded trunk angle: the hips' and shoulders' drivers follow their joint coordinates
    # along it (as the thesis's model coordinates), not the simulated trunk
    if "trunk" not in ang:
        raise InputError(folder, "angles.csv:trunk", "missing column")
    data["reference_trunk"] = {
        "time": [float(x) for x in t[keep]],
        "angle": [float(x) for x in np.asarray(ang["trunk"], float)[keep]],
        "source": f"performance folder {folder} (angles.csv trunk, smoothed)",
    }
    ini = info.get("initial")
    if not isinstance(ini, dict):
        raise InputError(folder, "performance.json:initial", "missing table")
    new_ini = {
        "front_toe": [float(v) for v in ini["front_toe"]],
        "com_velocity": [float(v) for v in ini["com_velocity"]],
        "trunk_angle": float(ini["trunk_angle"]),
        "trunk_angular_velocity": float(ini["trunk_angular_velocity"]),
        "source": f"performance folder {folder} (performance.json initial)",
        "joints": {j: {"angle": float(v["angle"]), "velocity": float(v["velocity"]),
                       "source": f"performance folder {folder}"}
                   for j, v in ini.get("joints", {}).items() if j in JOINTS[:9]},
    }
    data["initial"] = new_ini
    # release at the start of the section 7.2.2.2 window (the last instant the ball-wrist distance
    # was constant): the 2 cm rule of section 5.5.1 lags the ball leaving the hand by design
    t_rel = info.get("instants", {}).get("release_window_start_time_s", info.get("release_time_s"))
    if t_rel is None:
        raise InputError(folder, "performance.json:release_time_s", "missing")
    bs = np.interp(float(t_rel), t, np.asarray(ang["bowling_shoulder"], float))
    data["release"] = {"shoulder_angle": float(bs) - 1e-9,
                       "max_time": float(min(t[keep][-1], float(t_rel) + 0.05)),
                       "source": f"performance folder {folder}: the recorded bowling-shoulder angle at release"}
    validate(data, f"{bowler.path} + {folder}")
    return Bowler(data=data, path=f"{bowler.path} + {folder}", name=bowler.name)
