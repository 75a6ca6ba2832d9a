"""``fastbowl build-bowler``: the whole subject-specific pipeline on sample inputs, checked by the
simulator's bowler loader (fastbowl.bowler.validate) and the torque model's packer."""

import json
import tomllib

import pytest

from conftest import YEADON, run_cli
from synthetic import make_data, write_csv


@pytest.fixture(scope="module")
def pipeline(tmp_path_factory):
    d = tmp_path_factory.mktemp("pipe")
    assert run_cli(["inertia", YEADON / "male1.txt", "--mass", "72", "--body-fat", "9",
                    "--bowling-arm", "left", "--front-leg", "right", "--out", d / "inertia.toml"])[0] == 0
    rows, _ = make_data("hip_extension", seed=3, samples=10)
    write_csv(d / "hip.csv", rows)
    rc, _, err = run_cli(["fit-strength", d / "hip.csv", "--action", "hip_extension", "--out", d / "hip.json",
                          "--evaluations", 1500])
    assert rc == 0, err
    rc, _, err = run_cli(["sec-stiffness", "--height", "1.80", "--fit", f"hip_extension={d / 'hip.json'}",
                          "--actions", "hip_extension", "--out", d / "sec.json"])
    assert rc == 0, err
    rc, out, err = run_cli(["build-bowler", "--inertia", d / "inertia.toml", "--fit", f"hip_extension={d / 'hip.json'}",
                            "--sec", d / "sec.json", "--name", "male1", "--out", d / "bowler.toml"])
    assert rc == 0, err
    return d, tomllib.loads((d / "bowler.toml").read_text())


def test_bowler_is_complete_and_accepted_by_the_loader(pipeline):
    d, bowler = pipeline
    from fastbowl.bowler import load_bowler

    load_bowler(d / "bowler.toml")  # raises on any format error
    assert bowler["meta"]["name"] == "male1"
    assert bowler["meta"]["bowling_arm"] == "left" and bowler["meta"]["front_leg"] == "right"


def test_measured_values_replace_thesis_values_and_sources_say_so(pipeline):
    d, bowler = pipeline
    frag = tomllib.loads((d / "inertia.toml").read_text())
    assert bowler["segments"] == frag["segments"] and bowler["wobbling"] == frag["wobbling"]
    fit = json.loads((d / "hip.json").read_text())
    sec = json.loads((d / "sec.json").read_text())["actions"]["hip_extension"]
    for g in ("front_hip_extension", "back_hip_extension"):  # bilateral symmetry
        row = bowler["torque"]["generators"][g]
        assert row["T0"] == fit["T0"] and row["theta_opt"] == fit["theta_opt"]
        assert row["sec_stiffness"] == sec["k_sec_nm_rad"]
        assert "fitted by fastbowl fit-strength" in row["source"]
    knee = bowler["torque"]["generators"]["front_knee_flexion"]
    assert knee["T0"] == 188.0 and "copied from the built-in bowler felton2014" in knee["source"]
    assert "copied from the built-in bowler felton2014" in bowler["ball"]["source"]
    assert "copied" in bowler["torque"]["activations"]["front_knee_flexion"]["source"]


@pytest.mark.parametrize("args,words", [
    (["--fit", "elbow_flexion={hip}"], "unknown joint action"),
    (["--fit", "hip_extension={bad}"], "T0"),
    (["--inertia", "{bad_toml}"], "segments"),
    (["--base", "nosuchbowler"], "no built-in bowler"),
])
def test_bad_inputs(pipeline, tmp_path, args, words):
    d, _ = pipeline
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"T0": "strong"}))
    bad_toml = tmp_path / "bad.toml"
    bad_toml.write_text("[meta]\nname = 'x'\n")
    args = [a.format(hip=d / "hip.json", bad=bad, bad_toml=bad_toml) for a in args]
    out = tmp_path / "b.toml"
    rc, _, err = run_cli(["build-bowler", *args, "--out", out])
    assert rc == 2 and words in err and not out.exists()


def test_a_fit_outside_the_torque_model_rules_is_rejected(pipeline, tmp_path):
    # The assembled file goes through the torque model's checks before anything is written.
    d, _ = pipeline
    fit = json.loads((d / "hip.json").read_text())
    fit["Tmax"] = fit["T0"] * 0.5
    bad = tmp_path / "fit.json"
    bad.write_text(json.dumps(fit))
    out = tmp_path / "b.toml"
    rc, _, err = run_cli(["build-bowler", "--fit", f"hip_extension={bad}", "--out", out])
    assert rc == 2 and "Tmax" in err and not out.exists()
