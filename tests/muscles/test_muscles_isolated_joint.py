"""One isolated joint: a rigid segment on a pin, loaded by gravity and driven by one torque
generator with a series elastic component, integrated two independent ways:

1. the compiled kernels (activation_level, solve_omega_cc, initial_theta_cc) inside a numba
   fixed-step RK4 loop, as the simulator will call them;
2. scipy solve_ivp (DOP853, tight tolerances) on the readable numpy/brentq implementation in
   _muscle_reference.py.

Segment: mass 40 kg, COM 0.5 m from the pin, 11 kg m^2 about the pin; phi from the horizontal.
The generator (hip extension parameters, whose T_MVC is monotone in omega so the CC velocity is
unique) has its own angle theta = 5.5 - phi: gravity pulls phi down and lengthens it, the muscle
torque T = k_SEC (theta - theta_CC) raises phi:  I phi'' = T - m g l cos(phi).
"""

import math

import numpy as np
import pytest
from numba import njit
from scipy.integrate import solve_ivp

from fastbowl.muscles.activation import activation_level
from fastbowl.muscles.layout import GENERATORS
from fastbowl.muscles.sec import initial_theta_cc, solve_omega_cc
from fastbowl.muscles.torque_surface import KSEC, WHI, WLO

import _muscle_reference as ref

I_PIN, MGL, C_ANGLE = 11.0, 40.0 * 9.81 * 0.5, 5.5
PROFILE = np.array([0.2, 0.9, 0.02, 0.10, 0.3, 0.05, 0.10])   # a0 a1 ts1 tr1 a2 ts2 tr2
PHI0, PHIDOT0, T_END = 1.2, -2.0, 0.4


@njit(cache=True)
def _rhs(t, y, p, prof, out):
    phi, phidot, th_cc = y[0], y[1], y[2]
    th = C_ANGLE - phi
    a = activation_level(t, prof)
    w = solve_omega_cc(a, th, th_cc, p)
    torque = p[KSEC] * (th - th_cc)
    out[0] = phidot
    out[1] = (torque - MGL * math.cos(phi)) / I_PIN
    out[2] = -w


@njit(cache=True)
def _rk4(y0, p, prof, dt, n, every):
    y = y0.copy()
    k1, k2, k3, k4, tmp = np.empty(3), np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    out = np.empty((n // every + 1, 3))
    out[0] = y
    t = 0.0
    for s in range(n):
        _rhs(t, y, p, prof, k1)
        tmp[:] = y + 0.5 * dt * k1
        _rhs(t + 0.5 * dt, tmp, p, prof, k2)
        tmp[:] = y + 0.5 * dt * k2
        _rhs(t + 0.5 * dt, tmp, p, prof, k3)
        tmp[:] = y + dt * k3
        _rhs(t + dt, tmp, p, prof, k4)
        y += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        t += dt
        if (s + 1) % every == 0:
            out[(s + 1) // every] = y
    return out


def test_isolated_joint_kernels_match_independent_scipy_integration(thesis_table, packed):
    name = "front_hip_extension"
    p = packed[0][GENERATORS.index(name)]
    g = thesis_table["generators"][name]
    w_lo, w_hi = p[WLO], p[WHI]

    # --- compiled kernels, RK4 at 2e-5 s
    th0 = C_ANGLE - PHI0
    thcc0 = initial_theta_cc(activation_level(0.0, PROFILE), th0, -PHIDOT0, p)
    dt, every = 2e-5, 500
    n = int(round(T_END / dt))
    ours = _rk4(np.array([PHI0, PHIDOT0, thcc0]), p, PROFILE, dt, n, every)
    t_out = np.arange(ours.shape[0]) * dt * every

    # --- readable implementation, scipy
    A0 = ref.ramp_profile(0.0, *PROFILE)
    # eq 4.10 written out: CC velocity = concentric joint velocity = -d(theta)/dt = phidot0
    w0 = PHIDOT0
    thcc0_ref = th0 - A0 * ref.mvc(th0, w0, g) / g["sec_stiffness"]
    assert thcc0_ref == pytest.approx(thcc0, rel=1e-13)

    def f(t, y):
        phi, phidot, th_cc = y
        th = C_ANGLE - phi
        A = ref.ramp_profile(t, *PROFILE)
        w = ref.cc_velocity(A, th, th_cc, g, w_lo, w_hi)
        T = g["sec_stiffness"] * (th - th_cc)
        return [phidot, (T - MGL * math.cos(phi)) / I_PIN, -w]

    sol = solve_ivp(f, (0.0, T_END), [PHI0, PHIDOT0, thcc0_ref], method="DOP853",
                    rtol=1e-11, atol=1e-12, t_eval=t_out)
    assert sol.success
    theirs = sol.y.T

    # the motion is not trivial: the segment swings and the SEC torque changes a lot
    assert np.ptp(ours[:, 0]) > 0.3
    assert np.ptp(p[KSEC] * (C_ANGLE - ours[:, 0] - ours[:, 2])) > 150.0
    np.testing.assert_allclose(ours[:, 0], theirs[:, 0], atol=2e-8)      # phi, rad
    np.testing.assert_allclose(ours[:, 1], theirs[:, 1], atol=2e-7)      # phidot, rad/s
    np.testing.assert_allclose(ours[:, 2], theirs[:, 2], atol=2e-8)      # theta_CC, rad
