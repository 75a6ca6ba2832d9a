"""Passive torques: the published Riener & Edrich (1999) equations, the MTP spring and the elbow
(eq 6.17); each must resist motion beyond the range of motion."""

import math

import numpy as np
import pytest

from fastbowl.muscles.model import joint_torques_detail
from fastbowl.muscles.passive import (
    RE_ANKLE, RE_HIP, RE_KNEE, riener_edrich_ankle, riener_edrich_hip, riener_edrich_knee,
)

import _muscle_reference as ref

D = math.pi / 180


def test_riener_edrich_coefficients_are_the_published_ones(packed, rng):
    pas = packed[2]
    for _ in range(200):
        pa, pk, ph = rng.uniform(-30, 50), rng.uniform(-10, 120), rng.uniform(-20, 120)
        assert riener_edrich_ankle(pa, pk, pas[RE_ANKLE:RE_ANKLE + 7]) == pytest.approx(ref.re_ankle(pa, pk), rel=1e-12, abs=1e-12)
        assert riener_edrich_knee(pa, pk, ph, pas[RE_KNEE:RE_KNEE + 11]) == pytest.approx(ref.re_knee(pa, pk, ph), rel=1e-12, abs=1e-12)
        assert riener_edrich_hip(pk, ph, pas[RE_HIP:RE_HIP + 7]) == pytest.approx(ref.re_hip(pk, ph), rel=1e-12, abs=1e-12)


def _passive_only(packed, ang, angvel=None):
    """tau_out with every generator silent (zero activation, slack SEC)."""
    gen, act, pas = packed
    act0 = np.zeros_like(act)
    act0[:, 2] = 10.0  # ramps start after the instant looked at: all levels zero
    ang = np.asarray(ang, float)
    angvel = np.zeros(13) if angvel is None else np.asarray(angvel, float)
    from fastbowl.muscles.model import generator_angle
    cc = np.array([generator_angle(i, ang, gen) for i in range(12)])
    tau, dcc, gt, om, po = np.zeros(9), np.zeros(12), np.zeros(13), np.zeros(12), np.zeros(5)
    joint_torques_detail(0.0, ang, angvel, cc, gen, act0, pas, tau, dcc, gt, om, po)
    assert np.all(gt == 0.0)
    return tau


def _ffc():
    """Matched initial configuration (Table 9.1 / Appendix 11), anatomical angles in rad."""
    return np.array([180, 146.5, 170.5, 138.9, 205.7, 322.7, 71.8, 181.63, 207.3, 180, 140, 150, 100]) * D


def test_knee_resists_hyperextension_and_deep_flexion(packed):
    a = _ffc()
    a[2] = 200 * D                        # 20 deg hyperextension (Table 8.2 limit)
    hyper = _passive_only(packed, a)[2]
    a[2] = 210 * D
    more = _passive_only(packed, a)[2]
    assert 0 < hyper < more               # q23 positive = flexion: pushes back into flexion
    a[2] = 40 * D                         # 140 deg flexion
    assert _passive_only(packed, a)[2] < 0


def test_ankle_resists_extreme_plantar_and_dorsiflexion(packed):
    a = _ffc()
    a[1] = (126 + 55) * D                 # 55 deg plantarflexion
    assert _passive_only(packed, a)[1] < -5   # q22 positive = plantarflexion
    a[1] = (126 - 30) * D                 # 30 deg dorsiflexion
    assert _passive_only(packed, a)[1] > 5


def test_hip_resists_extreme_flexion_and_hyperextension(packed):
    a = _ffc()
    a[3] = 50 * D                         # 130 deg hip flexion (ADRF small = flexed)
    assert _passive_only(packed, a)[3] > 5    # q24 positive = towards extension
    a[3] = 205 * D                        # 25 deg hyperextension
    assert _passive_only(packed, a)[3] < -5


def test_passive_torques_small_in_mid_range(packed):
    """Section 8.4: passive ankle/knee/hip torques stayed below ~25 Nm in the matched run."""
    tau = _passive_only(packed, _ffc())
    assert np.all(np.abs(tau[1:4]) < 25)


def test_elbow_limit_and_spring(packed):
    a = _ffc()
    vals = []
    for deg in (180.0, 181.72, 190.0, 194.0, 198.0, 205.0):
        a[7] = deg * D
        vals.append(_passive_only(packed, a)[7])
        q28 = math.pi - deg * D
        assert vals[-1] == pytest.approx(ref.elbow(q28, 0.0), rel=1e-12, abs=1e-12)
    assert abs(vals[1]) < 0.1                 # rests at 1.7 deg hyperextension (q28 = -0.03)
    assert np.all(np.diff(vals[1:]) > 0)      # hyperextension (q28 < 0) met by a growing q28 torque
    assert vals[-1] > 100                     # the exponential limit dominates beyond 194 deg
    # damping: elbow opening (AIHF rising, q28 falling) is resisted
    a[7] = 190 * D
    v = np.zeros(13)
    v[7] = 5.0
    assert _passive_only(packed, a, v)[7] - vals[2] == pytest.approx(0.39 * 5.0)


def test_front_mtp_spring(packed):
    a = _ffc()
    a[0] = math.pi + 0.01
    assert _passive_only(packed, a)[0] == pytest.approx(-958.68)
    a[0] = math.pi - 0.01
    assert _passive_only(packed, a)[0] == pytest.approx(958.68)
