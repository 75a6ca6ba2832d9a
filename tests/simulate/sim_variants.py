"""Modified copies of a bowler for physical checks."""

import copy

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


#: the built-in bowler's values before `fastbowl match` moved them inside section 8.2 (docs/match.md):
#: the Appendix 9/11 initial state and the first-guess stand-in lines (tools/standin_trunk_functions.py)
PRE_MATCH_INITIAL = {"com_velocity": [5.28, -1.41], "trunk_angle": 1.633628,
                     "trunk_angular_velocity": -3.979351,
                     "joints": {"front_ankle": (-0.584685, 1.832596),
                                "front_knee": (0.165806, -3.368485),
                                "front_hip": (0.890118, 2.443461)}}
PRE_MATCH_BEFORE_TRUNK = {
    "pelvis_orientation": (-0.7549372283381922, [-1.6212483882769122, 0.3431515917427328, 1.0086376178719547e-13],
        [0.9360281933933972, 0.19811866386615795, -0.048450735459117975]),
    "shoulder_orientation": (0.7985704596382831, [1.731551552049068, -0.3664982340565249, -7.355227538141662e-14],
        [-0.9997117546901299, -0.21159785409052512, 0.051747126960190126]),
    "pelvis_length": (0.15773584905648333, [-0.09539480379002865, 0.02019115577932831, -1.4536982728685643e-14],
        [0.05507621564767735, 0.0116573692243543, -0.002850857669952456]),
    "shoulder_length": (0.33773584905638926, [-0.09539480378996434, 0.020191155779363992, -2.499736528882579e-14],
        [0.055076215647805106, 0.011657369224306352, -0.002850857669954385]),
    "trunk_head_length": (0.8778301886781497, [-0.07035366779444054, 0.014890977387633227, -1.2986833830552769e-13],
        [0.040618709041529935, 0.008597309802429318, -0.002102507531607045]),
}


def pre_match(data):
    """Put back the values the match moved that set the FFC posture: the printed initial state
    and the first-guess trunk functions."""
    ini = data["initial"]
    ini["com_velocity"] = list(PRE_MATCH_INITIAL["com_velocity"])
    ini["trunk_angle"] = PRE_MATCH_INITIAL["trunk_angle"]
    ini["trunk_angular_velocity"] = PRE_MATCH_INITIAL["trunk_angular_velocity"]
    for j, (a, w) in PRE_MATCH_INITIAL["joints"].items():
        ini["joints"][j]["angle"], ini["joints"][j]["velocity"] = a, w
    for name, (a0, a, b) in PRE_MATCH_BEFORE_TRUNK.items():
        tf = data["trunk_functions"][name]
        tf["a0"], tf["a"], tf["b"] = a0, list(a), list(b)
