"""Helpers of the scoring tests (a module of its own: test modules of several folders importing
``conftest`` by name would get whichever folder's conftest was imported last)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

#: seconds of flight the synthetic file holds before contact (fastbowl.performance.synth)
PRE = 0.05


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
