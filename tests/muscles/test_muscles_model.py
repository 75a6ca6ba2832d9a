"""The assembly joint_torques: each generator pushes its joint the anatomical way, signs agree
with virtual work through the Appendix 12 angle formulas, a readable re-assembly agrees, and the
builders reject bad files."""

import copy
import math

import numpy as np
import pytest

from fastbowl.errors import InputError
from fastbowl.muscles.layout import ACTIONS, GENERATORS, TAU_COORDS
from fastbowl.muscles.model import (
    generator_angle, initial_cc_angles, joint_torques, joint_torques_detail,
    pack_activations, pack_generators, pack_passive,
)
from fastbowl.muscles.passive import RE_KNEE
from fastbowl.muscles.torque_surface import KSEC

import _muscle_reference as ref

D = math.pi / 180
ARE, ASE, Q3 = -92.1 * D, 91.8 * D, 93.6 * D


def ang_from_q(q):
    """Anatomical angles from q21..q29 (dict) with the Appendix 12 formulas (conventions.md s5)."""
    a = np.zeros(13)
    a[0] = math.pi + q["q21"]
    a[1] = math.pi + q["q22"]
    a[2] = math.pi - q["q23"]
    a[3] = (ARE + q["q24"] - math.pi) % (2 * math.pi)
    a[4] = (ARE + q["q25"] - math.pi) % (2 * math.pi)
    a[5] = math.pi + ASE + q["q26"]
    a[6] = math.pi + ASE + q["q29"]
    a[7] = math.pi - q["q28"]
    a[8] = math.pi - q["q27"]
    a[9:] = [math.pi, 140 * D, 150 * D, 100 * D]
    return a


#: Appendix 9/11 initial q (deg): the matched FFC configuration.
Q0 = {"q21": 0.0, "q22": -33.5 * D, "q23": 9.5 * D, "q24": 51 * D, "q25": -242.4 * D,
      "q26": 50.9 * D, "q27": -27.3 * D, "q28": -1.63 * D, "q29": -200 * D}

#: Direction (+1/-1) of each joint action in its q, from the anatomy (conventions.md s5):
#: q22 + = plantarflexion (ABCF larger); q23 + = knee flexion; q24, q25 - = hip flexion (ADRF
#: smaller); q26 - = shoulder flexion (AFSE falls); q27 + = wrist flexion (AJIF > 180 extended);
#: q29 + = bowling-arm circumduction back -> over -> forward (the extensor's action).
ACTION_DIRECTION = {
    "front_ankle_dorsiflexion": ("q22", -1), "front_ankle_plantarflexion": ("q22", +1),
    "front_knee_flexion": ("q23", +1), "front_knee_extension": ("q23", -1),
    "front_hip_flexion": ("q24", -1), "front_hip_extension": ("q24", +1),
    "back_hip_flexion": ("q25", -1), "back_hip_extension": ("q25", +1),
    "front_shoulder_flexion": ("q26", -1), "front_shoulder_extension": ("q26", +1),
    "bowling_wrist_flexion": ("q27", +1), "bowling_wrist_extension": ("q27", -1),
    "bowling_shoulder_extension": ("q29", +1),
}


def _single(packed, k, ang, stretch=0.05):
    """tau_out with only action k active (activation 1) and its SEC stretched by ``stretch``."""
    gen, act, pas = packed
    a1 = np.zeros_like(act)
    a1[:, 2] = 10.0
    a1[k, 0] = 1.0
    pas0 = pas.copy()
    pas0[:] = 0.0  # no passive terms: zero stiffness; exp(0) - exp(0) + 0 = 0 for the R&E pairs
    pas0[RE_KNEE + 9] = -1e3   # and the knee's lone extension-limit exponential exp(c3 + k3 phK) -> 0
    cc = np.array([generator_angle(i, ang, gen) for i in range(12)])
    if k < 12:
        cc[k] -= stretch
    tau, dcc = np.zeros(9), np.zeros(12)
    joint_torques(0.0, ang, np.zeros(13), cc, gen, a1, pas0, tau, dcc)
    return tau


@pytest.mark.parametrize("k", range(len(ACTIONS)))
def test_each_generator_pushes_its_joint_the_anatomical_way(packed, k):
    coord, direction = ACTION_DIRECTION[ACTIONS[k]]
    tau = _single(packed, k, ang_from_q(Q0))
    j = TAU_COORDS.index(coord)
    assert np.sign(tau[j]) == direction
    others = np.delete(tau, j)
    assert np.all(others == 0.0)
    if k < 12:
        assert abs(tau[j]) == pytest.approx(packed[0][k, KSEC] * 0.05)
    else:
        assert tau[j] == pytest.approx(71.0)


@pytest.mark.parametrize("k", range(12))
def test_own_angle_grows_as_the_muscle_lengthens_virtual_work(packed, k):
    """tau_q = -T d(theta_own)/dq, with d/dq by finite differences through ang_from_q."""
    gen = packed[0]
    coord, _ = ACTION_DIRECTION[ACTIONS[k]]
    h = 1e-6
    qp, qm = dict(Q0), dict(Q0)
    qp[coord] += h
    qm[coord] -= h
    dth = (generator_angle(k, ang_from_q(qp), gen) - generator_angle(k, ang_from_q(qm), gen)) / (2 * h)
    assert abs(abs(dth) - 1.0) < 1e-6
    tau = _single(packed, k, ang_from_q(Q0))
    T = gen[k, KSEC] * 0.05
    assert tau[TAU_COORDS.index(coord)] == pytest.approx(-T * dth, rel=1e-9)


def _own_angles(a):
    """Own angles from the docs/torque-model.md table, written out joint by joint."""
    tp = 2 * math.pi
    return [a[1], tp - a[1], a[2], tp - a[2], a[3], tp - a[3], a[4], tp - a[4],
            a[5] - math.pi, 3 * math.pi - a[5], a[8], tp - a[8]]


def test_reassembly_from_the_documented_table(thesis_table, packed, rng):
    gen, act, pas = packed
    tau_sign = [-1, 1, 1, -1, -1, 1, -1, 1, -1, 1, 1, -1]
    tau_idx = [1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6]
    for _ in range(30):
        q = {k: v + rng.uniform(-0.15, 0.15) for k, v in Q0.items()}
        a = ang_from_q(q)
        av = rng.uniform(-5, 5, 13)
        own = _own_angles(a)
        cc = np.array(own) - rng.uniform(-0.02, 0.1, 12)
        t = rng.uniform(-0.05, 0.4)
        tau, dcc = np.zeros(9), np.zeros(12)
        joint_torques(t, a, av, cc, gen, act, pas, tau, dcc)
        expect = np.zeros(9)
        for i, name in enumerate(GENERATORS):
            expect[tau_idx[i]] += tau_sign[i] * thesis_table["generators"][name]["sec_stiffness"] * (own[i] - cc[i])
            A = ref.ramp_profile(t, *act[i])
            w = ref.cc_velocity(A, own[i], cc[i], thesis_table["generators"][name],
                                gen[i, 11], gen[i, 12])
            # same root where T_MVC is monotone; elsewhere both satisfy the balance
            g = thesis_table["generators"][name]
            bal = A * ref.mvc(own[i], -dcc[i], g) - g["sec_stiffness"] * (own[i] - cc[i])
            if gen[i, 11] < -dcc[i] < gen[i, 12]:
                assert abs(bal) <= 1e-9 * (abs(g["sec_stiffness"] * (own[i] - cc[i])) + A * g["T0"])
            if name.endswith("hip_extension") or name == "front_ankle_plantarflexion":
                assert -dcc[i] == pytest.approx(w, rel=1e-8, abs=1e-8)
        expect[8] += 71.0 * ref.ramp_profile(t, *act[12])
        pk, ph = q["q23"] / D, 180 - a[3] / D
        pa = a[1] / D - (90 + 0.628 / D)
        expect[0] += -95868.0 * q["q21"]
        expect[1] += ref.re_ankle(pa, pk)
        expect[2] += ref.re_knee(pa, pk, ph)
        expect[3] -= ref.re_hip(pk, ph)
        expect[7] += ref.elbow(q["q28"], -av[7])
        np.testing.assert_allclose(tau, expect, rtol=1e-9, atol=1e-7)


def test_detail_equals_fast_path_and_initialisation(packed, rng):
    gen, act, pas = packed
    a = ang_from_q(Q0)
    av = rng.uniform(-8, 8, 13)
    cc = initial_cc_angles(a, av, gen, act)
    tau, dcc = np.zeros(9), np.zeros(12)
    joint_torques(0.0, a, av, cc, gen, act, pas, tau, dcc)
    tau2, dcc2, gt, om, po = np.zeros(9), np.zeros(12), np.zeros(13), np.zeros(12), np.zeros(5)
    joint_torques_detail(0.0, a, av, cc, gen, act, pas, tau2, dcc2, gt, om, po)
    np.testing.assert_array_equal(tau, tau2)
    np.testing.assert_array_equal(dcc, dcc2)
    # eq 4.10: at t = 0 the CC moves with the joint, d(theta_CC)/dt = d(theta_own)/dt
    sign = np.array([1, -1] * 6)
    idx = [1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 8, 8]
    mono = [GENERATORS.index(n) for n in ("front_ankle_plantarflexion", "front_hip_extension",
                                          "back_hip_extension")]
    np.testing.assert_allclose(dcc[mono], (sign * av[idx])[mono], rtol=1e-8, atol=1e-8)


def test_builders_reject_bad_files(thesis_table):
    t = copy.deepcopy(thesis_table)
    del t["generators"]["front_knee_flexion"]
    with pytest.raises(InputError, match="front_knee_flexion"):
        pack_generators(t, "b.toml")
    t = copy.deepcopy(thesis_table)
    t["generators"]["front_elbow_flexion"] = dict(t["generators"]["front_knee_flexion"])
    with pytest.raises(InputError, match="front_elbow_flexion"):
        pack_generators(t, "b.toml")
    t = copy.deepcopy(thesis_table)
    t["generators"]["front_knee_flexion"]["T0"] = "big"
    with pytest.raises(InputError, match="T0"):
        pack_generators(t, "b.toml")
    t = copy.deepcopy(thesis_table)
    del t["activations"]["bowling_shoulder_extension"]
    with pytest.raises(InputError, match="bowling_shoulder_extension"):
        pack_activations(t, "b.toml")
    t = copy.deepcopy(thesis_table)
    t["activations"]["back_hip_flexion"]["ts2"] = 0.4
    with pytest.raises(InputError, match="back_hip_flexion.ts2"):
        pack_activations(t, "b.toml")
    assert pack_activations(t, "b.toml", allow_out_of_bounds=True)[ACTIONS.index("back_hip_flexion"), 5] == 0.4
    t = copy.deepcopy(thesis_table)
    del t["passive"]["riener_edrich_knee"]["c3"]
    with pytest.raises(InputError, match="riener_edrich_knee.c3"):
        pack_passive(t, "b.toml")
    t = copy.deepcopy(thesis_table)
    del t["bowling_shoulder"]
    with pytest.raises(InputError, match="bowling_shoulder"):
        pack_generators(t, "b.toml")


def test_outputs_stay_finite_and_bounded_anywhere(packed, rng):
    """Far outside the range of motion, at zero or full activation, with any CC state, the
    right-hand side stays finite and |d(theta_CC)/dt| <= omega_max (the documented clamp)."""
    gen, act, pas = packed
    wmax = gen[:12, 2]
    for _ in range(2000):
        a = rng.uniform(-4 * math.pi, 4 * math.pi, 13)
        av = rng.uniform(-50, 50, 13)
        cc = rng.uniform(-10, 10, 12)
        act2 = act.copy()
        act2[:, [0, 1, 4]] = rng.choice([0.0, 1.0, 0.5], size=(13, 3))
        tau, dcc = np.zeros(9), np.zeros(12)
        joint_torques(rng.uniform(-0.1, 1.0), a, av, cc, gen, act2, pas, tau, dcc)
        assert np.all(np.isfinite(tau)) and np.all(np.isfinite(dcc))
        assert np.all(np.abs(dcc) <= wmax * (1 + 1e-12))


def test_unreduced_hip_and_shoulder_angles_give_the_same_torques(packed):
    gen, act, pas = packed
    a = ang_from_q(Q0)
    b = a.copy()
    b[3] -= 2 * math.pi      # ADRF as ARE + q24 - pi without the mod: -221.1 deg
    b[4] += 4 * math.pi
    b[5] += 2 * math.pi      # AFSE 682.7 deg is 322.7 deg
    av = np.zeros(13)
    cc = initial_cc_angles(a, av, gen, act)
    ta, tb, d = np.zeros(9), np.zeros(9), np.zeros(12)
    joint_torques(0.01, a, av, cc, gen, act, pas, ta, d)
    joint_torques(0.01, b, av, cc, gen, act, pas, tb, d)
    np.testing.assert_allclose(ta, tb, rtol=1e-12, atol=1e-9)
