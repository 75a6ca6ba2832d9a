"""score() on real simulations of the built-in bowler (torque mode): the penalty quantities are
the simulator's own, and a run that does not release is scored, not refused."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fastbowl.scoring import Targets, matching_table, score


@pytest.fixture(scope="module")
def released():
    from fastbowl.simulate.api import simulate

    return simulate("felton2014", "torque")


TARGETS = Targets(source="test", ball_speed=35.3, landing_distance=13.0,
                  com_velocity=np.array([2.99, 0.50]), contact_time=0.12)


def test_a_released_run_is_scored_with_the_simulators_penalty_quantities(released):
    d = score(released, TARGETS, "matching")
    assert d["released"] and d["release_time_s"] == released.release_time
    assert set(d["penalties"]) == {r.quantity for r in matching_table()}
    for k, v in released.summary["penalties"].items():   # computed once, in simulate.penalties
        assert d["penalty_quantities"][k] == v
    assert d["ball_release_velocity_mps"] == released.summary["ball_release_velocity_mps"]
    assert d["com_velocity_release_mps"] == released.summary["com_velocity_release_mps"]
    # the peak bowling-shoulder angular velocity is that of its angle series up to release
    t = released.time
    a = np.unwrap(released.joint_angles["bowling_shoulder"][t <= released.release_time])
    w = np.abs(np.diff(a) / np.diff(t[t <= released.release_time])).max()
    assert d["penalty_quantities"]["bowling_shoulder_peak_angular_velocity_deg_s"] == pytest.approx(
        math.degrees(w), rel=0.05)
    assert d["components_used"] == ["S2_com_percent", "S4_ball_percent", "S5_time_percent"]
    assert d["score_percent"] == pytest.approx(d["fit_percent"] + d["penalty_percent"])


def test_a_run_that_does_not_release_is_scored_with_the_not_released_penalty():
    from fastbowl.simulate.api import simulate

    r = simulate("felton2014", "torque", t_max=0.05)
    assert r.release_time is None
    d = score(r, TARGETS, "matching")
    assert not d["released"] and d["release_time_s"] == pytest.approx(0.05)
    assert d["penalties"]["not_released"] == 100.0 and d["penalties_incurred"]
    assert math.isfinite(d["score_percent"]) and d["score_percent"] >= 100.0
    # its end state stands in for the release state
    assert d["com_velocity_release_mps"] == pytest.approx(r.velocities["com"][-1].tolist())
