"""A second, readable implementation of the muscle equations in plain numpy/scipy, written from
the thesis equations (not from fastbowl.muscles) for the tests to compare against.

Parameters are plain dicts with the bowler-file keys (T0, Tmax, omega_max, omega_c, a_min, m,
omega_1, k2, theta_opt, sec_stiffness).
"""

from __future__ import annotations

import math

from scipy.optimize import brentq


def torque_angle(theta, g):
    """King et al. (2006) quadratic, not allowed below zero."""
    return max(0.0, 1.0 - g["k2"] * (theta - g["theta_opt"]) ** 2)


def torque_velocity(w, g, k=4.3):
    T0, Tmax, wmax, wc = g["T0"], g["Tmax"], g["omega_max"], g["omega_c"]
    Tc = T0 * wc / wmax
    if w >= 0:
        return Tc * (wmax + wc) / (wc + w) - Tc
    we = (Tmax - T0) * wmax * wc / (k * T0 * (wmax + wc))
    return -(Tmax - T0) * we / (we - w) + Tmax


def differential_activation(w, g):
    return g["a_min"] + (1.0 - g["a_min"]) / (1.0 + math.exp(-(w - g["omega_1"]) / g["m"]))


def mvc(theta, w, g):
    return torque_angle(theta, g) * torque_velocity(w, g) * differential_activation(w, g)


def ramp_profile(t, a0, a1, ts1, tr1, a2, ts2, tr2):
    """Activation with ts2 the delay after ramp 1 (conventions.md section 9)."""
    def s(z):
        return 10 * z**3 - 15 * z**4 + 6 * z**5
    t2 = ts1 + tr1 + ts2
    if t <= ts1:
        return a0
    if t <= ts1 + tr1:
        return a0 + (a1 - a0) * s((t - ts1) / tr1)
    if t <= t2:
        return a1
    if t <= t2 + tr2:
        return a1 + (a2 - a1) * s((t - t2) / tr2)
    return a2


def cc_velocity(A, theta, theta_cc, g, w_lo, w_hi):
    """Brent's method on A T_MVC(theta, w) - k_SEC (theta - theta_CC), clamped to [w_lo, w_hi]."""
    target = g["sec_stiffness"] * (theta - theta_cc)

    def f(w):
        return A * mvc(theta, w, g) - target

    if f(w_lo) <= 0:
        return w_lo
    if f(w_hi) >= 0:
        return w_hi
    return brentq(f, w_lo, w_hi, xtol=1e-14, rtol=1e-15, maxiter=500)


# ---- passive torques, from the published equations (degrees in, Nm out) -------------------------

def re_ankle(pa, pk):
    """Riener & Edrich (1999) ankle, + plantarflexing; pa plantarflexion, pk knee flexion (deg)."""
    return math.exp(2.1016 - 0.0843 * pa - 0.0176 * pk) - math.exp(-7.9763 + 0.1949 * pa + 0.0008 * pk) - 1.792


def re_knee(pa, pk, ph):
    return (math.exp(1.800 - 0.0460 * pa - 0.0352 * pk + 0.0217 * ph)
            - math.exp(-3.971 - 0.0004 * pa + 0.0495 * pk - 0.0128 * ph) - 4.820
            + math.exp(2.220 - 0.150 * pk))


def re_hip(pk, ph):
    return math.exp(1.4655 - 0.0034 * pk - 0.0750 * ph) - math.exp(1.3403 - 0.0226 * pk + 0.0305 * ph) + 8.072


def elbow(q28, q28_dot):
    """Eq 6.17 as read (conventions.md section 10), on q28."""
    return -193.0 * (q28 + 0.03) - 0.39 * q28_dot + 20.0 * math.exp(30.0 * (-q28 - 0.24))
