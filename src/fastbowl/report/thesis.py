"""The thesis's published results that a report sets beside fastbowl's, each with its table.

Transcribed from the project's extraction of Felton (2014) (``shared/data/felton2014.toml``:
[table_7_2], [table_7_4], [table_8_3], [table_8_4], [section_9_2], [section_9_2_1],
[section_9_2_2], [section_9_3], [section_9_4]); ``tests/report/test_thesis_numbers.py`` checks
them against that file where it is present. Units are in the key names.
"""

from __future__ import annotations

#: Chapter 7 score components, in the order of Tables 7.2 and 7.4 (keys of determine.json).
DETERMINE_COMPONENTS = ("S1_force_percent", "S2_com_percent", "S3_trunk_deg", "S4_ball_percent",
                        "score_percent")

#: Table 7.2: the combined angle-driven matching of three trials (rows in DETERMINE_COMPONENTS order).
TABLE_7_2 = {
    "source": "Table 7.2",
    "rows": {
        "trial 1": (12.7, 5.3, 1.0, 1.8, 7.0),
        "trial 2": (12.3, 3.6, 1.0, 3.3, 6.6),
        "trial 3": (11.2, 3.8, 0.7, 1.7, 6.0),
        "combined": (11.9, 4.2, 0.9, 2.3, 6.5),
    },
}

#: Table 7.4: the angle-driven model on the independent evaluation trial.
TABLE_7_4 = {"source": "Table 7.4", "row": (11.6, 6.5, 0.9, 0.9, 6.7)}

#: Table 8.3: the matched torque-driven simulation (keys of match.json's ``components``).
TABLE_8_3 = {
    "source": "Table 8.3",
    "components": {
        "S1_force_percent": 9.59,
        "S2_com_percent": 0.06,
        "S3_trunk_deg": 0.67,
        "S4_ball_percent": 0.03,
        "S5_time_percent": 0.19,
        "S6_joint_angles_deg": 1.81,
    },
    "score_percent": 3.99,
    "penalties_incurred": False,
}

#: Table 8.4: RMS joint-angle differences of the match (deg), the nine torque-driven joints.
TABLE_8_4 = {
    "source": "Table 8.4",
    "joint_rms_deg": {
        "front_mtp": 0.02, "front_ankle": 1.54, "front_knee": 2.31, "front_hip": 2.06,
        "back_hip": 1.79, "front_shoulder": 1.01, "bowling_shoulder": 1.14, "bowling_elbow": 2.67,
        "bowling_wrist": 2.20,
    },
    "rms_deg": 1.81,
}

#: Chapter 9: baseline and optimum ball release speeds (m/s) and the gain (%) of each study.
#: The gains are the thesis's printed ones (they follow its mph values, section 9.2 notes).
CHAPTER_9 = {
    "technique": {"source": "Section 9.2.1", "baseline_ball_speed_mps": 35.3,
                  "optimised_ball_speed_mps": 38.8, "improvement_percent": 9.8},
    "configuration": {"source": "Section 9.2.2, Table 9.1", "baseline_ball_speed_mps": 35.3,
                      "optimised_ball_speed_mps": 42.9, "improvement_percent": 21.5},
    "strength": {"source": "Section 9.3", "baseline_ball_speed_mps": 42.9,
                 "optimised_ball_speed_mps": 43.5, "improvement_percent": 1.3},
    "runup": {"source": "Section 9.4, Figure 9.14", "baseline_com_vx_mps": 5.28,
              "optimum_com_vx_mps": 6.0, "improvement_percent": 0.4,
              "speeds_mps": (4.5, 5.0, 5.5, 6.0, 6.5, 7.0)},
}

#: Thesis chapter and figures each output kind corresponds to.
CHAPTERS = {
    "simulate": "chapters 4 and 8 (Figures 8.5, 8.7-8.9, 8.11)",
    "determine": "chapter 7 (Tables 7.2, 7.4; Figures 7.3-7.5)",
    "match": "chapter 8 (Tables 8.3, 8.4; Figures 8.5-8.11)",
    "study": "chapter 9 (Figures 9.1-9.5, 9.14, 9.15; Table 9.1)",
    "question": "section 10.3 (future applications; no thesis figures)",
}

#: The matched delivery (trial 1) of the thesis's bowler, shown beside a simulate run of felton2014:
#: key -> (value, source, decimals printed).
TRIAL_1 = {
    "ball_release_speed_mps": (35.3, "Section 9.2", 1),
    "com_velocity_ffc_mps": ((5.28, -1.41), "Appendix 11 (matched)", 2),
    "com_velocity_release_mps": ((2.99, 0.50), "Table 5.4 (recorded)", 2),
}
