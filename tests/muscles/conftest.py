import sys
import tomllib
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
#: (the printed passive values of tests/data/felton2014_pre_match.toml)
THESIS_ELBOW = {k: v for k, v in tomllib.loads(
    (Path(__file__).resolve().parents[1] / "data" / "felton2014_pre_match.toml").read_text()
)["passive"].items() if k.startswith("bowling_elbow_")}


@pytest.fixture(scope="session")
def packed(thesis_table):
    """(gen, act, passive) of the thesis bowler."""
    return pack_torque_model(thesis_table, source="felton2014.toml")


@pytest.fixture(scope="session")
def rng():
    return np.random.default_rng(20140101)
