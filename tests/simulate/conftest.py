"""Shared fixture: the built-in bowler."""

import pytest

from fastbowl.bowler import load_bowler


@pytest.fixture(scope="session")
def felton():
    return load_bowler("felton2014")
