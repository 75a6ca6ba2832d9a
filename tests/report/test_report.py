"""`fastbowl report`: what the page contains, that it is self-contained, and bad input.

The determine/match/optimise folders are hand-written fixtures of the keys their issues document
(issues 12-14); the simulate folder is a real run (conftest.torque_run).
"""

import json
import re
from html.parser import HTMLParser

import numpy as np
import pytest

from fastbowl.cli import main
from fastbowl.report.anim import FRAME_DT, animation_data
from fastbowl.report.folders import read_folder, sha256
from fastbowl.report.html import build_report, write_report


class Tags(HTMLParser):
    """Every start tag with its attributes, and the page's text."""

    def __init__(self, text):
        super().__init__()
        self.tags, self.text = [], []
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))

    def handle_data(self, data):
        self.text.append(data)


def report(tmp_path, *folders, name="r.html"):
    out = tmp_path / name
    assert main(["report", *map(str, folders), "--out", str(out)]) == 0
    return out.read_text()


def test_self_contained(full_report):
    text = full_report.read_text()
    page = Tags(text)
    for tag, attrs in page.tags:
        assert tag not in ("link", "iframe", "object", "embed"), tag
        for key in ("src", "href", "data", "poster", "srcset"):
            v = attrs.get(key)
            if v is not None:   # only inline data and in-page anchors
                assert v.startswith("data:") or v.startswith("#"), (tag, key, v[:60])
        if tag == "script":
            assert "src" not in attrs
    assert not re.search(r"url\(|@import|https?://", text), "a reference that leaves the file"


def test_simulate_section(full_report, torque_run):
    text = full_report.read_text()
    s = json.loads((torque_run / "summary.json").read_text())
    body = " ".join(Tags(text).text)
    assert f"{s['ball_release_speed_mps']:.2f}" in body
    assert "35.3" in body and "Section 9.2" in body             # thesis trial 1 beside it
    assert "(2.99, 0.50)" in body and "Table 5.4" in body
    names = [a.get("data-name") for t, a in Tags(text).tags if "fb-figure" in a.get("class", "")]
    assert names == ["filmstrip", "joint angles", "joint torques", "ground reaction", "activations",
                     "animation anim0", "runup curve"]
    # units on every summary figure caption
    for cap in re.findall(r"<figcaption>(.*?)</figcaption>", text):
        assert re.search(r"\b(ms|m|N|Nm|deg)\b", cap), cap
    assert "not recorded" in body                                 # seed, command line: not in a run folder


def test_animation_frames_are_the_run(torque_run):
    f = read_folder(torque_run)
    d = animation_data([f.series], ["run"])
    run = d["runs"][0]
    pts = np.loadtxt(torque_run / "points.csv", delimiter=",", skiprows=1)
    header = (torque_run / "points.csv").read_text().splitlines()[0].split(",")
    t, bx, by = pts[:, 0], pts[:, header.index("ball_x")], pts[:, header.index("ball_y")]
    release = f.summary["release_time_s"]
    step = int(round(FRAME_DT / (t[1] - t[0])))
    expect = np.arange(0, np.searchsorted(t, release + 1e-12), step)
    assert run["t_ms"] == pytest.approx(1000 * t[expect], abs=0.05)
    assert np.array(run["pts"]["ball"]) == pytest.approx(np.rint(1000 * np.c_[bx, by][expect]), abs=0.5)
    assert {n for line in d["lines"] for n in line} <= set(run["pts"])


def test_score_tables_beside_the_thesis(tmp_path, fixture_folders):
    text = report(tmp_path, *fixture_folders.values())
    body = " ".join(Tags(text).text)
    # Table 7.2 / 7.4: the thesis's combined and evaluation scores beside fastbowl's
    assert "5.9 thesis 6.5" in text.replace('<span class="thesis">', "thesis ").replace("</span>", "")
    assert "6.2 thesis 6.7" in text.replace('<span class="thesis">', "thesis ").replace("</span>", "")
    assert "Table 7.2" in body and "Table 7.4" in body
    # Table 8.3: overall 3.99, a null component is 'not computed'
    assert "3.99" in body and "Table 8.3" in body and "not computed" in body
    # chapter 9: technique 35.3 -> 38.8 (+9.8 %), run-up optimum 6.0 (+0.4 %)
    plain = re.sub(r"<[^>]+>", " ", text.replace('<span class="thesis">', " thesis "))
    plain = re.sub(r"\s+", " ", plain)
    assert "35.22 thesis 35.3" in plain and "37.90 thesis 38.8" in plain and "7.6 thesis 9.8" in plain
    assert "6.00 thesis 6.0" in plain and "0.7 thesis 0.4" in plain
    # the match incurred a penalty: shown as such
    assert "front_knee_beyond_range_deg" in body and "0.4000" in body
    # run-up curve drawn from study.json's speeds
    assert 'data-name="runup curve"' in text


def test_null_keys_render(tmp_path):
    """Every documented key null: the renderer says 'not recorded' / 'not computed', no crash."""
    nulls = {
        "determine.json": dict.fromkeys(["score_percent", "trials", "evaluation", "parameters", "bounds",
                                         "penalties_incurred", "evaluations", "seed", "method"]),
        "match.json": dict.fromkeys(["score_percent", "components", "joint_rms_deg", "penalties",
                                     "penalties_incurred", "ball_release_speed_mps",
                                     "ball_release_velocity_mps", "landing_distance_m", "parameters",
                                     "bounds", "evaluations", "seed", "method"]),
        "study.json": dict.fromkeys(["study", "baseline_ball_speed_mps", "optimised_ball_speed_mps",
                                     "improvement_percent", "penalties_incurred", "constraint_violations",
                                     "evaluations", "seed", "method", "wall_time_s", "thesis",
                                     "technique", "speeds", "optimum_com_vx_mps", "convergence"]),
    }
    folders = []
    for name, data in nulls.items():
        d = tmp_path / name.split(".")[0]
        d.mkdir()
        (d / name).write_text(json.dumps(data))
        folders.append(d)
    text = report(tmp_path, *folders)
    assert text.count("not recorded") >= 20 and "not computed" in text


def test_provenance(tmp_path, fixture_folders, copy_of):
    folder = copy_of(fixture_folders["match"], "m")
    (folder / "bowler.toml").write_text("[meta]\nname = 'x'\n")
    text = report(tmp_path, folder)
    assert sha256(folder / "bowler.toml") in text
    assert "fastbowl match --bowler felton2014 --targets trial1.toml" in text
    assert "612.40" in text                                        # wall time (s)
    assert re.search(r"seed</td><td>7<", text)


def test_provenance_table_of_a_run(tmp_path, torque_run, copy_of):
    """A run folder's summary.json ``provenance`` (what `fastbowl simulate` writes) is shown:
    versions, platform, each input file with its hash, the command line and the date."""
    from fastbowl.bowler import builtin_path
    from fastbowl.provenance import provenance

    run = copy_of(torque_run, "run")
    s = json.loads((run / "summary.json").read_text())
    s["provenance"] = provenance({"bowler": "felton2014"}, argv=["simulate", "--out", "run"])
    (run / "summary.json").write_text(json.dumps(s))
    text = report(tmp_path, run)
    p = s["provenance"]
    assert sha256(builtin_path("felton2014")) in text
    assert f"numba {p['versions']['numba']}" in text and p["platform"]["machine"] in text
    assert "fastbowl simulate --out run" in text and p["date_utc"] in text
    assert "other keys recorded" not in text or "provenance</td>" not in text


def test_several_folders_compared(tmp_path, torque_run, copy_of):
    other = copy_of(torque_run, "optimum")
    text = report(tmp_path, torque_run, other)
    assert 'id="comparison"' in text
    names = re.findall(r'data-name="([^"]+)"', text)
    assert names[:3] == ["compare joint angles", "compare grf", "animation anim-compare"]
    assert text.index(">torque &mdash;") < text.index(">optimum &mdash;")   # folders in the order given


@pytest.mark.parametrize("damage, missing", [
    ("grf.csv", "grf.csv"),
    ("points.csv", "points.csv"),
])
def test_incomplete_simulate_folder(tmp_path, torque_run, copy_of, capsys, damage, missing):
    bad = copy_of(torque_run, "bad")
    (bad / damage).unlink()
    out = tmp_path / "r.html"
    assert main(["report", str(torque_run), str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and missing in err
    assert not out.exists() and not list(tmp_path.glob(".r.html*"))


def test_bad_folders(tmp_path, capsys):
    out = tmp_path / "r.html"
    out.write_text("old report")
    (tmp_path / "empty").mkdir()
    (tmp_path / "broken").mkdir()
    (tmp_path / "broken" / "match.json").write_text("{not json")
    (tmp_path / "file").write_text("x")
    (tmp_path / "nosummary").mkdir()
    (tmp_path / "nosummary" / "summary.json").write_text('{"something": 1}')
    cases = {"empty": "not a fastbowl output folder", "broken": "not valid JSON",
             "file": "not a folder", "missing": "no such folder", "nosummary": "mode"}
    for name, reason in cases.items():
        assert main(["report", str(tmp_path / name), "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert str(tmp_path / name) in err and reason in err, err
        assert out.read_text() == "old report"                   # nothing replaced


def test_malformed_series(tmp_path, torque_run, copy_of):
    bad = copy_of(torque_run, "bad")
    (bad / "joint_angles.csv").write_text("time,front_knee\n0,abc\n")
    from fastbowl.errors import InputError

    with pytest.raises(InputError, match="joint_angles.csv"):
        write_report([bad], tmp_path / "r.html")
    assert not (tmp_path / "r.html").exists()


def test_same_folders_same_page(fixture_folders):
    """The page depends only on the folders (its own date line aside)."""
    f = [read_folder(p) for p in fixture_folders.values()]
    a, b = build_report(f), build_report(f)
    strip = lambda s: re.sub(r"on \d{4}-\d\d-\d\d \d\d:\d\d UTC", "", s)
    assert strip(a) == strip(b)


def test_wrong_types_render(tmp_path):
    """Keys of an unexpected type are shown as recorded (or not recorded), never a crash."""
    cases = {"determine.json": {"trials": {"a": 1}, "evaluation": 3, "parameters": [1, 2],
                                "bounds": "x", "score_percent": "high"},
             "match.json": {"components": [1], "joint_rms_deg": 2, "penalties": [1, 2]},
             "study.json": {"study": 5, "speeds": {"a": 1}, "technique": [1, 2], "thesis": [1],
                            "constraint_violations": [{"x": 1}],
                            "convergence": {"restarts": "x", "budget_curve": [1, [2], [3, "a"]],
                                            "converged": "maybe", "spread_mps": "wide"}}}
    folders = []
    for name, data in cases.items():
        d = tmp_path / name.split(".")[0]
        d.mkdir()
        (d / name).write_text(json.dumps(data))
        folders.append(d)
    text = report(tmp_path, *folders)
    assert "high" in text and "not computed" in text


def test_out_is_a_folder(tmp_path, fixture_folders, capsys):
    assert main(["report", str(fixture_folders["match"]), "--out", str(tmp_path)]) == 2
    assert "--out is a folder" in capsys.readouterr().err


def test_records_its_own_command(full_report, torque_run):
    assert f"command <code>fastbowl report {torque_run} " in full_report.read_text()


def test_question_folder_is_reported_as_a_question(tmp_path):
    """A `fastbowl study` folder (study.json with a `question` key) is its own kind: its
    answer, inputs and figures, not the chapter-9 table (a hand-written fixture of the keys
    docs/beyond-the-thesis.md documents)."""
    d = tmp_path / "ic"
    d.mkdir()
    (d / "study.json").write_text(json.dumps({
        "question": "initial-conditions", "headline": "ball speed 35.1 +- 1.3 m/s",
        "release_rule": "landing_distance", "landing_distance_m": 12.43, "runs": 3, "samples": 1,
        "seed": 1, "wall_time_s": 2.0, "results": {"sample": {"n": 1}},
        "inputs": [{"name": "com_vx", "unit": "m/s", "half_range": 0.1,
                    "distribution": "uniform [-half_range, +half_range]"}]}))
    assert read_folder(d).kind == "question"
    text = report(tmp_path, d)
    assert "ball speed 35.1 +- 1.3 m/s" in text and "section 10.3" in text
    assert "(half-range 0.1)" in text
    assert "chapter 9 (Figures 9.1" not in text
