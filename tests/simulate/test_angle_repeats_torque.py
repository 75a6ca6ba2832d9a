"""The angle-driven model, driven by the torque-driven matched trial's own joint angles (the
built-in bowler's stand-in histories, tools/standin_angle_histories.py, with the run's trunk angle
as [reference_trunk]), repeats that trial: forward dynamics and inverse dynamics of the same model
agree. A model or kernel inconsistency between the modes -- a driven joint's motor acting on other
coordinates than the torque generator does, say -- shows here (before [reference_trunk] the hips and
shoulders were driven along the simulated trunk: ball 33.4 instead of 35.2 m/s)."""

import numpy as np
import pytest

from fastbowl.simulate import simulate


@pytest.fixture(scope="module")
def runs():
    return simulate("felton2014", "torque"), simulate("felton2014", "angle")


def test_angle_mode_repeats_the_torque_driven_delivery(runs):
    """Tolerances ~10x the measured differences, which come from the 2.5 ms spline knots (0.5 ms
    over the first 15 ms): on the re-matched bowler ball 5.6e-3 m/s, COM velocity 1e-5 m/s, net
    impulse 1e-3 N s, release 5e-8 s. All far below the matching tolerances (+-3 %, +-0.3 m/s, +-15 %)."""
    t, a = (r.summary for r in runs)
    assert t["released"] and a["released"]
    assert a["ball_release_speed_mps"] == pytest.approx(t["ball_release_speed_mps"], abs=0.05)
    assert np.allclose(a["com_velocity_release_mps"], t["com_velocity_release_mps"], atol=3e-3)
    assert np.allclose(a["net_impulse_Ns"], t["net_impulse_Ns"], atol=0.3)
    assert a["release_time_s"] == pytest.approx(t["release_time_s"], abs=2e-5)
    assert not a["penalties_incurred"], a["penalties"]
    # the free coordinates follow too: trunk angle and front toe position over the whole phase
    n = min(len(runs[0].time), len(runs[1].time))
    assert np.abs(runs[0].q[:n, 2] - runs[1].q[:n, 2]).max() < np.radians(0.1)
    assert np.abs(runs[0].q[:n, :2] - runs[1].q[:n, :2]).max() < 1e-3


def test_angle_mode_joint_torques_are_the_generator_torques(runs):
    """Inverse dynamics: the torques the angle-driven model needs are the net torques (generators
    + passive) that moved the torque-driven joints. Over the first 60 ms, where the knots resolve
    the accelerations, within 7.5 % of each joint's peak torque (measured on the re-matched
    bowler <= 2.2 %, front hip at 19 ms, after the switch from 0.5 to 2.5 ms knots at 15 ms; with
    5 ms knots the front hip missed by 12 % at 59 ms); later the knots miss the fastest torque
    changes near release, which only finer histories resolve."""
    t, a = runs
    m = t.time <= 0.06 + 1e-12
    for j in ("front_ankle", "front_knee", "front_hip", "back_hip", "front_shoulder",
              "bowling_elbow", "bowling_shoulder"):
        ref = t.joint_torques[j][m]
        d = np.abs(a.joint_torques[j][m] - ref).max()
        assert d <= 0.075 * np.abs(t.joint_torques[j]).max(), (j, d)


def test_trunk_reference_functions_are_the_kernels():
    """The numpy trunk functions of the [reference_trunk] conversion (model/build.py) against the
    compiled kernel's (w.fv, w.fd, w.fdd after a right-hand side) at trunk angles over the
    delivery's range: equal to round-off."""
    from fastbowl.bowler import load_bowler
    from fastbowl.model import build_model
    from fastbowl.model.build import _TrunkReference
    from fastbowl.simulate import api
    from fastbowl.simulate.kernel import new_work
    from fastbowl.simulate.observe import Observer, evaluate

    b = load_bowler("felton2014")
    model = build_model(b, "angle")
    sim = api.make_config(model, "angle", None, True)
    kd = model.kd
    ref = _TrunkReference(b["reference_trunk"], "test", (kd.f_a0, kd.f_a, kd.f_b, kd.f_omega,
                                                          kd.f_offset))
    w = new_work()
    obs = Observer(model, sim)
    y = api.initial_state(model, sim, w, obs)
    q3s = np.radians([30.0, 55.0, 80.0, 93.6, 100.0])
    fv_all, fd_all, fdd_all = ref.functions(q3s)
    for k, q3 in enumerate(q3s):
        y[2] = q3  # the trunk angle is the third free coordinate (toe x, toe y, trunk)
        evaluate(obs, w, 0.0, y, np.full(6, np.nan), True)
        fv, fd, fdd = ref.functions(q3)
        assert np.allclose(fv, w.fv, rtol=0, atol=1e-12)
        assert np.allclose(fd, w.fd, rtol=0, atol=1e-12)
        assert np.allclose(fdd, w.fdd, rtol=0, atol=1e-11)
        assert np.allclose(fv_all[:, k], fv, rtol=0, atol=1e-15)
