"""Each score component against a case computed by hand, and the combinations against the
thesis's own tables (comparison with a published table: Tables 7.2, 8.3, 8.4)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fastbowl.bowler import TORQUE_JOINTS
from fastbowl.scoring import components as C

D = math.pi / 180


def test_rms_is_the_root_mean_square_over_the_samples():
    assert C.rms([3.0, 4.0]) == pytest.approx(math.sqrt((9 + 16) / 2))
    with pytest.raises(ValueError):
        C.rms([])


def test_s1_averages_horizontal_and_vertical_rms_in_percent_of_the_peak_vertical_force():
    sim = [[100.0, 1000.0], [200.0, 1100.0]]
    rec = [[0.0, 1000.0], [0.0, 1000.0]]
    # horizontal: 5 %, 10 % -> sqrt((25 + 100)/2); vertical: 0 %, 5 % -> sqrt(25/2); peak 2000 N
    assert C.s1_force(sim, rec, 2000.0) == pytest.approx((math.sqrt(62.5) + math.sqrt(12.5)) / 2)


def test_s2_and_s4_sum_the_absolute_component_differences_over_the_recorded_speed():
    # recorded (3, 4) m/s: speed 5; differences 0.2 and 0.1 -> 100 * 0.3 / 5
    assert C.s2_com([3.2, 3.9], [3.0, 4.0]) == pytest.approx(6.0)
    assert C.s4_ball([29.0, -6.0], [30.0, -5.0]) == pytest.approx(100 * 2.0 / math.hypot(30, 5))
    assert C.s4_ball_speed(35.0, 35.3) == pytest.approx(100 * 0.3 / 35.3)


def test_s3_is_the_trunk_rms_in_degrees_whatever_the_2pi_branch():
    rec = np.array([90.0, 90.0, 90.0]) * D
    sim = np.array([90.0, 91.0, 93.0]) * D
    assert C.s3_trunk(sim, rec) == pytest.approx(math.sqrt((0 + 1 + 9) / 3))
    assert C.s3_trunk(sim + 2 * math.pi, rec) == pytest.approx(math.sqrt(10 / 3))


def test_s5_is_the_duration_difference_in_percent():
    assert C.s5_time(0.11, 0.10) == pytest.approx(10.0)
    assert C.s5_time(0.09, 0.10) == pytest.approx(10.0)


def test_s6_is_the_rms_over_the_nine_joints_of_each_joints_rms():
    rec = {j: np.zeros(4) for j in TORQUE_JOINTS}
    # joint k (1..9) off by k degrees throughout: RMS_k = k, S6 = sqrt((1 + 4 + ... + 81) / 9)
    sim = {j: np.full(4, (k + 1) * D) for k, j in enumerate(TORQUE_JOINTS)}
    s6, per = C.s6_joints(sim, rec)
    assert s6 == pytest.approx(math.sqrt(285 / 9))
    assert list(per) == list(TORQUE_JOINTS)
    assert per[TORQUE_JOINTS[2]] == pytest.approx(3.0)


def test_eq_7_2_reproduces_table_7_2():
    # Table 7.2 (S1..S4, printed overall): 7.0, 6.6, 6.0; combined 6.5 = mean of the trials (eq 7.1)
    rows = {(12.7, 5.3, 1.0, 1.8): 7.0, (12.3, 3.6, 1.0, 3.3): 6.6, (11.2, 3.8, 0.7, 1.7): 6.0}
    per = [C.determination_score(*s) for s in rows]
    for p, printed in zip(per, rows.values()):
        assert round(p, 1) == printed
    assert round(C.trials_score(per), 1) == 6.5


def test_eq_8_3_reproduces_table_8_3_and_s6_table_8_4():
    assert round(C.matching_score(9.59, 0.06, 0.67, 0.03, 0.19, 1.81), 2) == 3.99
    table_8_4 = [0.02, 1.54, 2.31, 2.06, 1.79, 1.01, 1.14, 2.67, 2.20]
    assert round(C.combine(table_8_4), 2) == 1.81


def test_defined_score_uses_only_the_components_given():
    comp = dict.fromkeys(C.COMPONENTS)
    comp["S2_com_percent"], comp["S4_ball_percent"] = 3.0, 4.0
    p, used = C.defined_score(comp)
    assert p == pytest.approx(math.sqrt((9 + 16) / 2))
    assert used == ["S2_com_percent", "S4_ball_percent"]
    with pytest.raises(ValueError):
        C.defined_score(dict.fromkeys(C.COMPONENTS))


def test_the_kinematic_scores_follow_each_chapters_definition():
    # Table 7.2: mean of 4.2, 0.9, 2.3 -> 2.5; Table 8.3: RMS of 0.06, 0.67, 0.03, 0.19, 1.81 -> 0.87
    assert round(C.kinematic_score_determination(4.2, 0.9, 2.3), 1) == 2.5
    assert round(C.kinematic_score_matching(0.06, 0.67, 0.03, 0.19, 1.81), 2) == 0.87
