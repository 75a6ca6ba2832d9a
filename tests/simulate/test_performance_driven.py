"""The angle-driven model driven by a recorded delivery: simulate -> synthetic C3D -> process ->
simulate --performance reproduces the first simulation (end to end through the file formats)."""

import json

import numpy as np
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
    # release at the start of the recorded release window (section 7.2.2.2); the first
    # simulation's release lies inside that window (its start: the ball-wrist distance last within
    # 5 mm of the held value; its end: the recorded release, distance grown by 2 cm), within a frame
    w0 = p["instants"]["release_window_start_time_s"]
    # the bowling shoulder is driven along the recorded trunk angle ([reference_trunk]), so its
    # simulated anatomical angle reaches the recorded release angle when the simulated trunk's
    # shoulder function does: within a frame (measured 58 us early)
    assert b["release_time_s"] == pytest.approx(w0, abs=1 / 300)
    assert w0 - 1 / 300 <= a["release_time_s"] <= p["instants"]["release_time_s"] + 1 / 300
    # same delivery up to that instant: COM velocity within 0.05 m/s per component (a sixth of
    # the matching tolerance) at the re-simulation's release. The re-simulation starts
    # from measured initial conditions and filtered 300 Hz angles; with the hips and shoulders
    # driven along the recorded trunk angle it follows the first simulation closely: measured
    # -0.005 m/s horizontally, +0.002 m/s vertically (driven along the simulated trunk, as before
    # [reference_trunk], -0.36 and +0.2 m/s). The first simulation's COM velocity is read from its
    # time series.
    pts = np.genfromtxt(orig / "points.csv", delimiter=",", names=True)
    for k, axis in enumerate(("com_vx", "com_vy")):
        v_a = np.interp(b["release_time_s"], pts["time"], pts[axis])
        assert b["com_velocity_release_mps"][k] == pytest.approx(v_a, abs=0.05)


def test_performance_needs_angle_mode(tmp_path, capsys):
    rc = main(["simulate", "--mode", "torque", "--performance", str(tmp_path), "--out", str(tmp_path / "x")])
    assert rc == 2
    assert "--mode angle" in capsys.readouterr().err
