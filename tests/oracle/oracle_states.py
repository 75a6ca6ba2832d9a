"""Seeded random states near a bowling posture (front foot contact) for the Kane-oracle tests."""

from __future__ import annotations

import math

import numpy as np

import kane_model
import oracle_bowler

IDX = {name: i for i, name in enumerate(kane_model.COORDINATES)}
#: bowler-file joint name -> coordinate (conventions.md section 2)
INITIAL_JOINTS = {"front_mtp": "q21", "front_ankle": "q22", "front_knee": "q23",
                  "front_hip": "q24", "back_hip": "q25", "front_shoulder": "q26",
                  "bowling_wrist": "q27", "bowling_elbow": "q28", "bowling_shoulder": "q29"}
#: wobbling-mass coordinates: (rotation, offset 1, offset 2)
WOBBLE = [("q4", "q5", "q6"), ("q7", "q8", "q9"), ("q10", "q11", "q12"), ("q13", "q14", "q15"),
          ("q16", "q17", "q18")]


def base_posture(data: dict) -> np.ndarray:
    """The bowler's state at front foot contact as 33 coordinates: [initial] for q1..q29, the
    driver histories at t = 0 for the four prescribed joints (anatomical -> Autolev by the same
    rules as their counterparts: MTP/ankle 180 + q, knee/elbow 180 - q)."""
    q = np.zeros(len(kane_model.COORDINATES))
    ini = data["initial"]
    q[IDX["q1"]], q[IDX["q2"]] = ini["front_toe"]
    q[IDX["q3"]] = ini["trunk_angle"]
    for joint, coord in INITIAL_JOINTS.items():
        q[IDX[coord]] = ini["joints"][joint]["angle"]
    drv = data.get("drivers", {})
    start = {k: drv[k]["angle"][0] if k in drv else d
             for k, d in [("back_mtp", math.pi), ("back_ankle", 2.44), ("back_knee", 2.62),
                          ("front_elbow", 1.75)]}
    q[IDX["AXM"]] = start["back_mtp"] - math.pi
    q[IDX["AML"]] = start["back_ankle"] - math.pi
    q[IDX["ALK"]] = math.pi - start["back_knee"]
    q[IDX["AGF"]] = math.pi - start["front_elbow"]
    return q


def random_states(model: oracle_bowler.OracleModel, n: int, seed: int):
    """n seeded (q, u, tau, x0) near the bowler's front-foot-contact posture.

    Joint angles within ~0.15 rad of the posture, trunk within 0.1 rad, wobbling offsets of
    1-3 cm and rotations of a few degrees, the ball within 1 cm of its rest point, speeds of a
    few m/s or rad/s, torques of ~100 Nm. The toe height is drawn across its natural length so
    some contact points are loaded and others are not; x0 within 2 cm of each contact point."""
    rng = np.random.default_rng(seed)
    base = base_posture(model.data)
    c = model.constants
    q19_rest = -(c["lj"] - c["ball_from_wrist"])
    out = []
    for _ in range(n):
        q = base.copy()
        q[IDX["q1"]] += rng.uniform(-0.1, 0.1)
        q[IDX["q2"]] = rng.uniform(-0.01, 0.07)
        q[IDX["q3"]] += rng.uniform(-0.1, 0.1)
        for name in kane_model.JOINTS:
            q[IDX[name]] += rng.uniform(-0.15, 0.15)
        for rot, o1, o2 in WOBBLE:
            q[IDX[rot]] = rng.uniform(-0.05, 0.05)
            q[IDX[o1]] = rng.choice([-1, 1]) * rng.uniform(0.01, 0.03)
            q[IDX[o2]] = rng.choice([-1, 1]) * rng.uniform(0.01, 0.03)
        q[IDX["q19"]] = q19_rest + rng.uniform(-0.01, 0.01)
        q[IDX["q20"]] = rng.uniform(-0.01, 0.01)
        u = np.empty_like(q)
        u[:2] = rng.normal(0.0, 2.0, 2)  # m/s
        u[2:] = rng.normal(0.0, 3.0, len(q) - 2)  # rad/s
        for rot, o1, o2 in WOBBLE:
            u[[IDX[o1], IDX[o2]]] = rng.normal(0.0, 0.5, 2)  # m/s
        u[[IDX["q19"], IDX["q20"]]] = rng.normal(0.0, 0.5, 2)
        tau = rng.normal(0.0, 100.0, len(kane_model.JOINTS))
        kin = model.contact_kinematics(q, u)
        x0 = kin[:, 0] + rng.uniform(-0.02, 0.02, len(kane_model.CONTACT_POINTS))
        out.append((q, u, tau, x0))
    return out


def relative_error(value: np.ndarray, reference: np.ndarray) -> float:
    """||value - reference|| / ||reference|| (2-norm of vectors, Frobenius norm of matrices)."""
    return float(np.linalg.norm(value - reference) / np.linalg.norm(reference))
