"""The score components of the thesis (Appendices 7 and 10) and their combinations (eqs 7.2, 8.3).

Each component is a pure function of arrays already on one time base (``timebase``): it does no
resampling and reads no files. Forces in N, velocities in m/s, angles in rad on input; the
results are in % or deg as the thesis prints them (1 deg counts as 1 %, Yeadon and King 2002).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from fastbowl.bowler import TORQUE_JOINTS

#: The component keys, in the thesis's order (S1..S6).
COMPONENTS = ("S1_force_percent", "S2_com_percent", "S3_trunk_deg", "S4_ball_percent",
              "S5_time_percent", "S6_joint_angles_deg")
#: eq 7.2 (angle-driven determination) uses S1..S4; eq 8.3 (torque-driven matching) all six.
DETERMINATION_COMPONENTS = COMPONENTS[:4]
MATCHING_COMPONENTS = COMPONENTS


def rms(x) -> float:
    """sqrt(mean(x^2)) over the samples of ``x`` (the thesis's RMS: (1/N) sum over its N samples)."""
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        raise ValueError("RMS of no samples")
    return float(np.sqrt(np.mean(x * x)))


def angle_difference(a, b) -> np.ndarray:
    """a - b (rad) wrapped to [-pi, pi): the same angle on another 2 pi branch differs by 0."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    return (d + math.pi) % (2.0 * math.pi) - math.pi


def s1_force(sim_grf, rec_grf, peak_vertical_n: float) -> float:
    """S1 (%), Appendix 7 eq 1-3 / Appendix 10 eq 6.12-6.14.

    ``sim_grf``, ``rec_grf``: (n, 2) front-foot ground reaction [horizontal, vertical] (N) on the
    same n samples; ``peak_vertical_n``: the recorded peak vertical force FFC -> release (N).
    S1 = (RMS[100 dFx / Fz_max] + RMS[100 dFy / Fz_max]) / 2.
    """
    d = 100.0 * (np.asarray(sim_grf, float) - np.asarray(rec_grf, float)) / float(peak_vertical_n)
    return 0.5 * (rms(d[:, 0]) + rms(d[:, 1]))


def velocity_difference_percent(sim_v, rec_v) -> float:
    """100 (|dvx| + |dvy|) / |v_rec| (%): S2 (COM) and S4 (ball), Appendix 10 eq 6.15-6.17, 6.20-6.22.

    The thesis writes each element as an "RMS difference" of one value at release,
    100 sqrt((Sim - Per)^2) / PerV: that is the absolute difference, and PerV ("the overall
    velocity") is read as the recorded speed |v_rec| (the magnitude of the recorded vector), so
    S = 100 (|dvx| + |dvy|) / |v_rec| (conventions.md section 11), not the vector norm |dv|.
    ``sim_v``, ``rec_v``: [vx, vy] (m/s).
    """
    s = np.asarray(sim_v, float)
    r = np.asarray(rec_v, float)
    return float(100.0 * (abs(s[0] - r[0]) + abs(s[1] - r[1])) / math.hypot(r[0], r[1]))


def s2_com(sim_v, rec_v) -> float:
    """S2 (%): COM velocity at release; see :func:`velocity_difference_percent`."""
    return velocity_difference_percent(sim_v, rec_v)


def s3_trunk(sim_trunk, rec_trunk) -> float:
    """S3 (deg): RMS of the trunk orientation difference (q3, rad on input, same samples), eq 6.18-6.19."""
    return math.degrees(rms(angle_difference(sim_trunk, rec_trunk)))


def s4_ball(sim_v, rec_v) -> float:
    """S4 (%): ball velocity at release; see :func:`velocity_difference_percent`."""
    return velocity_difference_percent(sim_v, rec_v)


def s4_ball_speed(sim_speed: float, rec_speed: float) -> float:
    """S4 (%) against a speed alone (no direction): 100 |v_sim - v_rec| / v_rec (m/s in)."""
    return float(100.0 * abs(sim_speed - rec_speed) / rec_speed)


def s5_time(sim_t: float, rec_t: float) -> float:
    """S5 (%): contact-phase duration, 100 |T_sim - T_rec| / T_rec (s in), eq 6.23."""
    return float(100.0 * abs(sim_t - rec_t) / rec_t)


def s6_joints(sim_angles: Mapping[str, np.ndarray], rec_angles: Mapping[str, np.ndarray],
              joints: Sequence[str] = TORQUE_JOINTS) -> tuple[float, dict[str, float]]:
    """S6 (deg) and the per-joint RMS (deg, Table 8.4), eq 6.24-6.25.

    ``sim_angles``, ``rec_angles``: joint name -> (n,) anatomical angle (rad) on the same samples;
    ``joints``: the nine torque-driven joints. RMS_j = RMS[theta_sim - theta_rec] (deg);
    S6 = sqrt(mean_j RMS_j^2).
    """
    per = {j: math.degrees(rms(angle_difference(sim_angles[j], rec_angles[j]))) for j in joints}
    return combine(per.values()), per


def combine(values) -> float:
    """sqrt(mean of the squares) of the values (% or deg): eq 7.2 (four), eq 8.3 (six)."""
    v = np.asarray(list(values), dtype=float)
    if v.size == 0:
        raise ValueError("no components to combine")
    return float(np.sqrt(np.mean(v * v)))


def determination_score(s1: float, s2: float, s3: float, s4: float) -> float:
    """P_i (%) of one trial, eq 7.2: sqrt((S1^2 + S2^2 + S3^2 + S4^2) / 4)."""
    return combine((s1, s2, s3, s4))


def trials_score(per_trial: Sequence[float]) -> float:
    """P (%) over trials, eq 7.1: the mean of the per-trial scores (P1 + P2 + P3) / 3."""
    if not per_trial:
        raise ValueError("no trials")
    return float(np.mean(np.asarray(per_trial, dtype=float)))


def matching_score(s1: float, s2: float, s3: float, s4: float, s5: float, s6: float) -> float:
    """P (%) of a torque-driven match, eq 8.3: sqrt(sum of the six S_i^2 / 6)."""
    return combine((s1, s2, s3, s4, s5, s6))


def defined_score(components: Mapping[str, float | None]) -> tuple[float, list[str]]:
    """sqrt(mean of the squares) over the components that are defined (not None), and their keys.

    For matching against published targets, which define a subset of S1..S6.
    """
    used = [k for k, v in components.items() if v is not None]
    return combine(components[k] for k in used), used


def kinematic_score_determination(s2: float, s3: float, s4: float) -> float:
    """Chapter 7's "kinematic score" (%): the arithmetic mean of S2, S3, S4 (Table 7.2's 2.5 from
    4.2, 0.9, 2.3; section 7.4)."""
    return float((s2 + s3 + s4) / 3.0)


def kinematic_score_matching(s2: float, s3: float, s4: float, s5: float, s6: float) -> float:
    """Chapter 8's "kinematic score" (%): the RMS of S2..S6 (Table 8.3's 0.87; section 8.4).
    The two chapters define it differently; each function follows its chapter."""
    return combine((s2, s3, s4, s5, s6))
