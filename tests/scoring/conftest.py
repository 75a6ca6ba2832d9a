"""Fixtures for the scoring tests: a real performance folder made by the performance pipeline
from the kinematic stand-in (tests/performance/kinematic_trial.py), and small fake results."""

from __future__ import annotations

import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

PERF = Path(__file__).parent.parent / "performance"
sys.path.insert(0, str(PERF))

from kinematic_trial import kinematic_result  # noqa: E402

#: seconds of flight the synthetic file holds before contact (fastbowl.performance.synth)
PRE = 0.05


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


def fake_result(time, fy, release_time, *, trunk=None, joints=None, com=(3.0, 0.5),
                ball=(30.0, -5.0), ball_y=2.0, summary=None):
    """A stand-in with the attributes score() reads (no penalty quantities: score it with
    penalty_table=()). ``fy``: (n,) front vertical force, horizontal 0; angles rad."""
    from fastbowl.bowler import TORQUE_JOINTS

    t = np.asarray(time, dtype=float)
    n = t.size
    zero = np.zeros(n)
    angles = {j: (joints or {}).get(j, np.full(n, np.pi)) for j in TORQUE_JOINTS}
    angles["trunk"] = np.full(n, np.pi / 2) if trunk is None else np.asarray(trunk, float)
    ball_pos = np.column_stack([zero + 1.0, zero + ball_y])
    return SimpleNamespace(
        time=t, grf={"front_total": np.column_stack([zero, np.asarray(fy, float)])},
        joint_angles=angles, points={"ball": ball_pos},
        velocities={"com": np.tile(com, (n, 1)), "ball": np.tile(ball, (n, 1))},
        release_time=release_time, summary=summary or {})
