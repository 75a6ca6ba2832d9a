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
