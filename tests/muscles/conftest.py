import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

from fastbowl.bowler import load_bowler  # noqa: E402
from fastbowl.muscles.model import pack_torque_model  # noqa: E402


@pytest.fixture(scope="session")
def thesis_table():
    """The built-in bowler's own [torque] table (the thesis values, what the simulator reads)."""
    return load_bowler("felton2014")["torque"]


@pytest.fixture(scope="session")
def packed(thesis_table):
    """(gen, act, passive) of the thesis bowler."""
    return pack_torque_model(thesis_table, source="felton2014.toml")


@pytest.fixture(scope="session")
def rng():
    return np.random.default_rng(20140101)
