import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

from fastbowl.muscles.model import load_thesis_torque_table, pack_torque_model  # noqa: E402


@pytest.fixture(scope="session")
def thesis_table():
    return load_thesis_torque_table()


@pytest.fixture(scope="session")
def packed(thesis_table):
    """(gen, act, passive) of the thesis bowler."""
    return pack_torque_model(thesis_table, source="felton2014_torque.toml")


@pytest.fixture(scope="session")
def rng():
    return np.random.default_rng(20140101)
