"""Physical checks of the 9-parameter torque surface (eqs 6.1-6.5) and a comparison with the
published isometric torques (Appendix 6 via felton2014.toml)."""

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from fastbowl.muscles.layout import ACTIONS, GENERATORS
from fastbowl.muscles.torque_surface import (
    AMIN, T0, THOPT, TMAX, WMAX, W1, diff_activation, dt_mvc_domega, dt_omega, t_mvc, t_omega,
    t_theta,
)

import _muscle_reference as ref

ROWS = range(len(GENERATORS))
SHARED_DATA = Path("/work/shared/data/felton2014.toml")
#: felton2014.toml [appendix_6] t_iso_from_table_6_3_nm_derived (Nm): the peak isometric torques
#: that reproduce the Appendix 6 SEC stiffnesses.
T_ISO_APPENDIX_6 = {"dorsiflexion": 43.1, "plantarflexion": 211.0, "knee_flexion": 169.2,
                    "knee_extension": 382.4, "hip_flexion": 170.5, "hip_extension": 449.1,
                    "shoulder_flexion": 98.2, "shoulder_extension": 108.6, "wrist_flexion": 39.2,
                    "wrist_extension": 15.3}


@pytest.mark.parametrize("i", ROWS)
def test_t_omega_isometric_zero_and_eccentric_limit(packed, i):
    p = packed[0][i]
    assert t_omega(0.0, p) == pytest.approx(p[T0], rel=1e-14)
    assert abs(t_omega(p[WMAX], p)) < 1e-10 * p[T0]
    assert t_omega(-1e9, p) == pytest.approx(p[TMAX], rel=1e-8)
    assert p[TMAX] == pytest.approx(1.4 * p[T0], rel=0.03)  # Tables 6.3/6.5: Tmax = 1.4 T0 (rounded)


@pytest.mark.parametrize("i", ROWS)
def test_slope_ratio_at_zero_is_4_3(packed, i):
    p = packed[0][i]
    h = 1e-7
    conc = (t_omega(h, p) - t_omega(0.0, p)) / h
    ecc = (t_omega(0.0, p) - t_omega(-h, p)) / h
    assert ecc / conc == pytest.approx(4.3, rel=1e-5)
    # the analytic derivatives agree with the one-sided differences
    assert dt_omega(0.0, p) == pytest.approx(conc, rel=1e-5)
    assert dt_omega(-1e-12, p) == pytest.approx(ecc, rel=1e-5)


@pytest.mark.parametrize("i", ROWS)
def test_sigmoid_limits(packed, i):
    p = packed[0][i]
    assert diff_activation(-1e6, p) == pytest.approx(p[AMIN], abs=1e-15)
    assert diff_activation(1e6, p) == pytest.approx(1.0, abs=1e-15)
    assert diff_activation(p[W1], p) == pytest.approx(0.5 * (1 + p[AMIN]), rel=1e-14)


@pytest.mark.parametrize("i", ROWS)
def test_torque_angle_peak_and_clip(packed, i):
    p = packed[0][i]
    assert t_theta(p[THOPT], p) == 1.0
    assert t_theta(p[THOPT] + 10.0, p) == 0.0  # clipped: a generator never pushes


def test_dmvc_domega_matches_finite_difference(packed, rng):
    gen = packed[0]
    for _ in range(300):
        i = rng.integers(12)
        p = gen[i]
        th = p[THOPT] + rng.uniform(-0.5, 0.5)
        w = rng.uniform(-15, 25)
        if abs(w) < 1e-3:
            continue
        h = 1e-6
        fd = (t_mvc(th, w + h, p) - t_mvc(th, w - h, p)) / (2 * h)
        assert dt_mvc_domega(th, w, p) == pytest.approx(fd, rel=1e-6, abs=1e-6)


def test_matches_readable_reference(thesis_table, packed, rng):
    gen = packed[0]
    for i, name in enumerate(GENERATORS):
        g = thesis_table["generators"][name]
        for _ in range(40):
            th = g["theta_opt"] + rng.uniform(-1.5, 1.5)
            w = rng.uniform(-30, 40)
            assert t_mvc(th, w, gen[i]) == pytest.approx(ref.mvc(th, w, g), rel=1e-12, abs=1e-12)


def test_isometric_peak_reproduces_appendix_6(packed):
    """T0 a(0) equals the peak isometric torque that Appendix 6 used (published comparison)."""
    iso = dict(T_ISO_APPENDIX_6)
    if SHARED_DATA.exists():  # the extraction the numbers were copied from, when present
        with open(SHARED_DATA, "rb") as f:
            assert tomllib.load(f)["appendix_6"]["t_iso_from_table_6_3_nm_derived"] == iso
    key = {"front_ankle_dorsiflexion": "dorsiflexion", "front_ankle_plantarflexion": "plantarflexion",
           "front_knee_flexion": "knee_flexion", "front_knee_extension": "knee_extension",
           "front_hip_flexion": "hip_flexion", "front_hip_extension": "hip_extension",
           "front_shoulder_flexion": "shoulder_flexion",
           "front_shoulder_extension": "shoulder_extension",
           "bowling_wrist_flexion": "wrist_flexion", "bowling_wrist_extension": "wrist_extension"}
    gen = packed[0]
    for name, k in key.items():
        p = gen[ACTIONS.index(name)]
        assert p[T0] * diff_activation(0.0, p) == pytest.approx(iso[k], abs=0.06), name


def test_agrees_with_subject_numpy_version(thesis_table, packed):
    """Cross-check with src/fastbowl/subject/torque_surface.py (another engineer's numpy version)
    where T_theta >= 0 (that version does not clip T_theta at zero)."""
    from fastbowl.subject import torque_surface as sub

    gen = packed[0]
    for i, name in enumerate(GENERATORS):
        g = thesis_table["generators"][name]
        half = 0.999 / math.sqrt(g["k2"])
        th = np.linspace(g["theta_opt"] - half, g["theta_opt"] + half, 21)
        w = np.linspace(-2 * g["omega_max"], 2 * g["omega_max"], 41)
        TH, W = np.meshgrid(th, w)
        theirs = sub.t_mvc(TH, W, g["T0"], g["omega_max"], g["omega_c"], g["a_min"], g["m"],
                           g["omega_1"], g["k2"], g["theta_opt"], Tmax=g["Tmax"], k_ecc=4.3)
        ours = np.vectorize(lambda a, b: t_mvc(a, b, gen[i]))(TH, W)
        np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-10 * g["T0"])
