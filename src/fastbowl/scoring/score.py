"""Score a simulation against a recorded delivery or published targets (chapters 7 and 8).

``score(result, recording_or_targets, kind)`` returns the components S1..S6 (None where not
computed), the combination, and the penalties of the kind's table. ``result`` is a
``fastbowl.simulate.SimulationResult`` (or anything with its ``time``, ``grf["front_total"]``,
``joint_angles``, ``points["ball"]``, ``velocities``, ``release_time`` and ``summary``, and
``q``/``points`` for the penalty quantities).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from fastbowl.bowler import TORQUE_JOINTS
from fastbowl.scoring import components as C
from fastbowl.scoring.ballistics import landing_distance, velocity_for_landing
from fastbowl.scoring.penalties import (PenaltyRule, apply_penalties, determination_table, end_time,
                                        matching_table, penalty_quantities)
from fastbowl.scoring.recording import Recording, Targets
from fastbowl.scoring.timebase import resample, resample_angle, window, window_end

KINDS = ("determination", "matching")
DEFAULT_GRAVITY = -9.81


def value_at(time, series, t: float) -> np.ndarray:
    """A series (n,) or (n, k) at time t: linear interpolation, or linear extrapolation from the
    last two samples beyond them (the release falls up to one output step after the last sample)."""
    ts = np.asarray(time, dtype=float)
    v = np.asarray(series, dtype=float)
    if ts.size == 1:
        return v[0]
    if t >= ts[-1]:
        slope = (v[-1] - v[-2]) / (ts[-1] - ts[-2])
        return v[-1] + slope * (t - ts[-1])
    i = int(np.clip(np.searchsorted(ts, t) - 1, 0, ts.size - 2))
    w = (t - ts[i]) / (ts[i + 1] - ts[i])
    return (1.0 - w) * v[i] + w * v[i + 1]


def _gravity(result) -> float:
    model = getattr(result, "model", None)
    kd = getattr(model, "kd", None)
    return float(getattr(kd, "gravity", DEFAULT_GRAVITY))


def release_state(result) -> dict:
    """The state the release components use: at the release, or for a run that did not release
    at its end. time (s), released, com_velocity and ball_velocity [vx, vy] (m/s; the
    simulation's exact release values from its summary when it released), ball_position [x, y]
    (m) and trunk_angle (q3, rad) from the output series at that time."""
    t = end_time(result)
    released = result.release_time is not None
    s = result.summary or {}
    v_com = s.get("com_velocity_release_mps") if released else None
    v_ball = s.get("ball_release_velocity_mps") if released else None
    time = result.time
    if v_com is None:
        v_com = value_at(time, result.velocities["com"], t)
    if v_ball is None:
        v_ball = value_at(time, result.velocities["ball"], t)
    return {"time": t, "released": released,
            "com_velocity": np.asarray(v_com, dtype=float),
            "ball_velocity": np.asarray(v_ball, dtype=float),
            "ball_position": np.asarray(value_at(time, result.points["ball"], t), dtype=float),
            "trunk_angle": float(value_at(time, np.unwrap(result.joint_angles["trunk"]), t))}


def _against_recording(result, rec: Recording, kind: str, rel: dict):
    comp = dict.fromkeys(C.COMPONENTS)
    t_end = window_end(result.time, result.release_time, rec.contact_time)
    gm, hold_g = window(rec.grf_time, t_end)
    am, hold_a = window(rec.angle_time, t_end)
    tg, ta = rec.grf_time[gm], rec.angle_time[am]
    sim_grf = resample(result.time, result.grf["front_total"], tg, hold_g)
    comp["S1_force_percent"] = C.s1_force(sim_grf, rec.grf[gm], rec.peak_vertical_force)
    comp["S2_com_percent"] = C.s2_com(rel["com_velocity"], rec.com_velocity_release)
    comp["S3_trunk_deg"] = C.s3_trunk(resample_angle(result.time, result.joint_angles["trunk"], ta, hold_a),
                                      rec.trunk[am])
    comp["S4_ball_percent"] = C.s4_ball(rel["ball_velocity"], rec.ball_velocity_release)
    joint_rms = None
    if kind == "matching":
        comp["S5_time_percent"] = C.s5_time(rel["time"], rec.contact_time)
        sim = {j: resample_angle(result.time, result.joint_angles[j], ta, hold_a) for j in TORQUE_JOINTS}
        comp["S6_joint_angles_deg"], joint_rms = C.s6_joints(sim, {j: rec.joint_angles[j][am] for j in TORQUE_JOINTS})
        fit = C.matching_score(*(comp[k] for k in C.MATCHING_COMPONENTS))
        used = list(C.MATCHING_COMPONENTS)
    else:
        fit = C.determination_score(*(comp[k] for k in C.DETERMINATION_COMPONENTS))
        used = list(C.DETERMINATION_COMPONENTS)
    extra = {"window_end_s": t_end, "samples": {"grf": int(gm.sum()), "angles": int(am.sum())}}
    return comp, fit, used, joint_rms, extra


def _against_targets(rel: dict, tg: Targets, g: float):
    comp = dict.fromkeys(C.COMPONENTS)
    extra = {}
    if tg.com_velocity is not None:
        comp["S2_com_percent"] = C.s2_com(rel["com_velocity"], tg.com_velocity)
    if tg.trunk_angle_deg is not None:
        d = C.angle_difference(rel["trunk_angle"], math.radians(tg.trunk_angle_deg))
        comp["S3_trunk_deg"] = abs(math.degrees(float(d)))
    if tg.ball_velocity is not None:
        comp["S4_ball_percent"] = C.s4_ball(rel["ball_velocity"], tg.ball_velocity)
    elif tg.ball_speed is not None and tg.landing_distance is not None:
        target_v = velocity_for_landing(tg.ball_speed, tg.landing_distance, float(rel["ball_position"][1]), g)
        extra["target_ball_velocity_mps"] = list(target_v)
        comp["S4_ball_percent"] = C.s4_ball(rel["ball_velocity"], target_v)
    elif tg.ball_speed is not None:
        comp["S4_ball_percent"] = C.s4_ball_speed(float(np.hypot(*rel["ball_velocity"])), tg.ball_speed)
    if tg.contact_time is not None:
        comp["S5_time_percent"] = C.s5_time(rel["time"], tg.contact_time)
    fit, used = C.defined_score(comp)
    return comp, fit, used, None, extra


def score(result, against: Recording | Targets, kind: str = "determination", *,
          penalty_table: Sequence[PenaltyRule] | None = None, gravity: float | None = None) -> dict:
    """Score one simulation.

    ``against``: a :class:`Recording` (determination: S1..S4 and eq 7.2; matching: S1..S6 and
    eq 8.3) or :class:`Targets` (the components the targets define, RMS over them).
    ``penalty_table``: default :func:`determination_table` / :func:`matching_table` by ``kind``.
    ``gravity`` (m/s^2, < 0): for the landing distance; default the result's model's.

    Returns a dict: ``S1_force_percent`` ... ``S6_joint_angles_deg`` (None where not computed),
    ``score_percent`` (the combination plus the penalties), ``fit_percent`` (the combination
    alone), ``penalty_percent``, ``components_used``, ``joint_rms_deg`` (Table 8.4, matching a
    recording; else None), ``penalties`` (quantity -> penalty), ``penalty_quantities``,
    ``penalties_incurred``, and the simulated release figures ``released``, ``release_time_s``,
    ``ball_release_velocity_mps``, ``ball_release_speed_mps``, ``landing_distance_m``,
    ``com_velocity_release_mps``, ``trunk_angle_release_deg``; against a recording also
    ``window_end_s`` and ``samples``; against speed + landing-distance targets
    ``target_ball_velocity_mps``.
    """
    if kind not in KINDS:
        raise ValueError(f"unknown kind {kind!r} ({' or '.join(KINDS)})")
    g = _gravity(result) if gravity is None else float(gravity)
    rel = release_state(result)
    if isinstance(against, Recording):
        comp, fit, used, joint_rms, extra = _against_recording(result, against, kind, rel)
    elif isinstance(against, Targets):
        comp, fit, used, joint_rms, extra = _against_targets(rel, against, g)
    else:
        raise TypeError(f"score against a Recording or Targets, not {type(against).__name__}")
    table = penalty_table if penalty_table is not None else (
        determination_table() if kind == "determination" else matching_table())
    # an empty table (a caller that weighs nothing) needs no quantities: skip computing them
    quantities = penalty_quantities(result) if len(table) else {}
    total, per = apply_penalties(quantities, table)
    pos, vb = rel["ball_position"], rel["ball_velocity"]
    try:
        land = landing_distance(pos, vb, g) if np.all(np.isfinite(pos)) and np.all(np.isfinite(vb)) else None
    except ValueError:  # released below the ground: no landing distance
        land = None
    return {
        **comp,
        "score_percent": fit + total,
        "fit_percent": fit,
        "penalty_percent": total,
        "components_used": used,
        "joint_rms_deg": joint_rms,
        "penalties": per,
        "penalty_quantities": quantities,
        "penalties_incurred": any(v != 0.0 for v in per.values()),
        "released": rel["released"],
        "release_time_s": rel["time"],
        "ball_release_velocity_mps": vb.tolist(),
        "ball_release_speed_mps": float(np.hypot(*vb)),
        "landing_distance_m": land,
        "com_velocity_release_mps": rel["com_velocity"].tolist(),
        "trunk_angle_release_deg": math.degrees(rel["trunk_angle"]),
        "kind": kind,
        "against": against.source,
        **extra,
    }


def residuals(result, against: Recording | Targets, kind: str = "determination",
              t_end: float | None = None, gravity: float | None = None) -> np.ndarray:
    """The score's components as one vector of signed residuals r, with |r|^2 close to the
    combination's square (eq 7.2 / 8.3 or the targets' RMS; penalties left out): for the local
    (Gauss-Newton) curvature of the score (fastbowl.studies.identifiability).

    Blocks, each divided by sqrt(number of components): S1 the per-sample differences
    100 dF / Fz_max of both force components over sqrt(2 N) (|block|^2 = the mean of the two
    RMS^2, >= S1^2); S2 and S4 the two velocity differences 100 dv / |v_rec| (|block|^2 <= S^2,
    the L1 sum); S3 the per-sample trunk differences (deg) over sqrt(N); S5 the duration
    difference (%); S6 every joint's per-sample differences (deg) over sqrt(9 N). ``t_end``
    fixes the recording's window (the reference run's), so that runs of a finite-difference
    Jacobian give vectors of one length: a run that releases earlier is held at its last state.
    """
    if kind not in KINDS:
        raise ValueError(f"unknown kind {kind!r} ({' or '.join(KINDS)})")
    g = _gravity(result) if gravity is None else float(gravity)
    rel = release_state(result)
    blocks = []
    if isinstance(against, Recording):
        rec = against
        if t_end is None:
            t_end = window_end(result.time, result.release_time, rec.contact_time)
        gm, _ = window(rec.grf_time, t_end)
        am, _ = window(rec.angle_time, t_end)
        tg, ta = rec.grf_time[gm], rec.angle_time[am]
        hold = True  # a perturbed run may end before the reference window
        sim_grf = resample(result.time, result.grf["front_total"], tg, hold)
        d = 100.0 * (sim_grf - rec.grf[gm]) / rec.peak_vertical_force
        blocks.append(d.T.ravel() / math.sqrt(2 * max(1, tg.size)))
        blocks.append(100.0 * (rel["com_velocity"] - rec.com_velocity_release)
                      / math.hypot(*rec.com_velocity_release))
        tr = resample_angle(result.time, result.joint_angles["trunk"], ta, hold)
        blocks.append(np.degrees(C.angle_difference(tr, rec.trunk[am])) / math.sqrt(max(1, ta.size)))
        blocks.append(100.0 * (rel["ball_velocity"] - rec.ball_velocity_release)
                      / math.hypot(*rec.ball_velocity_release))
        if kind == "matching":
            blocks.append(np.atleast_1d(100.0 * (rel["time"] - rec.contact_time) / rec.contact_time))
            n9 = math.sqrt(len(TORQUE_JOINTS) * max(1, ta.size))
            for j in TORQUE_JOINTS:
                sim = resample_angle(result.time, result.joint_angles[j], ta, hold)
                blocks.append(np.degrees(C.angle_difference(sim, rec.joint_angles[j][am])) / n9)
    elif isinstance(against, Targets):
        tg = against
        if tg.com_velocity is not None:
            blocks.append(100.0 * (rel["com_velocity"] - tg.com_velocity) / math.hypot(*tg.com_velocity))
        if tg.trunk_angle_deg is not None:
            blocks.append(np.atleast_1d(math.degrees(float(C.angle_difference(
                rel["trunk_angle"], math.radians(tg.trunk_angle_deg))))))
        target_v = None
        if tg.ball_velocity is not None:
            target_v = np.asarray(tg.ball_velocity, float)
        elif tg.ball_speed is not None and tg.landing_distance is not None:
            target_v = np.asarray(velocity_for_landing(tg.ball_speed, tg.landing_distance,
                                                       float(rel["ball_position"][1]), g), float)
        if target_v is not None:
            blocks.append(100.0 * (rel["ball_velocity"] - target_v) / math.hypot(*target_v))
        elif tg.ball_speed is not None:
            blocks.append(np.atleast_1d(100.0 * (float(np.hypot(*rel["ball_velocity"])) - tg.ball_speed)
                                        / tg.ball_speed))
        if tg.contact_time is not None:
            blocks.append(np.atleast_1d(100.0 * (rel["time"] - tg.contact_time) / tg.contact_time))
    else:
        raise TypeError(f"residuals against a Recording or Targets, not {type(against).__name__}")
    k = len(blocks) if isinstance(against, Targets) else (6 if kind == "matching" else 4)
    return np.concatenate([np.ravel(b) for b in blocks]) / math.sqrt(max(1, k))
