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
    """FFC within one force sample of the simulation's start plus its 25 N rise; the release
    (between frames: the free-flight path fitted back to where it leaves the hand) within 1 ms
    of the simulation's (target: one 3.3 ms frame; measured 0.1 ms); the 2 cm rule's frame
    after it; the release window (7.2.2.2) from a frame with the ball still held."""
    assert 0.0 <= trip["t_ffc"] - PRE < 1.5e-3
    t_rel = trip["t_br"] - trip["t_ffc"]
    assert abs(t_rel - sim.release_time) < 1e-3
    assert trip["k_br"] * FRAME > PRE + sim.release_time
    assert trip["k_win"] * FRAME < PRE + sim.release_time


def test_com_velocity_one_definition(trip, sim):
    """The model's COM (every body, the ball included): at FFC from the flight before contact,
    at release by the impulse-momentum theorem; within 0.05 m/s per component of the
    simulation's own (measured <= 0.02). The markers' COM differentiated at release misses
    the wobbling masses' motion by more (measured (+0.16, +0.34) m/s)."""
    np.testing.assert_allclose(trip["v_com_ffc"], sim.summary["com_velocity_ffc_mps"], atol=0.05)
    np.testing.assert_allclose(trip["v_com_br"], sim.summary["com_velocity_release_mps"], atol=0.05)
    assert trip["in_flight"]


def test_peak_forces_signed(trip, sim):
    """Peak forces as ``simulate`` reports them: the signed extreme (the braking peak of the
    horizontal force is negative), within 3 % (measured 0.4 %: the 66-80 Hz filter)."""
    peak = sim.summary["peak_grf_N"]
    assert peak[0] < 0 and trip["peak"][0] < 0
    np.testing.assert_allclose(trip["peak"], peak, rtol=0.03)


@pytest.mark.parametrize("force_n", [5.0, 10.0, 20.0])
def test_ffc_robust_to_force_noise(sim, tmp_path, bowler, force_n):
    """Issue 21 item 6: the contact threshold comes from the force's noise floor before contact
    (max(25 N, 5 SD)), then back to the thesis's 25 N: with 5, 10 and 20 N noise FFC stays
    within 1.5 ms of the simulation's start (a fixed 25 N threshold fires in the flight phase at
    20 N: 10 % of noise samples exceed it)."""
    from fastbowl.performance.pipeline import process_trial
    from fastbowl.performance.synth import write_synthetic_c3d

    f = tmp_path / "noisy.c3d"
    write_synthetic_c3d(str(f), sim, force_noise_n=force_n, seed=7)
    r = process_trial(str(f), bowler.data)
    assert 0.0 <= r["t_ffc"] - PRE < 1.5e-3
    assert r["noise_floor"].sd == pytest.approx(force_n, rel=0.3)
    assert r["noise_floor"].threshold == pytest.approx(max(25.0, 5 * r["noise_floor"].sd))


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


def test_trunk_state_at_ffc_from_the_flight(trip, sim, bowler):
    """The trunk's rate at FFC (the angle-driven model's free start) from a line through the
    flight frames: within 0.1 rad/s of the simulation's start (measured 0.016 at 0.5 mm); the
    quintic spline through the impact is off by more (measured +0.13 rad/s, the contact phase's
    rate mixed in)."""
    w0 = float(bowler["initial"]["trunk_angular_velocity"])
    fit = trip["trunk_fit"]
    assert fit is not None and 5 <= fit["frames"] <= 15
    assert trip["ffc_velocities"]["trunk"] == fit["rate"]
    assert abs(fit["rate"] - w0) < 0.1
    assert abs(trip["splines"]["trunk"](trip["t_ffc"], 1) - w0) > abs(fit["rate"] - w0)


def test_noise_sd_measures_the_marker_noise(tmp_path, sim):
    """splines.noise_sd over every marker coordinate recovers synth's noise (0, 1 and 2 mm)."""
    from fastbowl.performance.splines import noise_sd
    from fastbowl.performance.synth import resample_result

    rng = np.random.default_rng(5)
    _, pts, _, _ = resample_result(sim, 300.0, 1500.0, PRE)
    clean = [p[:, c] for p in pts.values() for c in (0, 1)]
    assert noise_sd(clean) < 2e-4
    for mm in (1.0, 2.0):
        noisy = [y + rng.normal(0.0, mm * 1e-3, y.size) for y in clean]
        assert noise_sd(noisy) == pytest.approx(mm * 1e-3, rel=0.1)


def test_net_impulse_same_interval(trip, sim):
    seg = (sim.time >= trip["t_ffc"] - PRE - 1e-9) & (sim.time <= trip["t_br"] - PRE + 1e-9)
    grf = np.trapezoid(sim.grf["front_total"][seg], sim.time[seg], axis=0)
    net = grf + np.array([0.0, trip["mass"] * -9.81 * (trip["t_br"] - trip["t_ffc"])])
    np.testing.assert_allclose(trip["net_impulse"], net, rtol=0.01)


def test_ball_release_velocity(trip, sim):
    """Within 0.2 m/s per component (measured 0.03)."""
    np.testing.assert_allclose(trip["v_ball"], sim.summary["ball_release_velocity_mps"], atol=0.2)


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
