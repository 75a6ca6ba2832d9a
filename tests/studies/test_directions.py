"""The directions docs/beyond-the-thesis.md states, tested against the built-in bowler's own runs
under the chapter-9 release rule (the rule every study measures with): each stated direction
follows from the sign of the nominal value and of the measured change.

Trunk: the trunk angular velocity at FFC is negative (forward rotation is negative), so a
*faster forward rotation* is an offset of -1 rad/s; measured 37.15 m/s (-1 rad/s) against
32.92 m/s (+1 rad/s). Front knee: a larger anatomical knee angle is a straighter knee."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fastbowl.simulate.simulator import IC_NAMES, Simulator
from fastbowl.studies.release import with_landing_rule

DOC = Path(__file__).resolve().parents[2] / "docs" / "beyond-the-thesis.md"


def trunk_phrase(omega_ffc: float, speed_minus: float, speed_plus: float) -> str:
    """The doc's words for the trunk row, from the signs: which offset is a faster forward
    rotation (the one that makes |omega| larger) and whether it made the ball faster."""
    faster_rotation = speed_minus if omega_ffc < 0 else speed_plus
    slower_rotation = speed_plus if omega_ffc < 0 else speed_minus
    return ("faster forward trunk rotation at FFC, faster ball" if faster_rotation > slower_rotation
            else "faster forward trunk rotation at FFC, slower ball")


@pytest.fixture(scope="module")
def sim():
    b, _ = with_landing_rule("felton2014")
    return Simulator(b, "torque")


def _offset(name, value):
    off = np.zeros(len(IC_NAMES))
    off[IC_NAMES.index(name)] = value
    return off


def test_trunk_direction_sentence_matches_the_runs(sim):
    r = sim.run(observe="full")
    omega = float(np.gradient(np.unwrap(np.asarray(r.joint_angles["trunk"])), r.time)[0])
    fast = sim.run(initial=_offset("trunk_angular_velocity", -1.0)).summary["ball_release_speed_mps"]
    slow = sim.run(initial=_offset("trunk_angular_velocity", +1.0)).summary["ball_release_speed_mps"]
    assert omega < 0   # forward rotation is negative (measured -4.26 rad/s)
    phrase = trunk_phrase(omega, fast, slow)
    text = DOC.read_text()
    assert phrase in text
    wrong = phrase.replace("faster ball", "slower ball") if phrase.endswith("faster ball") else \
        phrase.replace("slower ball", "faster ball")
    assert wrong not in text
    assert r.summary["released"]


def test_knee_direction_sentence_matches_the_runs(sim):
    up = sim.run(initial=_offset("front_knee_angle", np.radians(1.0))).summary["ball_release_speed_mps"]
    down = sim.run(initial=_offset("front_knee_angle", -np.radians(1.0))).summary["ball_release_speed_mps"]
    # the anatomical knee angle grows as the knee straightens (180 deg straight)
    phrase = "a straighter knee, faster" if up > down else "a straighter knee, slower"
    assert phrase in DOC.read_text()


def test_com_direction_sentence_matches_the_runs(sim):
    """Section 5: a flatter approach (COM moving less steeply down at FFC) keeps the front knee
    straighter but costs ball speed."""
    import math

    vx, vy = (float(v) for v in sim.bowler["initial"]["com_velocity"][:2])
    speed, angle = math.hypot(vx, vy), math.atan2(vy, vx)
    assert angle < 0   # moving down at FFC

    def at(deg):
        a = math.radians(deg)
        off = _offset("com_vx", speed * math.cos(a) - vx) + _offset("com_vy", speed * math.sin(a) - vy)
        r = sim.run(initial=off, observe="full")
        t = np.asarray(r.time)
        knee = np.degrees(np.asarray(r.joint_angles["front_knee"])[t <= r.release_time + 1e-12])
        return r.summary["ball_release_speed_mps"], knee.min()

    flat, nominal = at(math.degrees(angle) + 10.0), at(math.degrees(angle))
    text = " ".join(DOC.read_text().split())
    claim = "A flatter approach (the COM moving less steeply down at FFC) keeps the front knee straighter"
    assert claim in text
    assert flat[1] > nominal[1]          # the knee minimum is larger: straighter
    assert "but costs ball speed" in text
    assert flat[0] < nominal[0]
