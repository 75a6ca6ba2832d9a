"""Round trip through the real simulator: simulate → write C3D (synth) → process (slow: the
first simulate in a session compiles the numba kernel, 1-4 min on a shared machine; ~3 s warm).

The built-in bowler in angle mode (every joint driven by the bowler file's histories; in torque
mode without a torque history it does not release the ball). 0.5 mm marker noise, 5 N force
noise, seed 1. The file starts 0.05 s (15 frames) before contact.
"""

from __future__ import annotations

import numpy as np
import pytest

from perf_cli import cli

pytestmark = pytest.mark.slow

PRE = 0.05
FRAME = 1 / 300


@pytest.fixture(scope="module")
def sim():
    from fastbowl.simulate import simulate

    res = simulate("felton2014", mode="angle", output_dt=1 / 1500, after_release_s=0.05)
    assert res.release_time is not None
    return res


@pytest.fixture(scope="module")
def trip(sim, tmp_path_factory, bowler):
    from fastbowl.performance.pipeline import process_trial
    from fastbowl.performance.synth import write_synthetic_c3d

    f = tmp_path_factory.mktemp("rt") / "sim.c3d"
    write_synthetic_c3d(str(f), sim, noise_mm=0.5, force_noise_n=5.0, seed=1)
    return process_trial(str(f), bowler.data)


def test_instants(trip, sim):
    assert abs(trip["t_ffc"] - PRE) < FRAME
    # release window (section 7.2.2.2): from the last frame the ball-wrist distance is within 5 mm
    # of its held value (the hand-ball spring stretches before release as the ball is whipped)
    # to the 2 cm rule, which comes after the separation; the simulation's release is inside
    assert trip["k_win"] * FRAME <= PRE + sim.release_time + FRAME
    assert trip["t_br"] > PRE + sim.release_time
    # the window start agrees, to a frame, with the same rule applied to the true distance
    frames = np.arange(trip["k_br"]) * FRAME - PRE
    d = np.hypot(*(sim.points["ball"] - sim.points["bowling_wrist"]).T)
    d_true = np.interp(frames, sim.time, d)
    inside = np.nonzero((frames >= 0.0) & (np.abs(d_true - trip["held"]) <= 0.005))[0]
    assert abs(trip["k_win"] - inside[-1]) <= 1


def test_joint_angles(trip, sim):
    """0.5 deg RMS from 30 ms after contact; over the first 30 ms the built-in histories hold the
    impact transient of the matched run (the front ankle plantarflexes ~12 deg in 10 ms = 3
    frames), which the pipeline's filtered 300 Hz splines smooth and ring after: there 3 deg RMS
    (measured: front ankle 1.8 deg early, 0.35 deg after)."""
    m = sim.time <= sim.release_time
    late = m & (sim.time >= 0.03)
    early = m & (sim.time < 0.03)
    for name, truth in sim.joint_angles.items():
        est = trip["splines"][name](sim.time + PRE)
        d = np.angle(np.exp(1j * (est - truth)))
        assert np.degrees(np.sqrt(np.mean(d[late] ** 2))) < 0.5, name
        assert np.degrees(np.sqrt(np.mean(d[early] ** 2))) < 3.0, name


def test_net_impulse_same_interval(trip, sim):
    seg = (sim.time >= trip["t_ffc"] - PRE - 1e-9) & (sim.time <= trip["t_br"] - PRE + 1e-9)
    grf = np.trapezoid(sim.grf["front_total"][seg], sim.time[seg], axis=0)
    net = grf + np.array([0.0, trip["mass"] * -9.81 * (trip["t_br"] - trip["t_ffc"])])
    np.testing.assert_allclose(trip["net_impulse"], net, rtol=0.01)


def test_ball_release_speed(trip, sim):
    assert np.hypot(*trip["v_ball"]) == pytest.approx(sim.summary["ball_release_speed_mps"], rel=0.01)


def test_com_velocity_before_impact(trip, sim):
    np.testing.assert_allclose(trip["v_com_pre"], sim.summary["com_velocity_ffc_mps"], atol=0.05)


def test_synth_cli_writes_a_trial(tmp_path, capsys):
    import json

    f = tmp_path / "demo.c3d"
    assert cli(["synth", "--bowler", "felton2014", "--out", str(f), "--noise-mm", "0.5",
                "--force-noise-N", "5", "--seed", "3"]) == 0
    capsys.readouterr()
    assert cli(["c3d-info", str(f)]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["point_rate_hz"] == 300.0 and info["analog_rate_hz"] == 1500.0
    assert info["force_plates"]["types"] == [2]
    assert {"LAJC", "RWJC", "BALL", "HEADTOP"} <= set(info["marker_labels"])
    assert info["force_plates"]["plates"][0]["contact_frame_index"] == 15
