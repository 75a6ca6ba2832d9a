"""Series elastic / contractile solve (eqs 4.8-4.12)."""

import numpy as np
import pytest

from fastbowl.muscles.layout import GENERATORS
from fastbowl.muscles.sec import initial_theta_cc, solve_omega_cc
from fastbowl.muscles.torque_surface import (
    KSEC, T0, THOPT, WHI, WLO, diff_activation, t_mvc, t_theta,
)

import _muscle_reference as ref


def test_solution_satisfies_torque_balance(packed, rng):
    """Random states inside the attainable range: A T_MVC(theta, w) = k_SEC theta_SEC to 1e-10
    relative (the brief asks 1e-9), half of them near w = 0, where the kink and the sigmoid's
    non-monotone bumps are."""
    gen = packed[0]
    n = 0
    for _ in range(20000):
        i = rng.integers(12)
        p = gen[i]
        a = rng.uniform(0.01, 1.0)
        th = p[THOPT] + rng.uniform(-1.0, 1.0)
        w_true = rng.uniform(p[WLO], p[WHI]) if rng.uniform() < 0.5 else rng.uniform(-1.0, 1.0)
        # a target the CC can meet, produced by a known velocity
        target = a * t_mvc(th, w_true, p)
        th_cc = th - target / p[KSEC]
        w = solve_omega_cc(a, th, th_cc, p)
        resid = a * t_mvc(th, w, p) - p[KSEC] * (th - th_cc)
        scale = abs(target) + a * t_theta(th, p) * p[T0]
        if scale == 0.0:
            continue
        assert abs(resid) <= 1e-10 * scale, (GENERATORS[i], a, th, w_true, w, resid)
        n += 1
    assert n > 15000


def test_monotone_generator_recovers_the_velocity_and_matches_brent(thesis_table, packed, rng):
    """Hip extension's T_MVC(.) is strictly decreasing in w, so the root is unique."""
    i = GENERATORS.index("front_hip_extension")
    p, g = packed[0][i], thesis_table["generators"]["front_hip_extension"]
    for _ in range(300):
        a = rng.uniform(0.05, 1.0)
        th = p[THOPT] + rng.uniform(-0.8, 0.8)
        w_true = rng.uniform(0.999 * p[WLO], 0.999 * p[WHI])
        th_cc = th - a * t_mvc(th, w_true, p) / p[KSEC]
        w = solve_omega_cc(a, th, th_cc, p)
        assert w == pytest.approx(w_true, rel=1e-8, abs=1e-8)
        assert w == pytest.approx(ref.cc_velocity(a, th, th_cc, g, p[WLO], p[WHI]), rel=1e-8, abs=1e-8)


def test_unattainable_targets_clamp_to_the_documented_range(packed):
    p = packed[0][GENERATORS.index("front_knee_extension")]
    th = p[THOPT]
    # SEC stretched beyond the eccentric maximum: the CC lengthens at the bounded rate
    assert solve_omega_cc(1.0, th, th - 2.0 * p[T0] * 1.4 / p[KSEC], p) == p[WLO]
    # SEC compressed beyond what the hyperbola reaches: bounded shortening
    assert solve_omega_cc(1.0, th, th + 1.0 * p[T0] / p[KSEC], p) == p[WHI]
    # no activation: any stretch unloads at the bounded rate; a slack SEC stays put
    assert solve_omega_cc(0.0, th, th - 0.01, p) == p[WLO]
    assert solve_omega_cc(0.0, th, th + 0.01, p) == p[WHI]
    assert solve_omega_cc(0.0, th, th, p) == 0.0
    # far from the optimum angle T_theta = 0 and the same holds
    assert solve_omega_cc(1.0, th + 5.0, th + 5.0 - 0.01, p) == p[WLO]
    # continuity at the clamp: a target just inside the range gives a velocity near the bound
    t_lo = t_mvc(th, p[WLO], p)
    w = solve_omega_cc(1.0, th, th - (t_lo * (1 - 1e-9)) / p[KSEC], p)
    assert w == pytest.approx(p[WLO], abs=1e-3)


def test_isometric_contraction_settles_at_sec_torque(packed):
    """Joint held fixed at constant activation: integrate d(theta_CC)/dt = -w_CC to rest; the
    torque settles at k_SEC theta_SEC = A T0 T_theta a(0) (the isometric MVC at that angle)."""
    for i in range(12):
        p = packed[0][i]
        a = 0.7
        th = p[THOPT] + 0.1
        th_cc = th  # start slack: the CC shortens and stretches the SEC
        dt = 1e-4
        for _ in range(20000):  # 2 s, explicit Euler is stable (k_SEC dt / slope << 1)
            th_cc += -solve_omega_cc(a, th, th_cc, p) * dt
        w = solve_omega_cc(a, th, th_cc, p)
        assert abs(w) < 1e-6, GENERATORS[i]
        T = p[KSEC] * (th - th_cc)
        assert T == pytest.approx(a * p[T0] * t_theta(th, p) * diff_activation(0.0, p), rel=1e-5)


def test_initialisation_balances_torque_at_the_joint_velocity(packed, rng):
    gen = packed[0]
    for _ in range(200):
        i = rng.integers(12)
        p = gen[i]
        a = rng.uniform(0.05, 1.0)
        th = p[THOPT] + rng.uniform(-0.6, 0.6)
        th_dot = rng.uniform(-10.0, 10.0)
        th_cc = initial_theta_cc(a, th, th_dot, p)
        # eq 4.10: w_CC = concentric joint velocity = -theta_dot; torque balance holds there
        assert p[KSEC] * (th - th_cc) == pytest.approx(a * t_mvc(th, -th_dot, p), rel=1e-12, abs=1e-12)
        w = solve_omega_cc(a, th, th_cc, p)
        assert a * t_mvc(th, w, p) == pytest.approx(p[KSEC] * (th - th_cc), rel=1e-9, abs=1e-9)
