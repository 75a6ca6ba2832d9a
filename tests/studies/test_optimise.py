"""fastbowl optimise: the technique study on a short budget improves on the matched run with no
penalties and repeats with its seed; study.json's keys; the strength and runup studies from a
configuration optimum; the written bowler reproduces the optimum; bad input."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from fastbowl.cli import main
from fastbowl.errors import InputError
from fastbowl.simulate.simulator import Simulator
from fastbowl.studies import optimisation as O

pytestmark = pytest.mark.timeout(900)

# --evaluations auto with a tiny ceiling: restarts of 16 evaluations each (a sixth of it)
SEARCH = dict(method="cmaes", seed=3, max_evaluations="auto", ceiling=96, workers=1,
              scheduler=None, checkpoint=None, resume=False)
FIXED = dict(SEARCH, max_evaluations=17, ceiling=None)
KEYS = ("study", "baseline_ball_speed_mps", "optimised_ball_speed_mps", "improvement_percent",
        "penalties_incurred", "constraint_violations", "evaluations", "seed", "method",
        "wall_time_s", "thesis", "technique")
FEATURES = ("front_knee_ffc_deg", "front_knee_min_deg", "front_knee_release_deg",
            "trunk_flexion_ffc_to_release_deg", "bowling_shoulder_ffc_deg",
            "peak_grf_horizontal_N", "peak_grf_vertical_N", "landing_distance_m")


@pytest.fixture(scope="module")
def technique(tmp_path_factory):
    d = tmp_path_factory.mktemp("opt")
    a = O.run_study("technique", d / "a", search=SEARCH, progress=False)
    b = O.run_study("technique", d / "b", search=SEARCH, progress=False)
    return d, a, b


def test_technique_auto_records_its_restarts_without_penalties(technique):
    d, a, _ = technique
    # (restarts of 16 evaluations find nothing better than the start: it is kept)
    assert a["optimised_ball_speed_mps"] >= a["baseline_ball_speed_mps"]
    assert a["penalties_incurred"] is False and a["constraint_violations"] == {}
    conv = a["convergence"]
    assert a["evaluations"] == sum(r["evaluations"] for r in conv["restarts"]) <= 96
    assert [r["evaluations"] for r in conv["restarts"]][:2] == [16, 16]
    assert conv["restarts"][0]["seed"] == SEARCH["seed"]
    assert isinstance(conv["converged"], bool) and "0.05" in conv["criterion"]
    assert conv["budget_curve"][-1][0] == a["evaluations"]
    # the curve is the best so far: never falls; its end is the best restart's optimum
    best = [b for _, b in conv["budget_curve"]]
    assert best == sorted(best)
    assert best[-1] == pytest.approx(max(r["optimum_mps"] for r in conv["restarts"]))
    assert a["parameters"] == 91
    on_disk = json.loads((d / "a" / "study.json").read_text())
    for k in KEYS:
        assert k in on_disk, k
    for k in ("baseline_ball_speed_mps", "optimised_ball_speed_mps", "improvement_percent"):
        assert k in on_disk["thesis"]
    for side in ("baseline", "optimum"):
        for f in FEATURES:
            assert math.isfinite(on_disk["technique"][side][f]), f
    # the release rule of 9.1 keeps the matched run's landing distance
    assert on_disk["technique"]["optimum"]["landing_distance_m"] == pytest.approx(
        on_disk["constraints"]["landing_distance_m"], abs=0.02)


def test_technique_repeats_with_its_seed(technique):
    _, a, b = technique
    assert a["optimised_ball_speed_mps"] == b["optimised_ball_speed_mps"]
    assert a["x"] == b["x"]
    assert a["convergence"] == b["convergence"]


def test_written_bowler_reproduces_the_optimum(technique):
    d, a, _ = technique
    r = Simulator(str(d / "a" / "bowler.toml"), "torque").run()
    assert r.summary["ball_release_speed_mps"] == pytest.approx(a["optimised_ball_speed_mps"],
                                                                 abs=1e-9)


def test_constraints_are_scored_not_crashes():
    """A run that breaks the caps or never releases gets the 9.2.1 / not-released penalties."""
    src = O.bowler_file_of("felton2014")
    sim = Simulator(str(src), "torque")
    cons = O.matched_constraints(sim)
    # 6.2.2: each wrist generator's levels capped at the matched profile's largest level
    from fastbowl.muscles.layout import ACTIONS

    act = sim._base["act"]
    for a, cap in cons.wrist_activation_caps.items():
        assert cap == max(act[ACTIONS.index(a), k] for k in (0, 1, 4))
    table = O.study_table("technique", cons)
    assert table.bounds[table.names.index("bowling_wrist_flexion.a1"), 1] == \
        cons.wrist_activation_caps["bowling_wrist_flexion"] < 1.0
    tight = O.Constraints(cons.landing_distance_m, cons.shoulder_peak_deg_s - 10.0,
                          cons.wrist_peak_deg_s, cons.wrist_activation_caps)
    table = O.study_table("technique", tight)
    obj, per, r = O.BallSpeedScore(sim, table, tight).evaluate(table.start(sim))
    assert per["bowling_shoulder_peak_angular_velocity_deg_s"] == pytest.approx(-10.0, abs=1e-6)
    assert obj == pytest.approx(r.summary["ball_release_speed_mps"] - 10.0, abs=1e-6)
    # the same run as the search sees it: the penalised score, and for the constraint-aware
    # search the ball speed and each row as a constraint g = |per_unit| (quantity - bound)
    tight_score = O.BallSpeedScore(sim, table, tight)
    f, comp = tight_score(table.start(sim))
    assert f == pytest.approx(-obj, abs=1e-9)
    assert comp["al_objective"] == pytest.approx(-r.summary["ball_release_speed_mps"], abs=1e-9)
    g = dict(zip((row.quantity for row in tight_score.rules), comp["al_constraints"]))
    assert g["bowling_shoulder_peak_angular_velocity_deg_s"] == pytest.approx(10.0, abs=1e-6)
    assert g["bowling_wrist_peak_angular_velocity_deg_s"] <= 1e-6   # on its cap (matched peak)
    assert g["not_released"] == 0.0
    # a run stopped (max_time 50 ms) before the ball is released
    short = Simulator(str(src), "torque", t_max=0.05)
    obj, per, r = O.BallSpeedScore(short, table, tight).evaluate(table.start(short))
    assert not r.summary["released"]
    assert per["not_released"] == O.NOT_RELEASED_MPS and obj <= O.NOT_RELEASED_MPS


def test_configuration_table_has_115_parameters():
    cons = O.Constraints(5.0, 1500.0, 1400.0, {"bowling_wrist_flexion": 0.74,
                                               "bowling_wrist_extension": 0.61})
    t = O.study_table("configuration", cons)
    assert len(t) == 115
    b = dict(zip(t.names, t.bounds.tolist()))
    assert b["bowling_wrist_flexion.a1"] == [0.0, 0.74]
    assert b["front_knee_flexion.a0"] == [0.25, 0.5]
    assert b["initial.front_shoulder_angle"] == pytest.approx([-math.radians(60), math.radians(60)])


def test_strength_and_runup_from_a_configuration_optimum(tmp_path):
    s = FIXED
    c = O.run_study("configuration", tmp_path / "c", search=s, progress=False)
    assert c["parameters"] == 115 and c["evaluations"] == 17
    st = O.run_study("strength", tmp_path / "s", search=s, from_dir=tmp_path / "c",
                     progress=False)
    # the baseline of the strength study is the configuration optimum at its own strength
    assert st["baseline_ball_speed_mps"] == pytest.approx(c["optimised_ball_speed_mps"], abs=1e-9)
    assert st["parameters"] == 91 and st["evaluations"] == 17
    assert "x1.05" in (tmp_path / "s" / "bowler.toml").read_text()
    ru = O.run_study("runup", tmp_path / "r", search=s, from_dir=tmp_path / "c",
                     speeds=(5.0, 6.0), plot=True, progress=False)
    assert [v["com_vx_mps"] for v in ru["speeds"]] == [5.0, 6.0]
    assert ru["optimum_com_vx_mps"] in (5.0, 6.0)
    assert ru["evaluations"] == 34
    best = max(ru["speeds"], key=lambda v: v["objective_mps"])
    assert ru["optimised_ball_speed_mps"] == best["ball_speed_mps"]
    r = Simulator(str(tmp_path / "r" / "bowler.toml"), "torque").run()
    assert r.summary["com_velocity_ffc_mps"][0] == pytest.approx(ru["optimum_com_vx_mps"], abs=1e-9)
    for f in ("figure_9_1_angles.png", "figure_9_4_grf.png", "figure_9_5_stick.png",
              "table_9_1.png", "figure_9_14_runup.png", "figure_9_15_runup_stick.png"):
        assert (tmp_path / "r" / f).stat().st_size > 1000, f


@pytest.mark.parametrize("argv, words", [
    (["optimise", "strength"], ["--from"]),
    (["optimise", "runup", "--speeds", "5,x"], ["--speeds"]),
    (["optimise", "runup", "--speeds", "5,5"], ["--speeds", "repeat"]),
    (["optimise", "technique", "--evaluations", "0"], ["--evaluations"]),
    (["optimise", "technique", "--ceiling", "3"], ["--ceiling"]),
    (["optimise", "technique", "--method", "ga", "--constraints", "penalties"], ["--constraints"]),
    (["optimise", "technique", "--bowler", "nosuch.toml"], ["nosuch.toml"]),
])
def test_bad_input(tmp_path, capsys, argv, words):
    out = tmp_path / "o"
    assert main(argv + ["--out", str(out)]) == 2
    err = capsys.readouterr().err
    for w in words:
        assert w in err
    assert not out.exists()


def test_from_must_be_a_configuration_study(tmp_path, capsys, technique):
    d, _, _ = technique
    assert main(["optimise", "strength", "--from", str(d / "a"), "--out", str(tmp_path / "o")]) == 2
    assert "configuration" in capsys.readouterr().err
    assert main(["optimise", "runup", "--from", str(tmp_path), "--out", str(tmp_path / "o")]) == 2
    assert "study.json" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_cli_default_method_is_the_studies():
    from fastbowl.cli import build_parser

    args = build_parser().parse_args(["optimise", "technique", "--out", "x"])
    assert args.method == O.DEFAULT_METHOD
    assert args.evaluations == O.AUTO == O.DEFAULT_EVALUATIONS["technique"]


def test_cli_help_states_the_default_budgets():
    from fastbowl.cli import build_parser

    sub = build_parser()._subparsers._group_actions[0].choices["optimise"]
    text = " ".join(sub.description.split())
    for study, n in O.CEILINGS.items():
        assert f"{study} {n}" in text


def test_fixed_budget_says_not_converged_in_the_last_line_history_and_report(tmp_path, capsys):
    """--evaluations N: one run, convergence not tested -- the command's last line, `fastbowl
    history` of the folder and the report all say the answer did not converge."""
    out = tmp_path / "t"
    assert main(["optimise", "technique", "--evaluations", "68", "--workers", "1", "--seed", "3",
                 "--out", str(out), "--checkpoint", str(tmp_path / "t.sqlite")]) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert last.startswith("converged: false (NOT converged") and "fixed budget" in last
    d = json.loads((out / "study.json").read_text())
    # the search improves on the matched run within the caps (measured on the built-in bowler,
    # augmented Lagrangian: 35.364 -> 35.383 m/s)
    assert d["optimised_ball_speed_mps"] > d["baseline_ball_speed_mps"] + 0.01
    assert d["penalties_incurred"] is False and d["evaluations"] == 68
    assert d["convergence"]["converged"] is False and len(d["convergence"]["restarts"]) == 1
    assert d["convergence"]["spread_mps"] is None
    assert main(["history", str(out)]) == 0
    text = capsys.readouterr().out
    assert text.strip().splitlines()[-1] == last
    assert main(["report", str(out), "--out", str(tmp_path / "r.html")]) == 0
    html = (tmp_path / "r.html").read_text()
    assert "NOT converged" in html and "fixed budget (--evaluations 68)" in html


def test_auto_checkpoint_history_and_bad_ceiling(tmp_path, capsys):
    ck = tmp_path / "a.sqlite"
    assert main(["optimise", "technique", "--ceiling", "24", "--workers", "1", "--out",
                 str(tmp_path / "a"), "--checkpoint", str(ck)]) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    # restarts of 24 // 4 = 6 evaluations: two to four of them
    assert last.startswith("converged: ") and any(f"{k} restarts" in last for k in (2, 3, 4))
    assert (tmp_path / "a-r1.sqlite").exists() and (tmp_path / "a-convergence.json").exists()
    assert main(["history", str(ck)]) == 0   # the restarts of the checkpoint
    assert capsys.readouterr().out.strip().splitlines()[-1] == last
    assert main(["optimise", "technique", "--evaluations", "17", "--ceiling", "100",
                 "--out", str(tmp_path / "b")]) == 2
    assert "--ceiling" in capsys.readouterr().err and not (tmp_path / "b").exists()


def test_runup_speeds_continue_from_the_nearest_optimum(tmp_path):
    """Each run-up speed starts from the optimum of the speed nearest it already searched (the
    starting bowler at its own COM speed first), so the speeds far from the start do not begin
    from activations tuned to another run-up."""
    s = FIXED
    O.run_study("configuration", tmp_path / "c", search=s, progress=False)
    vx0 = Simulator(str(tmp_path / "c" / "bowler.toml"), "torque").bowler["initial"]["com_velocity"][0]
    speeds = (round(vx0 - 0.3, 2), round(vx0 + 0.2, 2), round(vx0 + 0.7, 2))
    ru = O.run_study("runup", tmp_path / "r", search=s, from_dir=tmp_path / "c", speeds=speeds,
                     progress=False)
    got = {v["com_vx_mps"]: v["started_from_com_vx_mps"] for v in ru["convergence"]["speeds"]}
    assert got[speeds[0]] == pytest.approx(vx0) and got[speeds[1]] == pytest.approx(vx0)
    assert got[speeds[2]] == speeds[1]
    assert [v["com_vx_mps"] for v in ru["speeds"]] == list(speeds)


def test_study_score_scores_the_written_optimum(technique):
    """O.study_score(folder): the study's own score and table on its written optimum (what
    bench/refine.py and bench/cap_kinks.py start from) -- scoring its start gives the reported
    ball speed and no penalty."""
    d, a, _ = technique
    score, table = O.study_score(d / "a")
    assert len(table) == a["parameters"]
    f, comp = score(table.start(score.sim))
    assert comp["ball_speed_mps"] == pytest.approx(a["optimised_ball_speed_mps"], abs=1e-9)
    assert comp["penalty_mps"] == 0.0 and -f == pytest.approx(comp["ball_speed_mps"], abs=1e-9)
