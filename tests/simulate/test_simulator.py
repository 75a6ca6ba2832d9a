"""The prepared simulator: the same runs as simulate(), per-run arrays equal to the same change
made in the bowler file, no state carried between runs, pickling, and the landing-distance
release rule (physical verification of the rule against a run's own ballistic landing)."""

import copy
import math
import pickle

import numpy as np
import pytest

from fastbowl.bowler import Bowler
from fastbowl.model import layout as L
from fastbowl.simulate import simulate
from fastbowl.simulate.simulator import IC_NAMES, N_IC, Simulator

SKIP = {"wall_time_s"}


def _same_summary(a, b):
    diff = {k: (a[k], b[k]) for k in a if k not in SKIP and a[k] != b[k]}
    assert not diff, diff


def _variant(felton, edit):
    d = copy.deepcopy(felton.data)
    edit(d)
    return Bowler(data=d, path=felton.path + " (variant)", name=felton.name)


@pytest.fixture(scope="module", params=["torque", "angle"])
def prepared(request, felton):
    return request.param, Simulator(felton, request.param)


def test_run_equals_simulate_bit_for_bit(prepared, felton):
    mode, sim = prepared
    ref = simulate(felton, mode)
    r = sim.run(observe="full")
    _same_summary(ref.summary, r.summary)
    for name in ("q", "u", "time"):
        assert np.array_equal(getattr(ref, name), getattr(r, name)), name
    for group in ("grf", "points", "joint_angles", "joint_torques", "energy"):
        for k, v in getattr(ref, group).items():
            assert np.array_equal(v, getattr(r, group)[k]), (group, k)


def test_summary_observation_equals_full(prepared):
    mode, sim = prepared
    full = sim.run(observe="full")
    s = sim.run(observe="summary")
    _same_summary(full.summary, s.summary)
    assert s.summary["penalties"] == full.summary["penalties"]
    assert np.array_equal(s.q, full.q) and np.array_equal(s.u, full.u)
    for k in s.grf:
        assert np.array_equal(s.grf[k], full.grf[k]), k
    for k in s.points:
        assert np.array_equal(s.points[k], full.points[k]), k
        assert np.array_equal(s.velocities[k], full.velocities[k]), k
    for k in s.joint_angles:
        # the same formula summed in another order: last-bit differences only
        np.testing.assert_allclose(s.joint_angles[k], full.joint_angles[k], rtol=0, atol=1e-12)


def _changes(sim, mode):
    kd = sim.model.kd
    kw = dict(trunk_shift=np.full((len(L.FUNCS), 2), 0.01), contact=kd.contact_par * 1.1,
              wobbling=np.stack([kd.spring_k * 1.2, kd.spring_c], axis=1), ball_distance=0.16,
              release=sim.config.release_par[0] - 0.05,
              initial=np.r_[0.05, 0.0, 0.01, 0.1, np.zeros(N_IC - 4)])
    if mode == "torque":
        kw.update(activations=sim.config.act * 0.98, strength=np.full(13, 1.05))
    return kw


def test_no_state_carried_between_runs(prepared):
    mode, sim = prepared
    first = sim.run()
    changed = sim.run(**_changes(sim, mode))
    assert changed.summary["ball_release_speed_mps"] != first.summary["ball_release_speed_mps"]
    again = sim.run()
    _same_summary(first.summary, again.summary)


def test_pickled_simulator_gives_the_same_runs(prepared):
    mode, sim = prepared
    kw = _changes(sim, mode)
    a = sim.run(**kw)
    other = pickle.loads(pickle.dumps(sim))
    _same_summary(a.summary, other.run(**kw).summary)


def test_release_and_contact_arrays_equal_the_bowler_file(felton):
    sim = Simulator(felton, "torque")
    angle = felton["release"]["shoulder_angle"] - 0.03
    cp = sim.model.kd.contact_par.copy()
    cp[1, 0] += 0.002  # front MTP natural length
    cp[0, 1] *= 1.3    # front toe vertical stiffness
    r = sim.run(release=angle, contact=cp)

    def edit(d):
        d["release"]["shoulder_angle"] = angle
        d["contact"]["front"]["mtp"]["natural_length"] = cp[1, 0]
        d["contact"]["front"]["toe"]["vertical_stiffness"] = cp[0, 1]
    ref = simulate(_variant(felton, edit), "torque", observe=False)
    _same_summary(ref.summary, r.summary)


def test_initial_offsets_equal_the_bowler_file(felton):
    sim = Simulator(felton, "torque")
    off = np.zeros(N_IC)
    off[IC_NAMES.index("com_vx")] = 0.07
    off[IC_NAMES.index("front_knee_angle")] = math.radians(1.0)
    off[IC_NAMES.index("front_hip_velocity")] = -0.5
    r = sim.run(initial=off)

    def edit(d):
        ini = d["initial"]
        ini["com_velocity"] = [ini["com_velocity"][0] + 0.07, ini["com_velocity"][1]]
        # anatomical knee ACDF = pi - q23: +1 deg of knee angle is -1 deg of q23
        ini["joints"]["front_knee"]["angle"] -= math.radians(1.0)
        ini["joints"]["front_hip"]["velocity"] += -0.5   # ADRF = ARE + q24 - pi
    ref = simulate(_variant(felton, edit), "torque", observe=False)
    _same_summary(ref.summary, r.summary)
    assert r.summary["com_velocity_ffc_mps"][0] == pytest.approx(
        felton["initial"]["com_velocity"][0] + 0.07, abs=1e-12)


def test_strength_scale_equals_scaled_generators(felton):
    sim = Simulator(felton, "torque")
    scale = np.ones(13)
    scale[3] = 1.05   # front knee extensors
    r = sim.run(strength=scale)

    def edit(d):
        g = d["torque"]["generators"]["front_knee_extension"]
        g["T0"] *= 1.05
        if "Tmax" in g:
            g["Tmax"] *= 1.05
    ref = simulate(_variant(felton, edit), "torque", observe=False)
    # the packed row's derived torques are computed from T0 in another order: 1e-9 relative
    for k in ("ball_release_speed_mps", "release_time_s"):
        assert r.summary[k] == pytest.approx(ref.summary[k], rel=1e-9)


def test_trunk_shift_is_a_shift_of_the_argument(felton):
    sim = Simulator(felton, "angle")
    kd = sim.model.kd
    base = (kd.f_a.copy(), kd.f_b.copy(), kd.f_offset.copy())
    sh = np.zeros((len(L.FUNCS), 2))
    sh[:, 0] = np.linspace(-0.03, 0.03, len(L.FUNCS))
    sh[:, 1] = np.linspace(0.01, -0.01, len(L.FUNCS))
    sim._set_parameters(None, sh, None, None, None, None, None, None)

    def series(a0, a, b, off, q3):
        n = np.arange(1, a.shape[1] + 1)
        ph = n[None, :] * kd.f_omega[:, None] * np.broadcast_to(q3, kd.f_omega.shape)[:, None]
        return a0 + off + (a * np.cos(ph) + b * np.sin(ph)).sum(axis=1)
    for q3 in (1.2, 1.6, 2.0):
        shifted = series(kd.f_a0, kd.f_a, kd.f_b, kd.f_offset, q3)
        expect = series(kd.f_a0, base[0], base[1], base[2], q3 - sh[:, 0]) + sh[:, 1]
        np.testing.assert_allclose(shifted, expect, rtol=0, atol=1e-12)
    sim._set_parameters(None, None, None, None, None, None, None, None)
    assert np.array_equal(kd.f_a, base[0]) and np.array_equal(kd.f_offset, base[2])


def test_landing_distance_rule_releases_at_the_target(felton):
    base = Simulator(felton, "torque").run()
    s = base.summary
    target = s["landing_distance_m"]
    # the landing distance is the drag-free flight of the released ball to the ground
    (x, y), (vx, vy) = s["ball_release_position_m"], s["ball_release_velocity_mps"]
    tf = (vy + math.sqrt(vy * vy + 2 * 9.81 * y)) / 9.81
    assert target == pytest.approx(vx * tf, rel=1e-12)

    def edit(d):
        d["release"].update(rule="landing_distance", landing_distance=target)
    sim = Simulator(_variant(felton, edit), "torque")
    r = sim.run(observe="full")
    assert r.summary["release_time_s"] == pytest.approx(s["release_time_s"], abs=1e-6)
    assert r.summary["landing_distance_m"] == pytest.approx(target, abs=1e-5)
    # a longer target releases earlier (the ball is still flying higher), past the vertical
    longer = 12.6    # m: beyond the re-matched bowler's own 12.43 m
    assert longer > target
    r12 = sim.run(release=longer, observe="full")
    assert r12.summary["landing_distance_m"] == pytest.approx(longer, abs=1e-5)
    assert r12.summary["release_time_s"] < s["release_time_s"]
    i = np.searchsorted(r12.time, r12.summary["release_time_s"]) - 1
    sh, el = r12.points["bowling_shoulder"][i], r12.points["bowling_elbow"][i]
    assert math.atan2(el[1] - sh[1], el[0] - sh[0]) < math.pi / 2


def test_bad_run_arrays_are_named(felton):
    from fastbowl.errors import InputError

    sim = Simulator(felton, "angle")
    with pytest.raises(InputError, match="activations"):
        sim.run(activations=np.zeros((12, 7)))
    with pytest.raises(InputError, match="front_knee"):
        off = np.zeros(N_IC)
        off[IC_NAMES.index("front_knee_angle")] = 0.01   # driven in angle mode
        sim.run(initial=off)
