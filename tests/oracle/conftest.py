"""Fixtures for the Kane-oracle tests (tests/oracle): the oracle model on the built-in bowler."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

# the oracle's helper modules live next to the tests (tests/ is not a package)
sys.path.insert(0, str(Path(__file__).resolve().parent))

import oracle_bowler  # noqa: E402


@pytest.fixture(scope="session")
def oracle():
    """The Kane oracle with the built-in felton2014 bowler's numbers (derives on first use)."""
    return oracle_bowler.OracleModel(oracle_bowler.builtin_bowler_path())
