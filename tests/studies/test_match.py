"""``fastbowl match``: the 119-parameter table of 8.2, the command's outputs, seeds, bad input.

Short budgets only (a few dozen torque-driven runs); the full twin experiment and the re-match
are tools/twin_match.py and docs/match.md."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from fastbowl.cli import main
from fastbowl.simulate.simulator import Simulator
from fastbowl.studies.matching import (MatchObjective, inert_parameters, matching_table)

TARGETS = Path(__file__).resolve().parents[2] / "src/fastbowl/studies/data/felton2014_trial1_targets.toml"
KEYS = ("score_percent", "components", "joint_rms_deg", "penalties", "penalties_incurred",
        "ball_release_speed_mps", "ball_release_velocity_mps", "landing_distance_m", "parameters",
        "bounds", "evaluations", "seed", "method")


@pytest.fixture(scope="module")
def sim():
    return Simulator("felton2014", "torque")


def test_table_is_the_119_of_8_2(sim):
    t = matching_table(sim)
    kinds = {}
    for p in t:
        kinds[p.argument] = kinds.get(p.argument, 0) + 1
    assert len(t) == 119
    assert kinds == {"initial": 10, "activations": 91, "trunk_shift": 10, "passive": 7, "release": 1}
    b = t.bounds_dict()
    # the initial-condition boxes are centred on the anchors (Appendix 11), as offsets from the
    # bowler's matched values
    vx = sim.bowler["initial"]["com_velocity"][0]
    assert b["initial.com_vx"] == pytest.approx([5.28 - 0.1 - vx, 5.28 + 0.1 - vx], abs=1e-12)
    lo, hi = b["initial.front_knee_angle"]
    assert hi - lo == pytest.approx(2 * math.radians(1))
    assert b["activations.front_knee_flexion.a0"] == [0.25, 0.5]
    assert b["activations.back_hip_flexion.a0"] == [0.0, 1.0]
    assert b["activations.bowling_shoulder_extension.a0"] == [0.0, 0.5]
    assert b["activations.bowling_shoulder_extension.ts1"] == [-0.035, 0.2]
    assert b["activations.front_hip_extension.ts2"] == [0.0, 0.25]
    assert b["activations.front_hip_extension.tr2"] == [0.07, 0.25]
    for name, half in (("trunk_shift.pelvis_orientation.vertical", math.radians(7.5)),
                       ("trunk_shift.shoulder_orientation.vertical", math.radians(5)),
                       ("trunk_shift.pelvis_length.vertical", 0.02)):
        assert b[name][1] - b[name][0] == pytest.approx(2 * half)
    # the passive and release windows about the printed values / the first-guess angle
    assert b["passive.bowling_elbow_k_es"] == pytest.approx([96.5, 386.0])
    assert b["release.shoulder_angle"] == pytest.approx([math.radians(140), math.radians(160)])
    assert not any("hip_shoulder_length" in n for n in t.names)
    # the built-in bowler locks the MTP: its stiffness is named inert
    assert [t.parameters[i].name for i in inert_parameters(sim, t)] == ["passive.front_mtp_stiffness"]


def _anchor_offsets(sim, t):
    """Each anchored parameter's box as offsets from its anchor: (low - centre, high - centre)
    and the centre in absolute terms (the anchor)."""
    from fastbowl.studies.matching import ANCHORED, anchored_centres

    names = [p.name for p in t if p.name.startswith(ANCHORED)]
    c = anchored_centres(sim, names)
    return {p.name: (p.low - c[p.name], p.high - c[p.name]) for p in t if p.name in c}, c


def test_bounds_anchored_not_drifting(sim, tmp_path):
    """A matched bowler keeps its anchors: the box of its re-match is the box of its first match
    (issue 23: relative bounds drifted on each re-match). Without [anchors] the bowler's own
    values anchor the box and the first match writes them."""
    import tomlkit

    from fastbowl.errors import InputError
    from fastbowl.studies.write_bowler import bowler_file, write_bowler
    from fastbowl.studies.matching import anchors_after

    t = matching_table(sim)
    box, c = _anchor_offsets(sim, t)
    # the built-in bowler's anchors are the printed values
    assert c["passive.bowling_elbow_k_es"] == 193.0 and c["release.shoulder_angle"] == pytest.approx(math.radians(150))
    b = t.bounds
    x = t.base_values(sim)
    x = x + 0.7 * (b[:, 1] - x)   # a "match" that moves every value toward its upper bound
    out = write_bowler("felton2014", t, x, sim, tmp_path / "m1.toml", "test",
                       anchors=anchors_after(sim, t, x))
    sim1 = Simulator(str(out), "torque")
    t1 = matching_table(sim1)
    box1, c1 = _anchor_offsets(sim1, t1)
    for name, (lo, hi) in box.items():
        assert box1[name] == pytest.approx((lo, hi), abs=1e-12), name
    for i, p in enumerate(t):
        if p.argument in ("initial", "trunk_shift"):   # offsets: the same box, seen from x
            assert t1.bounds[i] == pytest.approx(b[i] - x[i], abs=1e-9), p.name
        else:
            assert t1.bounds[i] == pytest.approx(b[i], abs=1e-9), p.name

    # no [anchors]: the box is centred on the bowler's own values, the match writes them
    doc = tomlkit.parse(bowler_file("felton2014").read_text())
    del doc["anchors"]
    bare = tmp_path / "bare.toml"
    bare.write_text(tomlkit.dumps(doc))
    sim2 = Simulator(str(bare), "torque")
    t2 = matching_table(sim2)
    assert t2.bounds_dict()["initial.com_vx"] == pytest.approx([-0.1, 0.1])
    a2 = anchors_after(sim2, t2, t2.base_values(sim2))
    assert a2["initial.com_vx"] == sim2.bowler["initial"]["com_velocity"][0]
    assert a2["passive.bowling_elbow_k_es"] == sim2.bowler["torque"]["passive"]["bowling_elbow_k_es"]

    # a misspelt anchor is an input error naming the file and key
    doc = tomlkit.parse(bowler_file("felton2014").read_text())
    doc["anchors"]["values"]["passive.bowling_elbow_kes"] = 1.0
    bad = tmp_path / "bad.toml"
    bad.write_text(tomlkit.dumps(doc))
    with pytest.raises(InputError, match="anchors.values.passive.bowling_elbow_kes"):
        matching_table(Simulator(str(bad), "torque"))


def test_objective_scores_targets_only(sim):
    from fastbowl.scoring import read_targets

    t = matching_table(sim)
    f = MatchObjective(sim, t, read_targets(TARGETS))
    score, comps = f(t.start(sim))
    assert math.isfinite(score) and score > 0
    assert set(comps) == {"S2_com_percent", "S4_ball_percent", "penalty_percent"}
    s2, s4 = comps["S2_com_percent"], comps["S4_ball_percent"]
    assert score == pytest.approx(math.sqrt((s2 ** 2 + s4 ** 2) / 2) + comps["penalty_percent"])


#: targets the built-in bowler (matched to TARGETS) does not meet, so a short search has
#: something to improve
OTHER_TARGETS = """ball_release_speed_mps = 36.5
landing_distance_m = 12.0
com_velocity_release_mps = [3.10, 0.40]
"""


def _match(tmp_path, name, *extra, evaluations: str = "24"):
    out = tmp_path / name
    targets = tmp_path / "other_targets.toml"
    targets.write_text(OTHER_TARGETS)
    rc = main(["match", "--bowler", "felton2014", "--targets", str(targets), "--out", str(out),
               "--evaluations", evaluations, "--workers", "1", *extra])
    return rc, out


def test_match_targets_short_budget(tmp_path):
    # 48 evaluations: under the anchored box the start sits at the front ankle angle's upper
    # bound, and the first two CMA-ES generations (36) found nothing better (measured 5.743 ->
    # 5.338 % at 48)
    rc, out = _match(tmp_path, "m", "--seed", "3", evaluations="48")
    assert rc == 0
    m = json.loads((out / "match.json").read_text())
    for k in KEYS:
        assert k in m, k
    assert m["components_used"] == ["S2_com_percent", "S4_ball_percent"]
    assert m["components"]["S1_force_percent"] is None and m["components"]["S6_joint_angles_deg"] is None
    assert m["evaluations"] == 48 and m["seed"] == 3 and m["method"] == "cmaes"
    assert m["score_percent"] < m["start_score_percent"]
    assert len(m["parameters"]) == 119
    # four target numbers (COM and ball velocity) cannot determine 119 parameters alone
    assert m["identifiability"]["rank"] <= 4
    for name, v in m["parameters"].items():
        lo, hi = m["bounds"][name]
        assert lo <= v <= hi, name
    # the matched bowler reproduces the match's figures
    rc = main(["simulate", "--bowler", str(out / "bowler.toml"), "--mode", "torque",
               "--out", str(tmp_path / "sim")])
    assert rc == 0
    s = json.loads((tmp_path / "sim" / "summary.json").read_text())
    assert s["ball_release_speed_mps"] == pytest.approx(m["ball_release_speed_mps"], abs=1e-6)
    assert s["com_velocity_release_mps"] == pytest.approx(m["com_velocity_release_mps"], abs=1e-6)
    assert s["landing_distance_m"] == pytest.approx(m["landing_distance_m"], abs=1e-3)
    assert "fastbowl match" in (out / "bowler.toml").read_text()

    # same seed -> same result
    rc, out2 = _match(tmp_path, "m2", "--seed", "3", evaluations="48")
    m2 = json.loads((out2 / "match.json").read_text())
    assert m2["parameters"] == m["parameters"] and m2["score_percent"] == m["score_percent"]


def test_bad_targets_and_bounds(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("ball_release_speed_kph = 127.0\n")
    rc = main(["match", "--bowler", "felton2014", "--targets", str(bad), "--out",
               str(tmp_path / "o1"), "--evaluations", "2"])
    assert rc == 2 and not (tmp_path / "o1").exists()
    bounds = tmp_path / "bounds.toml"
    bounds.write_text('"activations.front_knee_flexion.a1" = [0.0, 1.5]\n')
    rc = main(["match", "--bowler", "felton2014", "--targets", str(TARGETS), "--bounds",
               str(bounds), "--out", str(tmp_path / "o2"), "--evaluations", "2"])
    assert rc == 2 and not (tmp_path / "o2").exists()
    bounds.write_text('"activations.no_such.a1" = [0.0, 0.5]\n')
    rc = main(["match", "--bowler", "felton2014", "--targets", str(TARGETS), "--bounds",
               str(bounds), "--out", str(tmp_path / "o3"), "--evaluations", "2"])
    assert rc == 2 and not (tmp_path / "o3").exists()


@pytest.fixture(scope="module")
def twin_folder(tmp_path_factory):
    """A synthetic delivery of the built-in bowler with changed activations, processed."""
    import subprocess
    import sys

    tmp = tmp_path_factory.mktemp("twin")
    tool = Path(__file__).resolve().parents[2] / "tools/twin_match.py"
    subprocess.run([sys.executable, str(tool), "--out", str(tmp), "--prepare-only"], check=True)
    return tmp / "performance"


def test_match_performance_all_six(tmp_path, twin_folder):
    """The twin experiment's suite version: all six components against the processed twin, the
    Table 8.4 joints, a short search never worse than the bowler's own values, and the
    identifiability block (the full run is tools/twin_match.py, docs/match.md)."""
    out = tmp_path / "mp"
    rc = main(["match", "--bowler", "felton2014", "--performance", str(twin_folder), "--out",
               str(out), "--evaluations", "24", "--workers", "1"])
    assert rc == 0
    m = json.loads((out / "match.json").read_text())
    assert all(m["components"][k] is not None for k in m["components"])
    assert len(m["components_used"]) == 6
    assert set(m["joint_rms_deg"]) == {"front_mtp", "front_ankle", "front_knee", "front_hip",
                                       "back_hip", "front_shoulder", "bowling_shoulder",
                                       "bowling_elbow", "bowling_wrist"}
    # the built-in bowler against its twin's processed delivery: the whole twin change moves the
    # score by 0.05 pp (measured: start 0.601 %, the twin's own values 0.548 %; the full
    # 3000-evaluation match finds nothing better, docs/match.md), so 24 evaluations keep the start
    # (to round-off: the final run observes the full output)
    assert m["score_percent"] <= m["start_score_percent"] + 1e-9 and m["start_score_percent"] < 1.0
    # identifiability against all six components: 120 runs; the inert MTP stiffness never
    # identified; every interval inside its bounds; the per-sample residuals see more than the
    # four numbers of the targets (rank > 4)
    ident = m["identifiability"]
    assert ident["runs"] == 120 and ident["rank"] > 4
    assert not ident["parameters"]["passive.front_mtp_stiffness"]["identified"]
    for name, q in ident["parameters"].items():
        lo, hi = m["bounds"][name]
        assert lo - 1e-12 <= q["interval"][0] <= q["interval"][1] <= hi + 1e-12, name
        assert lo - 1e-12 <= q["noise_interval"][0] <= q["noise_interval"][1] <= hi + 1e-12, name
        assert q["identified"] == (not q.get("inert") and not q.get("failed_runs")
                                   and q["interval_fraction_of_range"] < ident["identified_fraction"]
                                   and ident["noise"]["within_threshold"])
    # the noise check: 4 replicates of the matched run at the folder's measured noise (the twin
    # is written without noise: the marker noise measured is the 300 Hz sampling's own, < 0.2 mm)
    noise = ident["noise"]
    assert noise["replicates"] == 4 and noise["failed_replicates"] == 0
    assert noise["measured_noise"][0]["markers_mm"] < 0.2 and len(noise["excess_squared_percent"]) == 4


def test_performance_of_another_bowler(tmp_path, twin_folder):
    other = tmp_path / "other"
    shutil.copytree(twin_folder, other)
    pj = other / "performance.json"
    d = json.loads(pj.read_text())
    d["source"]["bowler"] = "someone_else"
    pj.write_text(json.dumps(d))
    rc = main(["match", "--bowler", "felton2014", "--performance", str(other), "--out",
               str(tmp_path / "o"), "--evaluations", "2"])
    assert rc == 2 and not (tmp_path / "o").exists()


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory):
    """One ``dask scheduler`` and two ``dask worker`` processes on loopback (tests/dask_cluster.py)."""
    from dask_cluster import local_cluster

    with local_cluster(tmp_path_factory.mktemp("dask")) as address:
        yield address


@pytest.mark.timeout(600)
def test_dask_equals_local(tmp_path, scheduler):
    rc, local = _match(tmp_path, "local", "--seed", "5", "--no-identifiability")
    assert rc == 0
    out = tmp_path / "dask"
    rc = main(["match", "--bowler", "felton2014", "--targets", str(tmp_path / "other_targets.toml"), "--out", str(out),
               "--evaluations", "24", "--seed", "5", "--scheduler", scheduler, "--no-identifiability"])
    assert rc == 0
    a = json.loads((local / "match.json").read_text())
    b = json.loads((out / "match.json").read_text())
    assert a["parameters"] == b["parameters"] and a["score_percent"] == b["score_percent"]


def test_foot_penalties_keep_the_start_a_front_foot_contact(sim):
    """A 1 deg ankle offset (8.2.1) turns the foot about the toe into the ground: the run then
    starts with the heel loaded and over 25 N, and the match's FFC rows penalise it; the opposite
    offset starts clear (measured: 31 N over, heel 28 N)."""
    from fastbowl.scoring import read_targets

    t = matching_table(sim)
    f = MatchObjective(sim, t, read_targets(TARGETS))
    i = t.names.index("initial.front_ankle_angle")
    x = t.base_values(sim)
    x[i] = t.bounds[i][0]
    _, s = f.evaluate(x)
    assert s["penalties"]["ffc_vertical_force_excess_N"] > 10.0
    assert s["penalties"]["ffc_heel_force_N"] > 10.0 and s["penalties_incurred"]
    assert s["score_percent"] >= s["fit_percent"] + s["penalties"]["ffc_heel_force_N"]
    x[i] = t.bounds[i][1]
    _, s = f.evaluate(x)
    assert s["penalties"]["ffc_vertical_force_excess_N"] == 0.0
    assert s["penalties"]["ffc_heel_force_N"] == 0.0


def test_checkpoint_resume_equals_one_run(tmp_path):
    """A match stopped at 24 evaluations (inside its second CMA-ES generation) and resumed to 36 gives the
    result of one 36-evaluation run."""
    ck = tmp_path / "run.sqlite"
    rc, _ = _match(tmp_path, "a", "--checkpoint", str(ck), "--no-identifiability")  # 24 evaluations
    assert rc == 0
    targets = tmp_path / "other_targets.toml"
    common = ["match", "--bowler", "felton2014", "--targets", str(targets), "--workers", "1",
              "--no-identifiability"]
    assert main(common + ["--out", str(tmp_path / "b"), "--evaluations", "36", "--checkpoint",
                          str(ck), "--resume"]) == 0
    assert main(common + ["--out", str(tmp_path / "c"), "--evaluations", "36"]) == 0
    b = json.loads((tmp_path / "b" / "match.json").read_text())
    c = json.loads((tmp_path / "c" / "match.json").read_text())
    assert b["evaluations"] == c["evaluations"] == 36
    assert b["parameters"] == c["parameters"] and b["score_percent"] == c["score_percent"]
