"""Fixtures of the corruption table: one small valid file of each input kind the commands read."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(TESTS / "performance"))  # kinematic_trial
sys.path.insert(0, str(TESTS / "subject"))      # synthetic


@pytest.fixture(scope="session")
def good(tmp_path_factory) -> Path:
    """A folder holding a valid file (or folder) of each kind: bowler.toml, targets.toml,
    trial.c3d, perf/ (``fastbowl process`` of trial.c3d), measurements.txt, dynamometer.csv,
    torques.csv, activations.toml, bounds.toml, markers.toml, fit.json, sec.json, inertia.toml,
    and an output folder of each kind the report reads (out/run, out/match, ...)."""
    from kinematic_trial import kinematic_result
    from synthetic import make_data, write_csv

    from fastbowl.bowler import builtin_path
    from fastbowl.cli import main
    from fastbowl.performance.synth import write_synthetic_c3d

    d = tmp_path_factory.mktemp("good")
    shutil.copy(builtin_path("felton2014"), d / "bowler.toml")
    src = Path(__file__).resolve().parents[2] / "src" / "fastbowl" / "studies" / "data"
    shutil.copy(src / "felton2014_trial1_targets.toml", d / "targets.toml")
    write_synthetic_c3d(str(d / "trial.c3d"), kinematic_result(), noise_mm=0.5, force_noise_n=5.0, seed=7)
    assert main(["process", str(d / "trial.c3d"), "--bowler", "felton2014", "--out", str(d / "perf")]) == 0
    shutil.copy(TESTS / "data" / "yeadon" / "male1.txt", d / "measurements.txt")
    rows, _ = make_data("knee_extension", seed=1)
    write_csv(d / "dynamometer.csv", rows)
    (d / "torques.csv").write_text("time,front_knee\n0.0,10.0\n0.1,20.0\n0.3,0.0\n")
    (d / "activations.toml").write_text(
        "[activations.front_knee_extension]\n"
        "a0 = 0.3\na1 = 0.9\nts1 = 0.0\ntr1 = 0.05\na2 = 0.5\nts2 = 0.05\ntr2 = 0.05\n")
    (d / "bounds.toml").write_text("[bounds]\n\"activation.front_knee_extension.a0\" = [0.2, 0.5]\n")
    (d / "markers.toml").write_text("[points]\nfront_toe = [\"LTOE\"]\n")
    for kind in ("determine", "match", "technique"):
        shutil.copytree(TESTS / "report" / "fixtures" / kind, d / "out" / kind)
    shutil.copy(builtin_path("felton2014"), d / "out" / "technique" / "bowler.toml")  # for --from
    assert main(["simulate", "--bowler", "felton2014", "--mode", "angle", "--out", str(d / "out" / "run")]) == 0
    return d
