"""Score functions of chapters 7-9: components, combinations, penalties as data, and what a
simulation is scored against (a recorded delivery or published targets). Reference:
docs/scoring.md."""

from fastbowl.scoring.ballistics import landing_distance, velocity_for_landing
from fastbowl.scoring.components import (COMPONENTS, DETERMINATION_COMPONENTS, MATCHING_COMPONENTS,
                                         combine, defined_score, determination_score,
                                         kinematic_score_determination, kinematic_score_matching,
                                         matching_score, rms, s1_force, s2_com, s3_trunk, s4_ball,
                                         s4_ball_speed, s5_time, s6_joints, trials_score)
from fastbowl.scoring.penalties import (FFC_FORCE_N, PenaltyRule, angular_velocity_peaks,
                                        apply_penalties, determination_table, foot_contact_quantities,
                                        foot_contact_rows, matching_table, optimisation_table,
                                        penalty_quantities)
from fastbowl.scoring.recording import (TARGET_KEYS, Recording, Targets, read_recording,
                                        read_targets)
from fastbowl.scoring.score import release_state, residuals, score
from fastbowl.scoring.timebase import resample, resample_angle, window, window_end

__all__ = [
    "COMPONENTS", "DETERMINATION_COMPONENTS", "FFC_FORCE_N", "foot_contact_quantities",
    "foot_contact_rows", "MATCHING_COMPONENTS", "PenaltyRule", "Recording",
    "TARGET_KEYS", "Targets", "angular_velocity_peaks", "apply_penalties", "combine",
    "defined_score", "determination_score", "determination_table", "kinematic_score_determination",
    "kinematic_score_matching", "landing_distance",
    "matching_score", "matching_table", "optimisation_table", "penalty_quantities",
    "read_recording", "read_targets", "release_state", "residuals", "resample", "resample_angle", "rms",
    "s1_force", "s2_com", "s3_trunk", "s4_ball", "s4_ball_speed", "s5_time", "s6_joints", "score",
    "trials_score", "velocity_for_landing", "window", "window_end",
]
