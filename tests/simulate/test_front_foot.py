"""The front foot at contact on the built-in bowler (docs/front-foot.md): the printed natural
lengths, the one changed foot number, and the mid-foot-first landing the thesis describes."""

import copy
import math

import numpy as np
import pytest

from fastbowl.bowler import Bowler
from fastbowl.simulate import simulate

POINTS = ("toe", "mtp", "heel")


def _touchdown(t, h, level):
    """First time the height h(t) reaches level, linearly interpolated; None if it never does."""
    below = h <= level
    if not below.any():
        return None
    i = int(np.argmax(below))
    if i == 0:
        return 0.0
    return float(t[i - 1] + (h[i - 1] - level) / (h[i - 1] - h[i]) * (t[i] - t[i - 1]))


@pytest.fixture(scope="module")
def printed(felton):
    """The built-in bowler with the printed initial state and the first-guess trunk functions
    (its values before `fastbowl match` moved them inside section 8.2; docs/match.md): the state
    the foot reading was chosen on. The matched bowler's own landing is pinned in
    tests/studies/test_match_builtin.py (MTP 0.3 ms, heel 2.3 ms)."""
    from sim_variants import pre_match, variant

    return variant(felton, pre_match)


@pytest.fixture(scope="module")
def landing(printed):
    """The first 10 ms of the torque-driven run, sampled every 0.01 ms."""
    felton = printed
    r = simulate(felton, "torque", t_max=0.01, output_dt=1e-5)
    nat = {p: felton["contact"]["front"][p]["natural_length"] for p in POINTS}
    td = {p: _touchdown(r.time, r.points[f"front_{p}"][:, 1], nat[p]) for p in POINTS}
    return r, nat, td


def test_natural_lengths_are_the_printed_ones(felton):
    """Comparison with Appendix 8: toe 0.028, MTP 0.060, heel 0.062 m."""
    got = {p: felton["contact"]["front"][p]["natural_length"] for p in POINTS}
    assert got == {"toe": 0.028, "mtp": 0.060, "heel": 0.062}


def test_only_the_heel_point_moves_in_the_foot(felton):
    """The stated change: the foot triangle angle 0.344 rad (printed thetaF = 0.628, kept as
    thesis_value); MTP->ankle, MTP->heel, mass and inertia as printed, and the foot's COM where
    the printed lbo1 = 0.028, lbo2 = 0.109 put it at thetaF = 0.628 (recomputed here in the foot
    frame, x along MTP->ankle), to the 0.004 mm the file's rounding allows."""
    f = felton["segments"]["front_foot"]
    assert f["triangle_angle"] == 0.344
    assert f["thesis_value"]["triangle_angle"] == 0.628
    assert (f["length"], f["mtp_heel"], f["mass"]) == (0.142, 0.212, 1.148)

    def com(along, normal, angle):
        # along the MTP->heel line, and `normal` towards the ankle side (clockwise of it)
        return np.array([along * math.cos(angle) + normal * math.sin(angle),
                         along * math.sin(angle) - normal * math.cos(angle)])

    printed = com(0.109, 0.028, 0.628)
    now = com(f["com_along_heel"], f["com_normal"], f["triangle_angle"])
    assert np.hypot(*(now - printed)) < 1e-5


def test_mtp_lands_first_and_the_heel_after_it(landing):
    """Thesis 10.1.1: this bowler 'strikes the floor with his mid-foot first'. Each point lands
    when its height reaches its natural length: the MTP first, the heel after it, inside 10 ms."""
    _, _, td = landing
    assert td["mtp"] is not None and td["heel"] is not None and td["toe"] is not None
    assert td["mtp"] < td["heel"]
    assert td["mtp"] < td["toe"]


def test_front_foot_contact_force_below_25N(landing):
    """Thesis 5.5.1: FFC is the first frame with the ground reaction force above 25 N, so the
    simulation's t = 0 carries less; the heel starts clear of its spring."""
    r, nat, _ = landing
    assert r.time[0] == 0.0
    assert 0.0 <= r.grf["front_total"][0, 1] < 25.0
    assert r.points["front_heel"][0, 1] > nat["heel"]


def test_touchdown_times(landing):
    """Regression: the touchdown times of the chosen reading from the printed initial state and
    the first-guess trunk functions, stored from this run (0.01 ms samples): MTP 0.36, heel 2.95,
    toe 4.65 ms. (docs/front-foot.md's 0.27, 2.25, 4.15 ms were with the earlier calibrated
    functions, whose slopes at FFC differ; the re-matched bowler lands MTP 0.19, heel 2.21, toe
    4.35 ms by the same measure.)"""
    _, _, td = landing
    assert td["mtp"] == pytest.approx(0.3614e-3, abs=1e-6)
    assert td["heel"] == pytest.approx(2.9501e-3, abs=1e-6)
    assert td["toe"] == pytest.approx(4.6480e-3, abs=1e-6)


def test_heel_clear_for_every_foot_orientation_under_25N(printed):
    """Why 0.344 rad: turning the foot about the toe (here through the initial ankle angle) until
    the front force at t = 0 just reaches the 25 N FFC threshold leaves the heel at or above its
    natural length, so a re-matched initial state that keeps FFC under 25 N lands the MTP first.
    Measured 0.025 mm inside it from the printed state with the first-guess trunk functions (at or
    above it with the earlier calibrated ones), hence the 0.05 mm tolerance; the match itself also
    penalises any heel force at t = 0 (fastbowl.scoring.foot_contact_rows)."""
    felton = printed

    def state(dq):
        d = copy.deepcopy(felton.data)
        d["initial"]["joints"]["front_ankle"]["angle"] -= dq      # foot turns heel-down
        r = simulate(Bowler(data=d, path="turned", name="turned"), "torque", t_max=0.0)
        return float(r.grf["front_total"][0, 1]), float(r.points["front_heel"][0, 1])

    lo, hi = 0.0, math.radians(2.0)                # 0 N at lo, over 25 N at hi
    assert state(hi)[0] > 25.0
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if state(mid)[0] < 25.0 else (lo, mid)
    force, heel = state(lo)
    assert force == pytest.approx(25.0, abs=0.01)
    assert heel >= felton["contact"]["front"]["heel"]["natural_length"] - 5e-5
