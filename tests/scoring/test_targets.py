"""Targets from a TOML file of published figures: what each key feeds, and the errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from scoring_fakes import fake_result
from fastbowl.errors import InputError
from fastbowl.scoring import landing_distance, read_targets, score

FULL = """
name = "trial 1"
source = "Felton (2014)"
ball_release_speed_mps = { value = 35.3, source = "Table 8.5" }
landing_distance_m = 13.0
com_velocity_release_mps = [2.99, 0.50]
contact_time_s = 0.12
trunk_angle_release_deg = 45.0
"""


def _file(tmp_path, text):
    p = tmp_path / "targets.toml"
    p.write_text(text)
    return p


def test_a_full_targets_file(tmp_path):
    t = read_targets(_file(tmp_path, FULL))
    assert t.ball_speed == 35.3 and t.landing_distance == 13.0 and t.ball_velocity is None
    assert t.com_velocity.tolist() == [2.99, 0.5] and t.contact_time == 0.12
    assert t.trunk_angle_deg == 45.0 and t.name == "trial 1"
    assert t.sources == {"ball_release_speed_mps": "Table 8.5"}
    assert t.components == ("S2_com_percent", "S3_trunk_deg", "S4_ball_percent", "S5_time_percent")


def test_score_against_targets_uses_only_the_components_they_define(tmp_path):
    t = read_targets(_file(tmp_path, FULL))
    ts = np.arange(0.0, 0.1205, 0.001)
    trunk = np.radians(40.0) + 0 * ts
    r = fake_result(ts, np.full(ts.size, 1000.0), 0.11, trunk=trunk, com=(3.09, 0.45),
                    ball=(34.0, -4.0), ball_y=2.3)
    d = score(r, t, "matching", penalty_table=(), gravity=-9.81)
    assert d["components_used"] == list(t.components)
    assert d["S1_force_percent"] is None and d["S6_joint_angles_deg"] is None
    assert d["S2_com_percent"] == pytest.approx(100 * (0.10 + 0.05) / math.hypot(2.99, 0.5))
    assert d["S3_trunk_deg"] == pytest.approx(5.0)
    assert d["S5_time_percent"] == pytest.approx(100 * 0.01 / 0.12)
    # the target velocity: 35.3 m/s landing 13 m ahead from the simulated release height 2.3 m
    tv = d["target_ball_velocity_mps"]
    assert math.hypot(*tv) == pytest.approx(35.3)
    assert landing_distance([0.0, 2.3], tv) == pytest.approx(13.0)
    assert d["S4_ball_percent"] == pytest.approx(100 * (abs(34.0 - tv[0]) + abs(-4.0 - tv[1])) / 35.3)
    s = [d[k] for k in d["components_used"]]
    assert d["score_percent"] == pytest.approx(math.sqrt(sum(x * x for x in s) / 4))
    assert d["landing_distance_m"] == pytest.approx(landing_distance([1.0, 2.3], [34.0, -4.0]))


def test_a_speed_alone_scores_the_speed(tmp_path):
    t = read_targets(_file(tmp_path, "ball_release_speed_mps = 35.3\n"))
    ts = np.arange(0.0, 0.1005, 0.001)
    d = score(fake_result(ts, np.zeros(ts.size), 0.1, ball=(30.0, -16.0)), t, penalty_table=())
    assert d["S4_ball_percent"] == pytest.approx(100 * abs(34.0 - 35.3) / 35.3)
    assert d["components_used"] == ["S4_ball_percent"]


def test_a_velocity_with_a_consistent_speed_is_accepted(tmp_path):
    t = read_targets(_file(tmp_path, "ball_release_velocity_mps = [30.0, -16.0]\nball_release_speed_mps = 34.0\n"))
    assert t.ball_velocity.tolist() == [30.0, -16.0] and t.ball_speed is None


@pytest.mark.parametrize("text, key, reason", [
    ("ball_speed = 35.0\n", "ball_speed", "unknown key"),
    ("ball_release_speed_kph = 127.0\n", "ball_release_speed_kph", "unit 'kph'"),
    ("trunk_angle_release_rad = 0.8\n", "trunk_angle_release_rad", "unit 'rad'"),
    ("contact_time_ms = 120\n", "contact_time_ms", "unit 'ms'"),
    ("com_velocity_release_mps = [2.99]\n", "com_velocity_release_mps", "two numbers"),
    ("com_velocity_release_mps = [0, 0]\n", "com_velocity_release_mps", "zero velocity"),
    ("ball_release_speed_mps = -35.3\n", "ball_release_speed_mps", "positive"),
    ("contact_time_s = \"0.12\"\n", "contact_time_s", "a number"),
    ("ball_release_speed_mps = { value = 35.3, unit = \"m/s\" }\n", "ball_release_speed_mps", "value"),
    ("landing_distance_m = 13.0\n", "landing_distance_m", "needs ball_release_speed_mps"),
    ("landing_distance_m = 13.0\nball_release_velocity_mps = [35.0, -4.0]\n", "landing_distance_m", "not with"),
    ("ball_release_velocity_mps = [35.0, -4.0]\nball_release_speed_mps = 30.0\n", "ball_release_speed_mps", "disagrees"),
    ("name = 3\n", "name", "string"),
])
def test_bad_targets_name_the_file_and_key(tmp_path, text, key, reason):
    p = _file(tmp_path, text)
    with pytest.raises(InputError) as e:
        read_targets(p)
    assert e.value.source == str(p) and e.value.field == key
    assert reason in e.value.reason


@pytest.mark.parametrize("text, reason", [("name = 'x'\n", "no targets"), ("speed = [\n", "not valid TOML")])
def test_an_empty_or_broken_file_is_refused(tmp_path, text, reason):
    with pytest.raises(InputError, match=reason):
        read_targets(_file(tmp_path, text))


def test_a_missing_file_is_refused(tmp_path):
    with pytest.raises(InputError, match="file not found"):
        read_targets(tmp_path / "nothing.toml")
