"""The built-in bowler is the product of `fastbowl match --targets` (issue 13 item 2): its
torque-driven run against trial 1's published figures, and its matched values inside the
thesis's bounds (section 8.2) relative to the bowler before the match.

Regression: every figure here was fitted to the targets by the match and is pinned tightly to
what the match gave (docs/match.md, "The built-in bowler"), so a change to the simulator or the
bowler file that moves the matched trial shows here."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from fastbowl.bowler import load_bowler
from fastbowl.scoring import read_targets
from fastbowl.simulate.simulator import Simulator
from fastbowl.studies.matching import (COCONTRACTION, MatchObjective, TRUNK_SHIFT_BOUNDS,
                                       activation_bounds, matching_table)
from fastbowl.muscles.layout import ACTIONS
from fastbowl.simulate.simulator import ACT_COLUMNS

from pinned import pinned, pinned_percent
from test_match import TARGETS

#: the bowler before the match (docs/match.md): first-guess stand-in trunk functions, release
#: angle, the Appendix 11 initial state and passive values (one file, read by the tests that need it)
PRE = tomllib.loads((Path(__file__).resolve().parents[1] / "data" / "felton2014_pre_match.toml").read_text())
BEFORE_TRUNK = {k: (f["a0"], f["a"], f["b"]) for k, f in PRE["trunk_functions"].items()}
BEFORE_RELEASE = PRE["release"]["shoulder_angle"]
BEFORE_INITIAL = PRE["initial"]
BEFORE_JOINTS = {j: (v["angle"], v["velocity"]) for j, v in PRE["initial"]["joints"].items()}
BEFORE_PASSIVE = PRE["passive"]
#: the match's figures (fastbowl match --targets, docs/match.md)
MATCHED = {"ball_speed": 35.36456, "landing": 12.43498, "com_release": (2.987896, 0.500785),
           "score": 0.23642, "mtp_first_s": 0.0003, "heel_first_s": 0.0023}


@pytest.fixture(scope="module")
def run():
    sim = Simulator("felton2014", "torque", output_dt=1e-4)
    t = matching_table(sim)
    r, s = MatchObjective(sim, t, read_targets(TARGETS)).evaluate(t.base_values(sim))
    return r, s


def test_matched_figures(run):
    """Regression: ball speed within 1 % of 35.3 m/s toward the 12.5 m good length, COM velocity
    at release within 0.06 m/s of (2.99, 0.50) per component, no penalties; pinned to the
    match's own figures."""
    r, s = run
    assert s["released"]
    assert s["ball_release_speed_mps"] == pytest.approx(35.3, rel=0.01)
    assert s["ball_release_speed_mps"] == pinned(MATCHED["ball_speed"])
    assert s["landing_distance_m"] == pinned(MATCHED["landing"])
    assert 12.0 <= s["landing_distance_m"] <= 13.0
    vc = s["com_velocity_release_mps"]
    assert abs(vc[0] - 2.99) <= 0.06 and abs(vc[1] - 0.50) <= 0.06
    assert vc == pinned(MATCHED["com_release"])
    assert s["score_percent"] == pinned_percent(MATCHED["score"])
    assert not s["penalties_incurred"], {k: v for k, v in s["penalties"].items() if v}
    ffc = r.summary["com_velocity_ffc_mps"]
    assert abs(ffc[0] - 5.28) <= 0.1 + 1e-9 and abs(ffc[1] + 1.41) <= 0.1 + 1e-9


def test_mid_foot_lands_first(run):
    """Regression: the front MTP carries force before the heel (10.1.1), under 25 N at t = 0."""
    r, _ = run
    t = r.time
    first = {}
    for pt in ("front_toe", "front_mtp", "front_heel"):
        hit = np.nonzero(np.asarray(r.grf[pt])[:, 1] > 1.0)[0]
        first[pt] = t[hit[0]] if hit.size else math.inf
    assert first["front_mtp"] < first["front_heel"]
    assert np.asarray(r.grf["front_total"])[0, 1] < 25.0
    assert first["front_mtp"] == pytest.approx(MATCHED["mtp_first_s"], abs=2e-4)
    assert first["front_heel"] == pytest.approx(MATCHED["heel_first_s"], abs=2e-4)


def test_parameters_inside_the_thesis_bounds():
    """Every matched value inside its section 8.2 bound, relative to the bowler before the
    match: Table 8.1 activations, initial conditions within +-0.1 m/s, +-1 deg, +-1 rad/s, trunk
    functions translations of the first-guess lines within 8.2.5, passive within the factor 2,
    release within +-10 deg."""
    b = load_bowler("felton2014")
    acts = b["torque"]["activations"]
    for action in ACTIONS:
        for col in ACT_COLUMNS:
            lo, hi, _ = activation_bounds(action, col)
            assert lo - 1e-12 <= acts[action][col] <= hi + 1e-12, (action, col)
    ini = b["initial"]
    assert abs(ini["com_velocity"][0] - 5.28) <= 0.1 + 1e-12
    assert abs(ini["com_velocity"][1] + 1.41) <= 0.1 + 1e-12
    assert abs(ini["trunk_angle"] - BEFORE_INITIAL["trunk_angle"]) <= math.radians(1) + 1e-9
    assert abs(ini["trunk_angular_velocity"] - BEFORE_INITIAL["trunk_angular_velocity"]) <= 1 + 1e-9
    for j, (a, w) in BEFORE_JOINTS.items():
        assert abs(ini["joints"][j]["angle"] - a) <= math.radians(1) + 1e-9, j
        assert abs(ini["joints"][j]["velocity"] - w) <= 1 + 1e-9, j
    for name, (a0, a, bb) in BEFORE_TRUNK.items():
        tf = b["trunk_functions"][name]
        h_max, v_max, _ = TRUNK_SHIFT_BOUNDS[name]
        a, bb = np.array(a), np.array(bb)
        a1, b1 = np.array(tf["a"]), np.array(tf["b"])
        # F(q - h): the first harmonic turns by omega h
        h = (math.atan2(b1[0], a1[0]) - math.atan2(bb[0], a[0])) / float(tf["omega"])
        n = np.arange(1, a.size + 1) * float(tf["omega"]) * h
        assert np.allclose(a1, a * np.cos(n) - bb * np.sin(n), atol=1e-9), name
        assert np.allclose(b1, a * np.sin(n) + bb * np.cos(n), atol=1e-9), name
        assert abs(h) <= h_max + 1e-9, name
        assert abs(tf["a0"] - a0) <= v_max + 1e-9, name
    pas = b["torque"]["passive"]
    for k, v in BEFORE_PASSIVE.items():
        assert v / 2 - 1e-12 <= pas[k] <= 2 * v + 1e-12, k
    assert pas["front_mtp_stiffness"] == BEFORE_PASSIVE["front_mtp_stiffness"]  # inert, kept
    assert abs(b["release"]["shoulder_angle"] - BEFORE_RELEASE) <= math.radians(10) + 1e-12
    assert "fastbowl match" in b["torque"]["activations"][ACTIONS[0]]["source"]
