"""`fastbowl determine` (chapter 7) on small synthetic trials: the search improves on its start,
the outputs have the issue's keys, the same seed repeats, a killed run resumes to the same
result, and bad input fails naming the folder and key with nothing written. The full twin
experiment is tools/twin_determine.py (figures: docs/determine.md)."""

from __future__ import annotations

import csv
import json
import shutil
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from fastbowl.cli import main
from fastbowl.provenance import without_volatile

pytestmark = pytest.mark.timeout(600)

EVALS = "30"


@pytest.fixture(scope="module")
def folders(tmp_path_factory):
    """Three performance folders of an angle-driven delivery of the built-in bowler with stiffer
    front-foot springs and softer wobbling masses (so its own values, the search's start, are
    off), each with its own marker and force noise (1 mm, 5 N; seeds 1-3)."""
    import tomlkit

    from fastbowl.bowler import builtin_path, load_bowler
    from fastbowl.performance.folder import write_folder
    from fastbowl.performance.pipeline import process_trial
    from fastbowl.performance.synth import write_synthetic_c3d
    from fastbowl.simulate import simulate

    d = tmp_path_factory.mktemp("determine")
    doc = tomlkit.parse(builtin_path("felton2014").read_text())
    for pt in ("toe", "mtp", "heel"):
        doc["contact"]["front"][pt]["vertical_stiffness"] *= 1.3
        doc["contact"]["front"][pt]["horizontal_damping"] *= 0.7
    for seg in ("front_shank", "front_thigh", "trunk", "back_thigh", "back_shank"):
        doc["wobbling"][seg]["stiffness"] *= 0.75
    (d / "true.toml").write_text(tomlkit.dumps(doc))
    res = simulate(str(d / "true.toml"), mode="angle", output_dt=1 / 1500, after_release_s=0.05)
    bowler = load_bowler("felton2014").data
    out = []
    for k in (1, 2, 3):
        c3d = d / f"t{k}.c3d"
        write_synthetic_c3d(str(c3d), res, noise_mm=1.0, force_noise_n=5.0, seed=k)
        out.append(Path(write_folder(str(d / f"p{k}"), process_trial(str(c3d), bowler), "felton2014")))
    return out


def _args(folders, out, *extra):
    return ["determine", "--bowler", "felton2014", "--trials", str(folders[0]), str(folders[1]),
            "--evaluate", str(folders[2]), "--out", str(out), "--evaluations", EVALS, "--seed", "3",
            "--workers", "1", *extra]


@pytest.fixture(scope="module")
def run_a(folders, tmp_path_factory):
    out = tmp_path_factory.mktemp("a") / "out"
    assert main(_args(folders, out)) == 0
    return out


def _doc(out):
    """determine.json less what differs from one run to the next (wall time; provenance's date
    and command line)."""
    d = without_volatile(json.loads((out / "determine.json").read_text()))
    d.pop("wall_s")
    return d


def test_outputs_and_score_falls(run_a):
    d = _doc(run_a)
    for k in ("score_percent", "trials", "evaluation", "parameters", "bounds", "penalties_incurred",
              "evaluations", "seed", "method"):
        assert k in d
    assert d["score_percent"] < d["start_score_percent"]
    assert d["evaluations"] == int(EVALS) and d["seed"] == 3 and d["method"] == "cmaes"
    assert len(d["parameters"]) == 22 + 2 * 4 and set(d["bounds"]) == set(d["parameters"])
    for t in d["trials"] + [d["evaluation"]]:
        for k in ("trial", "S1_force_percent", "S2_com_percent", "S3_trunk_deg", "S4_ball_percent",
                  "score_percent", "penalties"):
            assert k in t
    assert [t["trial"] for t in d["trials"]] == [1, 2] and d["evaluation"]["trial"] == 3
    assert d["evaluation"]["score_percent"] <= d["evaluation"]["start_score_percent"]
    for name, v in d["parameters"].items():
        lo, hi = d["bounds"][name]
        assert lo <= v <= hi
    # P is the mean of the trials' scores (eq 7.1)
    assert d["score_percent"] == pytest.approx(sum(t["score_percent"] for t in d["trials"]) / 2, rel=1e-12)
    # identifiability: every parameter's profile interval inside its bounds, 31 runs
    ident = d["identifiability"]
    assert ident["runs"] == len(d["parameters"]) + 1 and set(ident["parameters"]) == set(d["parameters"])
    for name, q in ident["parameters"].items():
        lo, hi = d["bounds"][name]
        assert lo - 1e-12 <= q["interval"][0] <= q["interval"][1] <= hi + 1e-12, name
        assert isinstance(q["identified"], bool)
        # identified: the 0.1-pp interval narrow and the noise moving the score by no more
        # than 0.1 pp (the noise interval inside it)
        assert q["identified"] == (q["interval_fraction_of_range"] < ident["identified_fraction"]
                                   and ident["noise"]["within_threshold"])
        assert q["noise_interval"][0] <= q["value"] <= q["noise_interval"][1]
        assert q["determined_within_noise"] == (q["noise_interval_fraction_of_range"]
                                                < ident["identified_fraction"])
    noise = ident["noise"]
    assert noise["replicates"] + noise["failed_replicates"] == 4 and noise["replicates"] >= 1
    for lv in noise["measured_noise"]:   # the trials' own noise, measured (synth: 1 mm, 5 N)
        assert 0.5 < lv["markers_mm"] < 2.0 and 2.0 < lv["force_N"] < 10.0, lv
    assert ident["identified"] == [n for n, q in ident["parameters"].items() if q["identified"]]
    for pair in ident["correlated_pairs"]:
        assert abs(pair["r"]) > 0.9


def test_bowler_written_with_the_values(run_a):
    from fastbowl.bowler import load_bowler

    d = _doc(run_a)
    b = load_bowler(str(run_a / "bowler.toml"))
    p = d["parameters"]
    assert b["contact"]["front"]["toe"]["vertical_stiffness"] == pytest.approx(p["front_toe_vertical_stiffness"])
    assert b["contact"]["front"]["heel"]["natural_length"] == pytest.approx(p["front_heel_natural_length"])
    assert b["wobbling"]["back_thigh"]["damping"] == pytest.approx(p["wobbling_thigh_damping"])
    assert b["ball"]["distance_from_wrist"] == pytest.approx(p["ball_distance_from_wrist"])
    assert "fastbowl determine" in b["contact"]["front"]["toe"]["source"]
    text = (run_a / "bowler.toml").read_text()
    assert "# ---- ball release" in text  # comments kept


def test_same_seed_same_result(folders, run_a, tmp_path):
    out = tmp_path / "b"
    assert main(_args(folders, out)) == 0
    assert _doc(out) == _doc(run_a)


def _steps(path):
    try:
        con = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=1.0)
        try:
            return con.execute("SELECT count(*) FROM steps").fetchone()[0]
        finally:
            con.close()
    except sqlite3.Error:
        return 0


def test_sigkill_then_resume_gives_the_same_result(folders, run_a, tmp_path):
    ck = tmp_path / "run.sqlite"
    args = _args(folders, tmp_path / "killed", "--checkpoint", str(ck))
    proc = subprocess.Popen([sys.executable, "-m", "fastbowl.cli", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    t_end = time.monotonic() + 120
    while _steps(ck) < 1:
        assert proc.poll() is None, proc.stderr.read().decode()
        assert time.monotonic() < t_end
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait(30)
    assert not (tmp_path / "killed").exists()
    assert main(_args(folders, tmp_path / "killed", "--checkpoint", str(ck), "--resume")) == 0
    assert _doc(tmp_path / "killed") == _doc(run_a)


def _copy(src, dst):
    shutil.copytree(src, dst)
    return dst


def _fails(folders, tmp_path, capsys, trials, key_words):
    out = tmp_path / "out"
    args = ["determine", "--bowler", "felton2014", "--trials", *map(str, trials), "--out", str(out),
            "--evaluations", "4", "--workers", "1"]
    assert main(args) == 2
    err = capsys.readouterr().err
    for w in key_words:
        assert w in err, err
    assert not out.exists() and not [p for p in tmp_path.iterdir() if p.name.startswith(".out")]


def test_missing_folder(folders, tmp_path, capsys):
    _fails(folders, tmp_path, capsys, [folders[0], tmp_path / "nowhere"], ["nowhere"])


def test_malformed_folder(folders, tmp_path, capsys):
    bad = _copy(folders[1], tmp_path / "bad")
    (bad / "performance.json").write_text("{not json")
    _fails(folders, tmp_path, capsys, [folders[0], bad], ["bad", "malformed"])


def test_trials_from_different_bowlers(folders, tmp_path, capsys):
    other = _copy(folders[1], tmp_path / "other")
    perf = json.loads((other / "performance.json").read_text())
    perf["mass_kg"] = perf["mass_kg"] + 5.0
    (other / "performance.json").write_text(json.dumps(perf))
    _fails(folders, tmp_path, capsys, [folders[0], other], ["other", "mass_kg", "different bowlers"])
    perf["mass_kg"] -= 5.0
    perf["source"]["bowler"] = "someone_else"
    (other / "performance.json").write_text(json.dumps(perf))
    _fails(folders, tmp_path, capsys, [folders[0], other], ["other", "source.bowler"])


def test_empty_natural_length_window(folders, tmp_path, capsys):
    """The toe marker never lower after contact than before it: its window is empty."""
    flat = _copy(folders[1], tmp_path / "flat")
    rows = list(csv.reader((flat / "markers.csv").open()))
    col = rows[0].index("front_toe_y")
    for r in rows[1:]:
        r[col] = "0.5"
    with (flat / "markers.csv").open("w", newline="") as fh:
        csv.writer(fh).writerows(rows)
    _fails(folders, tmp_path, capsys, [folders[0], flat], ["markers.csv", "front_toe_y", "empty"])


def test_parameter_table_of_section_7_2(folders):
    """22 common + 4 per trial; the printed bounds; thigh and shank shared by both legs; the
    recording-based windows computed by hand from markers.csv / angles.csv."""
    import numpy as np

    from fastbowl.performance.folder import read_folder
    from fastbowl.studies.determination import parameter_table, read_trials

    trials = read_trials(folders[:2])
    tab = parameter_table(trials, 0.196)
    assert len(tab) == 22 + 2 * 4
    b = tab.bounds_dict()
    assert b["front_mtp_vertical_stiffness"] == [0.0, 1.0e5]
    assert b["front_heel_horizontal_damping"] == [0.0, 1.0]
    assert b["wobbling_trunk_damping"] == [0.0, 3000.0]
    thigh = {p.name: p for p in tab}["wobbling_thigh_stiffness"]
    assert sorted(thigh.indices) == [(2, 0), (3, 0), (8, 0), (9, 0)]
    lows, highs, dmin = [], [], []
    for f in folders[:2]:
        m = read_folder(f)["markers"]
        t_rel = json.loads((f / "performance.json").read_text())["instants"]["release_time_s"]
        t, y = np.asarray(m["time"]), np.asarray(m["front_toe_y"])
        on = (t >= 0) & (t <= t_rel)
        lows.append(y[on].min())
        highs.append(np.interp(-0.01, t, y))
        dmin.append(np.hypot(np.asarray(m["ball_x"]) - m["bowling_wrist_x"],
                             np.asarray(m["ball_y"]) - m["bowling_wrist_y"])[on].min())
    assert b["front_toe_natural_length"] == pytest.approx([max(lows), min(highs)], abs=1e-12)
    assert b["ball_distance_from_wrist"] == pytest.approx([min(dmin), 0.196], abs=1e-12)
    perf = json.loads((folders[0] / "performance.json").read_text())
    a = read_folder(folders[0])["angles"]
    win = [np.interp(perf["instants"][k], a["time"], a["bowling_shoulder"])
           for k in ("release_window_start_time_s", "release_detected_time_s")]
    assert b["trial1_release_shoulder_angle"] == pytest.approx(win, abs=1e-12)
    assert b["trial2_com_vy_offset"] == [-0.1, 0.1] and b["trial2_trunk_angular_velocity_offset"] == [-1.0, 1.0]
