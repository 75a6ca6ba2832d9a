"""``fastbowl process`` on a synthetic trial whose truth is known (the kinematic stand-in:
the model's chain driven by known angles, 0.5 mm marker noise, 5 N force noise, seed 7).

Physical verification: recovered joint angles, instants, impulse and ball velocity against
the values the file was made from. The synthetic file starts 0.05 s (15 frames) before contact.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from perf_cli import cli
from fastbowl.performance.angles import JOINTS
from fastbowl.performance.folder import read_folder, write_folder

PRE = 0.05  # s of flight written before contact by synth
FRAME = 1 / 300


def _wrapdiff(a, b):
    return np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b))))


def test_front_foot_contact_within_one_frame(processed):
    assert 0.0 <= processed["t_ffc"] - PRE < FRAME


def test_release_between_frames_and_window_before_it(processed, kin):
    """The release instant (the free-flight path fitted back to where it leaves the in-hand
    path) within 1 ms of the true separation (measured 0.1 ms; the 2 cm rule's frame, thesis
    5.5.1, lags it by construction); the release window (7.2.2.2) starts at a frame with the
    ball still held, at most two frames before it."""
    true = PRE + kin.release_time
    t_win = processed["k_win"] * FRAME
    assert abs(processed["t_br"] - true) < 1e-3
    assert processed["k_br"] * FRAME > true
    assert true - 2 * FRAME - 1e-9 <= t_win < true


def test_joint_angles_within_half_a_degree_rms(processed, kin):
    m = kin.time <= kin.release_time
    for name in JOINTS + ("trunk",):
        est = processed["splines"][name](kin.time + PRE)
        rms = np.degrees(np.sqrt(np.mean(_wrapdiff(est, kin.joint_angles[name])[m] ** 2)))
        assert rms < 0.5, (name, rms)


def test_variable_lengths_and_massless_orientations(processed, kin):
    m = kin.time <= kin.release_time
    for name, truth in kin.lengths.items():
        err = processed["splines"][name](kin.time + PRE) - truth
        assert np.sqrt(np.mean(err[m] ** 2)) < 0.002, name  # m
    are = processed["splines"]["pelvis_orientation"](kin.time + PRE)
    ase = processed["splines"]["shoulder_orientation"](kin.time + PRE)
    assert np.degrees(np.sqrt(np.mean(_wrapdiff(are, kin.q["ARE"])[m] ** 2))) < 0.5
    assert np.degrees(np.sqrt(np.mean(_wrapdiff(ase, kin.q["ASE"])[m] ** 2))) < 0.5


def test_net_impulse_within_one_percent(processed, kin, bowler):
    fx, fy = kin.grf["front_total"].T
    t = kin.time + PRE
    ts = np.arange(0, kin.time[-1] + PRE + 1e-9, 1 / 1500)
    fxs = np.interp(ts, t, fx, left=0.0)
    fys = np.interp(ts, t, fy, left=0.0)
    seg = (ts >= processed["t_ffc"] - 1e-9) & (ts <= processed["t_br"] + 1e-9)
    true_grf = np.array([np.trapezoid(fxs[seg], ts[seg]), np.trapezoid(fys[seg], ts[seg])])
    dur = processed["t_br"] - processed["t_ffc"]
    true_net = true_grf + np.array([0.0, processed["mass"] * -9.81 * dur])
    np.testing.assert_allclose(processed["net_impulse"], true_net, rtol=0.01)
    np.testing.assert_allclose(processed["impulse"], true_grf, rtol=0.01)


def test_ball_release_speed_within_one_percent(processed, kin):
    i = int(round(kin.release_time * 1500))
    true = np.hypot(*kin.velocities["ball"][i])
    assert np.hypot(*processed["v_ball"]) == pytest.approx(true, rel=0.01)


def test_axes_found_from_plate_and_hip_path(processed):
    # synth lab: X mediolateral, Y run-up, Z up
    np.testing.assert_allclose(processed["frame"][1], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(processed["frame"][0], [0, 1, 0], atol=0.01)


def test_initial_conditions_match_the_known_q_values(processed, kin):
    t0 = processed["t_ffc"] - PRE  # the truth's time of the detected contact
    names = {"front_mtp": "q21", "front_ankle": "q22", "front_knee": "q23", "front_hip": "q24",
             "back_hip": "q25", "front_shoulder": "q26", "bowling_wrist": "q27",
             "bowling_elbow": "q28", "bowling_shoulder": "q29"}
    for joint, q in names.items():
        truth = np.interp(t0, kin.time, kin.q[q])
        assert abs(np.degrees(_wrapdiff(processed["q_ffc"][joint], truth))) < 1.0, joint
    assert processed["ffc_angles"]["trunk"] == pytest.approx(np.interp(t0, kin.time, kin.q["q3"]), abs=0.01)


def test_spline_residuals_reported_and_small(processed):
    for name in JOINTS + ("trunk",):
        assert 0 < np.degrees(processed["splines"][name].mean_residual) < 1.5, name


def test_folder_round_trip_and_cli(tmp_path, synth_trial, processed):
    out = tmp_path / "perf"
    assert cli(["process", str(synth_trial), "--bowler", "felton2014", "--out", str(out)]) == 0
    f = read_folder(out)
    perf = f["performance"]
    assert perf["format"] == "fastbowl-performance"
    for key in ("ball_release_speed_mps", "ball_release_velocity_mps", "release_time_s",
                "com_velocity_ffc_mps", "com_velocity_release_mps", "impulse_Ns", "net_impulse_Ns",
                "peak_grf_N", "contact_time_s", "initial", "spline", "force_filter"):
        assert key in perf, key
    assert set(perf["initial"]["joints"]) == {"front_mtp", "front_ankle", "front_knee", "front_hip",
                                              "back_hip", "front_shoulder", "bowling_wrist",
                                              "bowling_elbow", "bowling_shoulder"}
    a = f["angles"]
    assert list(a)[:1] == ["time"] and set(JOINTS) <= set(a)
    i0 = np.argmin(np.abs(a["time"]))
    assert abs(a["time"][i0]) < FRAME
    assert f["grf"]["time"][0] < 0 < f["grf"]["time"][-1]
    sto = (out / "angles.sto").read_text().splitlines()
    assert "endheader" in sto and sto[sto.index("endheader") + 1].split("\t")[0] == "time"
    assert json.loads((out / "performance.json").read_text())["rates"]["point_hz"] == 300.0


def test_axis_overrides_and_frame_range(tmp_path, synth_trial, processed, bowler, capsys):
    from fastbowl.performance.pipeline import Options, process_trial

    given = process_trial(str(synth_trial), bowler.data, Options(up="+z", direction="+y"))
    np.testing.assert_allclose(given["frame"], [[0, 1, 0], [0, 0, 1], [1, 0, 0]])
    a = given["splines"]["front_knee"](processed["t"])
    b = processed["splines"]["front_knee"](processed["t"])
    assert np.degrees(np.max(np.abs(a - b))) < 0.2  # the inferred direction is within 0.6 deg of +y
    out = tmp_path / "o"
    assert cli(["process", str(synth_trial), "--bowler", "felton2014", "--out", str(out),
                "--direction", "+z"]) == 2
    assert "run-up direction" in capsys.readouterr().err
    cropped = process_trial(str(synth_trial), bowler.data, Options(frames=(5, 55)))
    assert cropped["i_ffc"] + 5 == processed["i_ffc"] and cropped["k_br"] + 5 == processed["k_br"]
    assert cli(["process", str(synth_trial), "--bowler", "felton2014", "--out", str(out),
                "--frames", "5:55"]) == 0
    perf = json.loads((out / "performance.json").read_text())
    assert perf["instants"]["ffc_frame"] == processed["i_ffc"]
    assert perf["instants"]["analysed_frames"] == [5, 55]
    assert cli(["process", str(synth_trial), "--bowler", "felton2014", "--out", str(tmp_path / "p"),
                "--frames", "50:60"]) == 2
    assert "--frames" in capsys.readouterr().err
