"""The angle-driven model driven by a recorded delivery: simulate -> synthetic C3D -> process ->
simulate --performance reproduces the first simulation (end to end through the file formats)."""

import json

import pytest

from fastbowl.cli import main


def test_simulate_driven_by_processed_trial_reproduces_the_delivery(tmp_path, capsys):
    c3d = tmp_path / "trial.c3d"
    assert main(["synth", "--bowler", "felton2014", "--out", str(c3d), "--noise-mm", "0.5",
                 "--force-noise-N", "5", "--seed", "3"]) == 0
    perf = tmp_path / "perf"
    assert main(["process", str(c3d), "--bowler", "felton2014", "--out", str(perf)]) == 0
    orig = tmp_path / "orig"
    assert main(["simulate", "--mode", "angle", "--out", str(orig)]) == 0
    again = tmp_path / "again"
    assert main(["simulate", "--mode", "angle", "--performance", str(perf), "--out", str(again)]) == 0
    capsys.readouterr()
    a = json.loads((orig / "summary.json").read_text())
    b = json.loads((again / "summary.json").read_text())
    p = json.loads((perf / "performance.json").read_text())
    assert b["released"]
    # release at the start of the recorded release window (section 7.2.2.2), which is within one
    # 300 Hz frame of the first simulation's release
    assert b["release_time_s"] == pytest.approx(p["instants"]["release_window_start_time_s"], abs=1e-6)
    assert b["release_time_s"] == pytest.approx(a["release_time_s"], abs=1 / 300)
    # same delivery: ball speed within 5%, COM velocity at release within 0.15 m/s per component
    # (the re-simulation starts from measured initial conditions and smoothed, noisy angles)
    assert b["ball_release_speed_mps"] == pytest.approx(a["ball_release_speed_mps"], rel=0.05)
    for k in range(2):
        assert b["com_velocity_release_mps"][k] == pytest.approx(a["com_velocity_release_mps"][k], abs=0.15)


def test_performance_needs_angle_mode(tmp_path, capsys):
    rc = main(["simulate", "--mode", "torque", "--performance", str(tmp_path), "--out", str(tmp_path / "x")])
    assert rc == 2
    assert "--mode angle" in capsys.readouterr().err
