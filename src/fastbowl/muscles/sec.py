"""Series elastic / contractile component solve (thesis eqs 4.8-4.12; conventions.md section 8).

Sign convention (one generator):

- ``theta`` (rad) is the generator's OWN joint angle; it grows as the muscle group lengthens.
- theta = theta_SEC + theta_CC (eq 4.8); the torque is T = T_SEC = k_SEC theta_SEC (eqs 4.9, 4.11),
  positive when the SEC is stretched; it acts to shorten the group (to decrease ``theta``).
- ``omega`` = omega_CC (rad/s) is the CC velocity, positive = concentric (shortening), so
  d(theta_CC)/dt = -omega_CC. theta_CC is an integrator state (the simulator integrates it).
- At each evaluation omega_CC solves  A(t) T_MVC(theta, omega_CC) = k_SEC (theta - theta_CC)
  (the thesis bisects; here a safeguarded Newton iteration inside a bisection bracket).

Clamp. The attainable range of A T_MVC(theta, .) over the bracket [WLO, WHI] (packed columns,
default [-2 omega_max, +2 omega_max]) is [A T_theta P(WHI), A T_theta P(WLO)] with
P = T_omega a; as the bracket widens it tends to (-A T_theta Tc, A T_theta a_min Tmax). A target
above it (SEC stretched beyond what the CC can hold, e.g. A -> 0 with theta_SEC > 0) returns
omega_CC = WLO, so the CC lengthens at the bounded rate |WLO| and the SEC unloads; a target
below it (SEC compressed) returns WHI. The returned velocity is continuous in the target (the
clamp engages where the root reaches the bracket end) except when A T_theta = 0 exactly, where
it jumps from WLO to WHI as theta_SEC changes sign (omega = 0 when theta_SEC = 0 too). The ODE
right-hand side stays finite in every case. The torque returned is always the SEC torque.

T_MVC(theta, .) is not strictly monotone for every published parameter set (for ankle
dorsiflexion the sigmoid rises faster than T_omega falls just above omega = 0, a 0.02 Nm bump);
the bracket update keeps f(lo) > 0 > f(hi), so a root is always found and the same inputs always
give the same root.
"""

from __future__ import annotations

from numba import njit

from fastbowl.muscles.torque_surface import (
    CC, EE, KSEC, T0, TC, TMAX, WC, WE, WHI, WLO, diff_activation, dt_omega,
    d_diff_activation, t_omega, t_theta,
)

#: Residual tolerance of the solve, relative to |k_SEC theta_SEC| + A T_theta T0.
REL_TOL = 1e-12
MAX_ITER = 200


@njit(cache=True)
def _p(omega, p):
    """P(omega) = T_omega(omega) a(omega) (Nm)."""
    return t_omega(omega, p) * diff_activation(omega, p)


@njit(cache=True)
def _dp(omega, p):
    return dt_omega(omega, p) * diff_activation(omega, p) + t_omega(omega, p) * d_diff_activation(omega, p)


@njit(cache=True)
def _guess(y, p, lo, hi):
    """CC velocity (rad/s) at which T_omega a(0) = y, ignoring the sigmoid's variation."""
    if y >= p[T0]:
        if y >= p[TMAX]:
            return lo
        w = p[WE] - p[EE] / (y - p[TMAX])
    else:
        if y + p[TC] <= 0.0:
            return hi
        w = p[CC] / (y + p[TC]) - p[WC]
    if w < lo:
        return lo
    if w > hi:
        return hi
    return w


@njit(cache=True)
def solve_omega_cc(activation, theta, theta_cc, p):
    """CC velocity omega_CC (rad/s) with A T_MVC(theta, omega_CC) = k_SEC (theta - theta_CC).

    activation A (-), theta and theta_cc (rad), p a packed generator row. Returns the clamped
    bracket end when the target is not attainable (see module docstring).
    """
    target = p[KSEC] * (theta - theta_cc)
    g = activation * t_theta(theta, p)
    lo = p[WLO]
    hi = p[WHI]
    if g == 0.0 and target == 0.0:
        return 0.0
    f_lo = g * _p(lo, p) - target
    if f_lo <= 0.0:
        return lo
    f_hi = g * _p(hi, p) - target
    if f_hi >= 0.0:
        return hi
    tol = REL_TOL * (abs(target) + g * p[T0])
    a0 = diff_activation(0.0, p)
    w = _guess(target / (g * a0), p, lo, hi)
    if w <= lo or w >= hi:
        w = 0.5 * (lo + hi)
    for _ in range(MAX_ITER):
        f = g * _p(w, p) - target
        if abs(f) <= tol:
            return w
        # keep f(lo) > 0 > f(hi): f falls (mostly) with omega
        if f > 0.0:
            lo = w
        else:
            hi = w
        if hi - lo <= 1e-15 * (1.0 + abs(w)):
            return w
        df = g * _dp(w, p)
        wn = w - f / df if df < 0.0 else 0.5 * (lo + hi)
        if not (wn > lo and wn < hi):
            wn = 0.5 * (lo + hi)
        w = wn
    return w


@njit(cache=True)
def sec_torque(theta, theta_cc, p):
    """Torque transmitted by the SEC, k_SEC (theta - theta_CC) (Nm)."""
    return p[KSEC] * (theta - theta_cc)


@njit(cache=True)
def initial_theta_cc(activation, theta, theta_dot, p):
    """CC angle (rad) at t = 0 (eq 4.10): omega_CC = concentric joint velocity = -theta_dot
    (clamped to [WLO, WHI]), then theta_CC = theta - A T_MVC(theta, omega_CC) / k_SEC."""
    w = -theta_dot
    if w < p[WLO]:
        w = p[WLO]
    if w > p[WHI]:
        w = p[WHI]
    return theta - activation * t_theta(theta, p) * _p(w, p) / p[KSEC]
