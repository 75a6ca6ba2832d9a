import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

from fastbowl.bowler import load_bowler  # noqa: E402
from fastbowl.muscles.model import pack_torque_model  # noqa: E402


@pytest.fixture(scope="session")
def thesis_table():
    """The built-in bowler's own [torque] table (what the simulator reads), with the bowling
    elbow's passive parameters at the thesis's printed values (eq 6.17, Appendix 11), which the
    reference implementation (_muscle_reference.elbow) codes: the built-in bowler's were varied
    by its match (docs/match.md)."""
    import copy

    t = copy.deepcopy(load_bowler("felton2014")["torque"])
    t["passive"].update(THESIS_ELBOW)
    return t


#: eq 6.17 as printed (Appendix 11): spring, damping, limit magnitude, rate and location, rest
THESIS_ELBOW = {"bowling_elbow_k_es": 193.0, "bowling_elbow_k_ed": 0.39, "bowling_elbow_p1": 20.0,
                "bowling_elbow_p2": 30.0, "bowling_elbow_p3": 0.24,
                "bowling_elbow_natural_angle": 0.03}


@pytest.fixture(scope="session")
def packed(thesis_table):
    """(gen, act, passive) of the thesis bowler."""
    return pack_torque_model(thesis_table, source="felton2014.toml")


@pytest.fixture(scope="session")
def rng():
    return np.random.default_rng(20140101)
