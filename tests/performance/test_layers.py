"""Unit checks of the layers: angles against the thesis's worked numbers, splines, filters,
the ball-release fit, COM, Fourier fits, label maps, force-plate types 2 and 4."""

from __future__ import annotations

import numpy as np
import pytest

from fastbowl.errors import InputError
from fastbowl.performance import angles as ang
from fastbowl.performance.com import whole_body_com
from fastbowl.performance.filters import butter_zero_lag, welch_cutoff
from fastbowl.performance.fourier import fit_fourier
from fastbowl.performance.instants import ball_release_frame, release_velocity
from fastbowl.performance.labelmap import load_map, resolve_points, sides
from fastbowl.performance.splines import smooth

D = np.pi / 180


def _u(a):
    return np.array([[np.cos(a), np.sin(a)]])


def _chain(q3, are, ase, q):
    """Points of one frame from q-values (deg) by the Autolev chain (conventions.md §3)."""
    e, r, s = q3 * D, (q3 - are) * D, (q3 - ase) * D
    d = r - q["q24"] * D
    c = d - q["q23"] * D
    b = c - q["q22"] * D
    a = b - q["q21"] * D
    k = r - q["q25"] * D
    l_ = k - q["ALK"] * D
    m = l_ - q["AML"] * D
    x = m - q["AXM"] * D
    f = s - q["q26"] * D
    g = f - q["AGF"] * D
    h = s - q["q29"] * D
    i = h - q["q28"] * D
    j = i - q["q27"] * D
    p = {"front_toe": np.array([[0.8, 0.03]])}
    p["front_mtp"] = p["front_toe"] + 0.07 * _u(a)
    p["front_ankle"] = p["front_mtp"] + 0.14 * _u(b)
    p["front_heel"] = p["front_mtp"] + 0.21 * _u(b + 0.628)
    p["front_knee"] = p["front_ankle"] + 0.49 * _u(c)
    p["front_hip"] = p["front_knee"] + 0.44 * _u(d)
    p["back_hip"] = p["front_hip"] + 0.2 * _u(r)
    hc = p["front_hip"] + 0.1 * _u(r)
    sc = hc + 0.65 * _u(e)
    p["head_top"] = hc + 0.9 * _u(e)
    p["front_shoulder"] = sc + 0.19 * _u(s)
    p["bowling_shoulder"] = sc - 0.19 * _u(s)
    p["front_elbow"] = p["front_shoulder"] + 0.35 * _u(f)
    p["front_hand"] = p["front_elbow"] + 0.5 * _u(g)
    p["bowling_elbow"] = p["bowling_shoulder"] + 0.36 * _u(h)
    p["bowling_wrist"] = p["bowling_elbow"] + 0.3 * _u(i)
    p["bowling_hand_end"] = p["bowling_wrist"] + 0.2 * _u(j)
    p["back_knee"] = p["back_hip"] - 0.46 * _u(k)
    p["back_ankle"] = p["back_knee"] - 0.47 * _u(l_)
    p["back_mtp"] = p["back_ankle"] - 0.14 * _u(m)
    p["back_heel"] = p["back_mtp"] + 0.21 * _u(m + 0.628)
    p["back_toe"] = p["back_mtp"] - 0.07 * _u(x)
    p["ball"] = p["bowling_wrist"] + 0.15 * _u(j)
    return p


def test_anatomical_angles_reproduce_table_9_1_worked_check():
    # comparison with published numbers: Appendix 11 / Appendix 9 q-values -> Table 9.1 angles
    # (conventions.md §5 worked check), through positions and back
    q = {"q21": 0.0, "q22": -33.5, "q23": 9.5, "q24": 51.0, "q25": -242.4, "q26": 50.9,
         "q27": -27.3, "q28": -1.63, "q29": -200.0, "AXM": 10.0, "AML": -20.0, "ALK": 35.0, "AGF": 40.0}
    p = _chain(93.6, -92.1, 91.8, q)
    th = ang.segment_angles(p)
    a = {k: np.degrees(v[0]) for k, v in ang.anatomical(th, 0).items()}
    tm = {k: np.degrees(v[0]) for k, v in ang.trunk_and_massless(p, th, 0).items() if "length" not in k}
    expect = {"front_ankle": 146.5, "front_knee": 170.5, "front_hip": 138.9, "back_hip": 205.5,
              "front_shoulder": 322.7, "bowling_shoulder": 71.8, "bowling_elbow": 181.63,
              "bowling_wrist": 207.3, "front_mtp": 180.0, "back_mtp": 190.0, "back_ankle": 160.0,
              "back_knee": 145.0, "front_elbow": 140.0}
    for k, v in expect.items():
        assert a[k] == pytest.approx(v, abs=1e-6), k
    assert tm["trunk"] == pytest.approx(93.6)
    assert tm["pelvis_orientation"] == pytest.approx(-92.1)
    assert tm["shoulder_orientation"] == pytest.approx(91.8)
    q_back = ang.q_values(th, 0)
    assert np.degrees(q_back["back_hip"][0]) == pytest.approx(-242.4 + 360.0)  # branch (-180, 180]


def test_lengths_are_sagittal_distances():
    p = _chain(90.0, -90.0, 90.0, dict.fromkeys(
        ["q21", "q22", "q23", "q24", "q25", "q26", "q27", "q28", "q29", "AXM", "AML", "ALK", "AGF"], 0.0))
    th = ang.segment_angles(p)
    tm = ang.trunk_and_massless(p, th, 0)
    assert tm["pelvis_length"][0] == pytest.approx(0.2)
    assert tm["shoulder_length"][0] == pytest.approx(0.38)
    assert tm["hip_shoulder_length"][0] == pytest.approx(0.65)
    assert tm["trunk_head_length"][0] == pytest.approx(0.9)


def test_spline_removes_noise_and_keeps_a_fast_signal():
    rng = np.random.default_rng(11)
    t = np.arange(0, 0.3, 1 / 300)
    truth = 1.5 * np.sin(2 * np.pi * 8 * t)  # ~4000 rad/s^2, a bowling-arm-like acceleration
    noisy = truth + 0.003 * rng.standard_normal(t.size)
    s = smooth(t, noisy)
    rms = np.sqrt(np.mean((s(t) - truth) ** 2))
    assert rms < 0.75 * 0.003  # better than the raw data
    assert s.mean_residual == pytest.approx(0.003 * np.sqrt(2 / np.pi), rel=0.35)
    # the thesis's literal two-neighbour pseudo data over-smooths such a signal (docstring)
    lit = smooth(t, noisy, pseudo="mean2")
    assert np.sqrt(np.mean((lit(t) - truth) ** 2)) > 3 * rms
    # velocity and acceleration are available and sensible
    v = s(t[10:-10], 1)
    assert np.max(np.abs(v - 1.5 * 16 * np.pi * np.cos(16 * np.pi * t[10:-10]))) < 2.0


def test_welch_cutoff_and_zero_lag_filter():
    fs = 1500.0
    t = np.arange(-0.1, 0.3, 1 / fs)
    pulse = np.where((t > 0) & (t < 0.15), 2000 * np.sin(np.pi * t / 0.15) ** 2, 0.0)
    rng = np.random.default_rng(5)
    x = pulse + 5.0 * rng.standard_normal(t.size)
    co = welch_cutoff(x, fs)
    assert not co.from_fallback
    assert 10.0 < co.cutoff_hz < 150.0
    assert co.signal_below_percent > 99.0
    y = butter_zero_lag(x, fs, co.cutoff_hz)
    assert abs(t[np.argmax(y)] - t[np.argmax(pulse)]) < 2 / fs  # zero lag
    dt = 1 / fs
    assert abs(y.sum() - pulse.sum()) * dt < 0.001 * pulse.sum() * dt + 0.5  # impulse kept
    assert np.std(y - pulse) < 0.5 * np.std(x - pulse)
    with pytest.raises(ValueError):
        butter_zero_lag(x, fs, 800.0)


def test_release_velocity_fit_is_exact_for_a_ballistic_ball():
    t = np.arange(10) / 300
    v0 = np.array([31.0, 2.5])
    ball = np.array([1.0, 2.0]) + np.outer(t, v0) + np.outer(0.5 * -9.81 * t ** 2, [0, 1])
    v, rms = release_velocity(t, ball)
    np.testing.assert_allclose(v, v0, atol=1e-9)
    assert rms < 1e-12


def test_ball_release_frame_rule():
    dist = np.r_[np.full(20, 0.15), 0.16, 0.168, 0.175, 0.19]
    k, w, held = ball_release_frame(dist, 5, "x.c3d")
    assert (k, w, held) == (22, 19, 0.15)  # 0.175 - 0.15 > 0.02; 0.15 was the last held value
    with pytest.raises(InputError, match="no ball release"):
        ball_release_frame(np.full(30, 0.15), 0, "x.c3d")


def test_com_mass_and_translation(bowler):
    p = _chain(93.6, -92.1, 91.8, {"q21": 0.0, "q22": -33.5, "q23": 9.5, "q24": 51.0, "q25": -242.4,
                                   "q26": 50.9, "q27": -27.3, "q28": -1.63, "q29": -200.0,
                                   "AXM": 10.0, "AML": -20.0, "ALK": 35.0, "AGF": 40.0})
    com, m = whole_body_com(p, bowler.data)
    # rigid + wobbling masses of the bowler file (Table 5.5 note: 85.80) and the ball (0.163 kg),
    # as the model counts its COM
    assert m == pytest.approx(85.7992 + (0.163 if "ball" in p else 0.0))
    shifted = {k: v + np.array([1.0, -0.5]) for k, v in p.items()}
    com2, _ = whole_body_com(shifted, bowler.data)
    np.testing.assert_allclose(com2 - com, [[1.0, -0.5]])
    assert p["front_ankle"][0, 1] < com[0, 1] < p["head_top"][0, 1]


def test_fourier_fit_recovers_a_known_series():
    q3 = np.linspace(0.35, 1.75, 300)
    y = 0.2 + 0.1 * np.cos(1.7 * q3) - 0.3 * np.sin(1.7 * q3) + 0.05 * np.sin(3 * 1.7 * q3)
    fit = fit_fourier(q3, y)
    assert fit.rmse < 1e-6 and fit.r2 > 0.999999
    np.testing.assert_allclose(fit(q3), y, atol=1e-5)
    noisy = y + 0.01 * np.random.default_rng(2).standard_normal(q3.size)
    fit2 = fit_fourier(q3, noisy)
    assert fit2.rmse == pytest.approx(0.01, rel=0.2)


def test_label_map_alternatives_prefixes_and_midpoints(tmp_path):
    labels = ["Bob:LKNE", "Bob:LKNM", "RKJC"]
    pts = np.zeros((2, 3, 3))
    pts[:, 0] = [1.0, 0.0, 0.0]
    pts[:, 1] = [3.0, 0.0, 0.0]
    pts[:, 2] = [5.0, 5.0, 5.0]
    m = load_map(None)
    pos, used = resolve_points(labels, pts, m, sides("left", "right"), "t.c3d",
                               needed=("front_knee", "back_knee"))
    np.testing.assert_allclose(pos["front_knee"][0], [2.0, 0, 0])
    assert used == {"front_knee": "mean(LKNE, LKNM)", "back_knee": "RKJC"}
    # a left-arm bowler with the right leg in front: sides mirror
    pos, used = resolve_points(labels, pts, m, sides("right", "left"), "t.c3d", needed=("front_knee",))
    assert used["front_knee"] == "RKJC"
    f = tmp_path / "map.toml"
    f.write_text('[points]\nfront_knee = "Bob:LKNM"\n')
    pos, used = resolve_points(labels, pts, load_map(str(f)), sides(), "t.c3d", needed=("front_knee",))
    np.testing.assert_allclose(pos["front_knee"][0], [3.0, 0, 0])
    f.write_text("[points]\nfront_knee = 3\n")
    with pytest.raises(InputError, match="points.front_knee"):
        load_map(str(f))


def test_type_4_plate_with_calibration_matrix(tmp_path, synth_trial):
    """A type-4 plate (raw channels, CAL_MATRIX) gives the same force as the type-2 original."""
    import ezc3d

    from fastbowl.performance.c3d_read import read_c3d
    from fastbowl.performance.forceplates import plate_forces

    c = ezc3d.c3d(str(synth_trial))
    an = c["data"]["analogs"]
    rng = np.random.default_rng(3)
    cal = np.eye(6) * 200.0 + rng.normal(0, 5.0, (6, 6))  # N (or N mm) per volt, with cross-talk
    an[0, :6] = np.linalg.solve(cal, an[0, :6])
    c["data"]["analogs"] = an
    fp = c["parameters"]["FORCE_PLATFORM"]
    fp["TYPE"]["value"] = [4]
    fp["CAL_MATRIX"]["value"] = cal.reshape(6, 6, 1)
    f = tmp_path / "type4.c3d"
    c.write(str(f))
    ref = plate_forces(read_c3d(str(synth_trial)))[0]
    got = plate_forces(read_c3d(str(f)))[0]
    assert got.type == 4
    theirs = ezc3d.c3d(str(f), extract_forceplat_data=True)["data"]["platform"][0]["force"].T
    np.testing.assert_allclose(got.force, theirs, atol=1e-6)  # ezc3d's own type-4 handling agrees
    np.testing.assert_allclose(got.force, ref.force, atol=0.05 * np.abs(ref.force).max() * 1e-3 + 1e-2)


def test_ezc3d_applies_analog_scale_on_read(tmp_path, synth_trial):
    """fastbowl relies on ezc3d returning (raw - OFFSET) x SCALE x GEN_SCALE: patch GEN_SCALE."""
    import struct

    import ezc3d

    raw = bytearray(synth_trial.read_bytes())
    k = raw.find(b"GEN_SCALE")
    v = k + 9 + 2 + 1 + 1  # name, offset (2), type (1), ndims (1 = scalar 0)
    assert struct.unpack("<f", raw[v:v + 4])[0] == 1.0
    raw[v:v + 4] = struct.pack("<f", 2.0)
    f = tmp_path / "gs.c3d"
    f.write_bytes(bytes(raw))
    a = ezc3d.c3d(str(synth_trial))["data"]["analogs"]
    b = ezc3d.c3d(str(f))["data"]["analogs"]
    np.testing.assert_allclose(b, 2.0 * a)


def test_left_arm_bowler_mirrors_the_label_sides(tmp_path, kin, bowler):
    """A left-arm bowler (right leg in front): synth writes R* front-leg labels; process reads them."""
    import copy

    from fastbowl.performance.pipeline import process_trial
    from fastbowl.performance.synth import write_synthetic_c3d

    lefty = copy.deepcopy(bowler.data)
    lefty["meta"]["bowling_arm"] = "left"
    lefty["meta"]["front_leg"] = "right"
    f = tmp_path / "lefty.c3d"
    info = write_synthetic_c3d(str(f), kin, front_leg="right", bowling_arm="left", seed=2)
    assert "RKJC" in info["labels"][:6] and "LWJC" in info["labels"]
    r = process_trial(str(f), lefty)
    assert r["used"]["front_knee"] == "RKJC" and r["used"]["bowling_wrist"] == "LWJC"
    est = r["splines"]["front_knee"](kin.time + 0.05)
    assert np.degrees(np.max(np.abs(est - kin.joint_angles["front_knee"]))) < 0.05
