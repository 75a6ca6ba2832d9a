"""Fixtures for the scoring tests: a real performance folder made by the performance pipeline
from the kinematic stand-in (tests/performance/kinematic_trial.py). Fake results:
scoring_fakes.py."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

PERF = Path(__file__).parent.parent / "performance"
sys.path.insert(0, str(PERF))

from kinematic_trial import kinematic_result  # noqa: E402


@pytest.fixture(scope="session")
def kin():
    return kinematic_result()


@pytest.fixture(scope="session")
def perf_folder(tmp_path_factory, kin) -> Path:
    """``fastbowl process`` output of a synthetic C3D of the kinematic stand-in (0.5 mm marker
    noise, 5 N force noise, seed 7), written by the pipeline's own writer."""
    from fastbowl.bowler import load_bowler
    from fastbowl.performance.folder import write_folder
    from fastbowl.performance.pipeline import process_trial
    from fastbowl.performance.synth import write_synthetic_c3d

    d = tmp_path_factory.mktemp("scoring")
    write_synthetic_c3d(str(d / "trial.c3d"), kin, noise_mm=0.5, force_noise_n=5.0, seed=7)
    r = process_trial(str(d / "trial.c3d"), load_bowler("felton2014").data)
    return write_folder(str(d / "perf"), r, "felton2014")
