"""Comparison with a published table: the thesis numbers the report prints
(fastbowl.report.thesis) against the project's extraction of the thesis,
shared/data/felton2014.toml, where that file is present."""

import tomllib
from pathlib import Path

import pytest

from fastbowl.report import thesis

SHARED_DATA = Path("/work/shared/data/felton2014.toml")


@pytest.fixture(scope="module")
def felton():
    if not SHARED_DATA.is_file():
        pytest.skip(f"{SHARED_DATA} is not present (it is outside the repository)")
    return tomllib.loads(SHARED_DATA.read_text())


def test_chapter_7(felton):
    t72 = felton["table_7_2"]
    for row, key in (("trial 1", "trial_1"), ("trial 2", "trial_2"), ("trial 3", "trial_3"),
                     ("combined", "combined")):
        assert list(thesis.TABLE_7_2["rows"][row]) == t72[key]
    t74 = felton["table_7_4"]
    assert list(thesis.TABLE_7_4["row"]) == [t74[k] for k in (
        "force_percent", "com_velocity_percent", "trunk_orientation_deg", "ball_velocity_percent",
        "overall_percent")]


def test_chapter_8(felton):
    t83 = felton["table_8_3"]
    names = ("s1_force_percent", "s2_com_percent", "s3_orientation_deg", "s4_ball_velocity_percent",
             "s5_time_percent", "s6_joint_angles_deg")
    assert list(thesis.TABLE_8_3["components"].values()) == [t83[k] for k in names]
    assert thesis.TABLE_8_3["score_percent"] == t83["overall_percent"] == 3.99
    t84 = felton["table_8_4"]
    for joint, v in thesis.TABLE_8_4["joint_rms_deg"].items():
        assert v == t84[f"{joint}_deg"]
    assert thesis.TABLE_8_4["rms_deg"] == t84["rms_deg"]


def test_chapter_9(felton):
    c9 = thesis.CHAPTER_9
    assert c9["technique"]["baseline_ball_speed_mps"] == felton["section_9_2"]["matched_ball_speed_m_s"]
    assert c9["technique"]["optimised_ball_speed_mps"] == felton["section_9_2_1"]["ball_speed_m_s"]
    assert c9["technique"]["improvement_percent"] == felton["section_9_2_1"]["gain_percent"]
    assert c9["configuration"]["optimised_ball_speed_mps"] == felton["section_9_2_2"]["ball_speed_m_s"]
    assert c9["configuration"]["improvement_percent"] == felton["section_9_2_2"]["gain_percent"]
    assert c9["strength"]["optimised_ball_speed_mps"] == felton["section_9_3"]["ball_speed_m_s"]
    assert c9["strength"]["improvement_percent"] == felton["section_9_3"]["gain_percent_vs_section_9_2_2"]
    r = felton["section_9_4"]
    assert c9["runup"]["optimum_com_vx_mps"] == r["optimal_run_up_speed_m_s"]
    assert c9["runup"]["improvement_percent"] == r["gain_percent_at_optimum"]
    assert c9["runup"]["baseline_com_vx_mps"] == r["recorded_run_up_speed_m_s"]
    assert list(c9["runup"]["speeds_mps"]) == r["run_up_speeds_m_s"]


def test_trial_1(felton):
    row = felton["table_5_4"]["rows"][0]
    assert thesis.TRIAL_1["com_velocity_release_mps"][0] == (row["br_horizontal_m_s"], row["br_vertical_m_s"])
    ic = felton["appendix_11"]["initial_conditions"]
    assert thesis.TRIAL_1["com_velocity_ffc_mps"][0] == (ic["com_vx_m_s"], ic["com_vy_m_s"])
    assert thesis.TRIAL_1["ball_release_speed_mps"][0] == felton["section_9_2"]["matched_ball_speed_m_s"]
