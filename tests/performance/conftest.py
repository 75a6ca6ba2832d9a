"""Fixtures for the performance-data tests: the real C3D samples and one synthetic trial."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

HERE = Path(__file__).parent
DATA = HERE.parent / "data" / "c3d"
sys.path.insert(0, str(HERE))  # kinematic_trial

from kinematic_trial import kinematic_result  # noqa: E402


@pytest.fixture(scope="session")
def c3d_dir() -> Path:
    return DATA


@pytest.fixture(scope="session")
def bowler():
    from fastbowl.bowler import load_bowler

    return load_bowler("felton2014")


@pytest.fixture(scope="session")
def kin():
    """The kinematic stand-in result (known angles, forces and release)."""
    return kinematic_result()


@pytest.fixture(scope="session")
def synth_trial(tmp_path_factory, kin) -> Path:
    """A synthetic C3D from the kinematic stand-in: 0.5 mm marker noise, 5 N force noise, seed 7."""
    from fastbowl.performance.synth import write_synthetic_c3d

    path = tmp_path_factory.mktemp("synth") / "trial.c3d"
    write_synthetic_c3d(str(path), kin, noise_mm=0.5, force_noise_n=5.0, seed=7)
    return path


@pytest.fixture(scope="session")
def processed(synth_trial, bowler):
    """The synthetic trial through the whole pipeline (in memory)."""
    from fastbowl.performance.pipeline import process_trial

    return process_trial(str(synth_trial), bowler.data)

