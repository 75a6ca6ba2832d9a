"""Modified copies of a bowler for physical checks."""

import copy
import tomllib
from pathlib import Path

from fastbowl.bowler import Bowler, validate


def variant(bowler: Bowler, edit) -> Bowler:
    """A validated copy of ``bowler`` changed by ``edit(data)``."""
    data = copy.deepcopy(bowler.data)
    edit(data)
    validate(data, "test-variant")
    return Bowler(data=data, path="test-variant", name="variant")


def hold_drivers(data):
    for v in data["drivers"].values():
        v["angle"] = [v["angle"][0]] * len(v["angle"])


def no_damping(data):
    for w in data["wobbling"].values():
        w["damping"] = 0.0
    data["ball"]["damping"] = 0.0


def constant_trunk_functions(data):
    """Freeze the massless segments and lengths at their FFC values (then rotations are internal)."""
    import numpy as np

    q3 = data["initial"]["trunk_angle"]
    for f in data["trunk_functions"].values():
        n = np.arange(1, len(f["a"]) + 1)
        val = f["a0"] + np.sum(np.array(f["a"]) * np.cos(n * f["omega"] * q3)
                               + np.array(f["b"]) * np.sin(n * f["omega"] * q3))
        f["a0"] = float(val)
        f["a"] = [0.0] * len(f["a"])
        f["b"] = [0.0] * len(f["b"])


#: the built-in bowler's values before `fastbowl match` moved them inside section 8.2 (docs/match.md)
PRE_MATCH_FILE = Path(__file__).resolve().parents[1] / "data" / "felton2014_pre_match.toml"
PRE_MATCH = tomllib.loads(PRE_MATCH_FILE.read_text())


def pre_match(data):
    """Put back the values the match moved that set the FFC posture: the printed initial state
    and the first-guess trunk functions."""
    ini = data["initial"]
    pre = PRE_MATCH["initial"]
    ini["com_velocity"] = list(pre["com_velocity"])
    ini["trunk_angle"] = pre["trunk_angle"]
    ini["trunk_angular_velocity"] = pre["trunk_angular_velocity"]
    for j, v in pre["joints"].items():
        ini["joints"][j]["angle"], ini["joints"][j]["velocity"] = v["angle"], v["velocity"]
    for name, f in PRE_MATCH["trunk_functions"].items():
        tf = data["trunk_functions"][name]
        tf["a0"], tf["a"], tf["b"] = f["a0"], list(f["a"]), list(f["b"])
