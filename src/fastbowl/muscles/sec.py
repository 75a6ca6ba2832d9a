"""Series elastic / contractile component solve (thesis eqs 4.8-4.12; conventions.md section 8).

Sign convention (one generator):

- ``theta`` (rad) is the generator's OWN joint angle; it grows as the muscle group lengthens.
- theta = theta_SEC + theta_CC (eq 4.8); the torque is T = T_SEC = k_SEC theta_SEC (eqs 4.9, 4.11),
  positive when the SEC is stretched; it acts to shorten the group (to decrease ``theta``).
- ``omega`` = omega_CC (rad/s) is the CC velocity, positive = concentric (shortening), so
  d(theta_CC)/dt = -omega_CC. theta_CC is an integrator state (the simulator integrates it).
- At each evaluation omega_CC solves  A(t) T_MVC(theta, omega_CC) = k_SEC (theta - theta_CC)
  (the thesis bisects; here a safeguarded Newton iteration inside a bisection bracket, on the
  unknown y = T_omega(omega_CC); see solve_omega_cc).

Clamp. The attainable range of A T_MVC(theta, .) over the bracket [WLO, WHI] (packed columns,
default [-omega_max, +omega_max]) is [A T_theta P(WHI), A T_theta P(WLO)] with
P = T_omega a; as the bracket widens it tends to (-A T_theta Tc, A T_theta a_min Tmax). A target
above it (SEC stretched beyond what the CC can hold, e.g. A -> 0 with theta_SEC > 0) returns
omega_CC = WLO, so the CC lengthens at the bounded rate |WLO| and the SEC unloads; a target
below it (SEC compressed) returns WHI. The returned velocity is continuous in the target (the
clamp engages where the root reaches the bracket end) except when A T_theta = 0 exactly, where
it jumps from WLO to WHI as theta_SEC changes sign (omega = 0 when theta_SEC = 0 too). The ODE
right-hand side stays finite in every case. The torque returned is always the SEC torque.

T_MVC(theta, .) is not strictly monotone for most published parameter sets: the sigmoid
(m = 0.1-0.26 rad/s) can climb faster than T_omega falls, just above omega = 0 or around
omega = -0.2..-0.5 rad/s (bumps <= 0.1 Nm, <= 0.2 % T0; docs/torque-model.md). The bracket update
keeps f(lo) < 0 < f(hi) in the unknown y = T_omega(omega), so a root is always found, and the same
inputs always give the same root.
"""

from __future__ import annotations

import math

from numba import njit

from fastbowl.muscles.torque_surface import (
    AMIN, AZERO, INVM, KSEC, PHI, PLO, T0, W1, WHI, WLO, YHI, YLO, diff_activation,
    omega_of_t_omega, t_omega, t_theta,
)

#: Residual tolerance of the solve, relative to |k_SEC theta_SEC| + A T_theta T0.
REL_TOL = 1e-12
MAX_ITER = 200
#: Residual (relative, as REL_TOL) below which one last unchecked Newton step finishes the solve.
FINAL_STEP = 1e-7


@njit(cache=True)
def _p(omega, p):
    """P(omega) = T_omega(omega) a(omega) (Nm)."""
    return t_omega(omega, p) * diff_activation(omega, p)


@njit(cache=True)
def _sigmoid(omega, p):
    """(a(omega), da/domega) with one exp and one division."""
    x = (omega - p[W1]) * p[INVM]
    if x >= 0.0:
        s = 1.0 / (1.0 + math.exp(-x))
    else:
        e = math.exp(x)
        s = e / (1.0 + e)
    return p[AMIN] + (1.0 - p[AMIN]) * s, (1.0 - p[AMIN]) * s * (1.0 - s) * p[INVM]


@njit(cache=True)
def solve_omega_cc(activation, theta, theta_cc, p):
    """CC velocity omega_CC (rad/s) with A T_MVC(theta, omega_CC) = k_SEC (theta - theta_CC).

    activation A (-), theta and theta_cc (rad), p a packed generator row. Returns the clamped
    bracket end when the target is not attainable (see module docstring).

    The unknown is y = T_omega(omega_CC) (Nm), not omega: T_omega is a strictly decreasing
    hyperbola with an analytic inverse, so f(y) = A T_theta y a(omega(y)) - k_SEC theta_SEC is
    nearly linear in y (only the sigmoid bends it) and Newton converges in 2-4 steps from
    y = target / (A T_theta a(0)), where in omega it crawls along the hyperbola. A bisection
    bracket [T_omega(WHI), T_omega(WLO)] on y guards every step.
    """
    target = p[KSEC] * (theta - theta_cc)
    g = activation * t_theta(theta, p)
    if g == 0.0 and target == 0.0:
        return 0.0
    if g * p[PLO] - target <= 0.0:     # P = T_omega a at the bracket ends is packed (PLO, PHI)
        return p[WLO]
    if g * p[PHI] - target >= 0.0:
        return p[WHI]
    lo = p[YLO]                        # f(lo) < 0 < f(hi)
    hi = p[YHI]
    scale = abs(target) + g * p[T0]
    tol = REL_TOL * scale
    y = target / (g * p[AZERO])
    if not (y > lo and y < hi):
        y = 0.5 * (lo + hi)
    w = 0.0
    for _ in range(MAX_ITER):
        w, dw = omega_of_t_omega(y, p)
        a, da = _sigmoid(w, p)
        f = g * y * a - target
        if abs(f) <= tol:
            return w
        if f < 0.0:
            lo = y
        else:
            hi = y
        if hi - lo <= 1e-15 * (abs(y) + p[T0]):
            return w
        df = g * (a + y * da * dw)
        yn = y - f / df if df > 0.0 else 0.5 * (lo + hi)
        if not (yn > lo and yn < hi):
            yn = 0.5 * (lo + hi)
        elif (abs(f) <= FINAL_STEP * scale and df > 0.5 * g * a
              and (y - p[T0]) * (yn - p[T0]) > 0.0):
            # quadratic convergence: a Newton step from |f| <= 1e-7 scale, where the sigmoid
            # bends f little (df near g a) and the step does not cross the kink at omega = 0
            # (y = T0), leaves a residual ~1e-13 scale; skip re-checking it
            return omega_of_t_omega(yn, p)[0]
        y = yn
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


@njit(cache=True)
def solve_omega_cc_joint_a(activation, a_diff, theta, theta_cc, p):
    """CC velocity with the differential activation a(omega) taken at the JOINT's concentric
    velocity (``a_diff``, given) instead of at omega_CC: A T_theta T_omega(omega_CC) a_diff =
    k_SEC theta_SEC. T_omega is strictly decreasing with an analytic inverse, so the root is
    unique and closed-form (no iteration), and the CC dynamics stay well conditioned; the
    thesis's form (a at omega_CC) is not monotone for its parameters (module docstring), which
    makes the root jump and the ODE stiff. Clamped to [WLO, WHI] like solve_omega_cc.
    """
    target = p[KSEC] * (theta - theta_cc)
    g = activation * t_theta(theta, p) * a_diff
    if g <= 0.0:
        if target > 0.0:
            return p[WLO]
        if target < 0.0:
            return p[WHI]
        return 0.0
    y = target / g
    if y >= p[YLO]:
        return p[WLO]
    if y <= p[YHI]:
        return p[WHI]
    return omega_of_t_omega(y, p)[0]


@njit(cache=True)
def solve_omega_cc_stage(activation, a_diff, theta, r, hg, p):
    """CC velocity of an implicit (diagonally implicit Runge-Kutta) stage for theta_CC.

    The stage value of the CC angle is theta_CC = r - hg omega_CC (r: the stage's explicit part,
    hg = h a_ii > 0: step times the diagonal coefficient; d(theta_CC)/dt = -omega_CC), and the
    balance A T_MVC(theta, omega_CC) = k_SEC (theta - theta_CC) must hold at it, so omega_CC solves

        f(y) = g y a(omega(y)) - k_SEC hg omega(y) - k_SEC (theta - r) = 0,  y = T_omega(omega_CC),

    g = A T_theta, a = the sigmoid at omega (``a_diff < 0``, the thesis's "contractile" reading)
    or the given joint-velocity value (``a_diff >= 0``, the "joint" reading). Returns omega_CC;
    the caller sets theta_CC = r - hg omega_CC. The same physics as solve_omega_cc (the balance
    is the model's), only evaluated at the end of the implicit stage. Clamped to [WLO, WHI]
    exactly as solve_omega_cc (the clamped value still satisfies theta_CC = r - hg omega).

    The term -k_SEC hg omega(y) is strictly increasing in y, so f is monotone, and the root unique
    and continuous in the inputs, whenever k_SEC hg exceeds the largest slope g dP/domega of the
    sigmoid bumps (docs/torque-model.md; dP/domega reaches ~0.1-3 Nm s/rad for the thesis
    generators, so hg of order 1e-3 s or more), and also when g = 0 (T_theta clipped at zero),
    where the explicit form has no solution except the clamp and switches between WLO and WHI
    (the CC then follows the joint: theta_SEC -> 0, the exact sliding-mode limit). At the
    reference run's hg (~1e-5 s) the balance has three roots in ~1.3 % of the stage solves
    (measured by a helper on the matched trial before the heel/MTP changes; mostly the wrist
    generators, 10 and 11): the bracketed Newton iteration from its first guess picks one,
    deterministically; another first guess picks another there, so the guess is part of the
    model's numerical definition.
    """
    kh = p[KSEC] * hg
    target = p[KSEC] * (theta - r)
    g = activation * t_theta(theta, p)
    fixed = a_diff >= 0.0
    if fixed:
        g = g * a_diff
    # f at the bracket ends: y = YLO <-> omega = WHI, y = YHI <-> omega = WLO
    if fixed:
        flo = g * p[YLO] - kh * p[WHI] - target
        fhi = g * p[YHI] - kh * p[WLO] - target
    else:
        flo = g * p[PHI] - kh * p[WHI] - target
        fhi = g * p[PLO] - kh * p[WLO] - target
    if fhi <= 0.0:
        return p[WLO]
    if flo >= 0.0:
        return p[WHI]
    lo = p[YLO]
    hi = p[YHI]
    scale = abs(target) + g * p[T0] + kh * p[WHI]
    tol = REL_TOL * scale
    # first guess: the linear interpolation of f between the bracket ends (exact when g = 0 and
    # omega(y) ~ linear), then safeguarded Newton
    y = lo + (hi - lo) * (-flo) / (fhi - flo)
    w = 0.0
    for _ in range(MAX_ITER):
        w, dw = omega_of_t_omega(y, p)
        if fixed:
            a = 1.0
            da = 0.0
        else:
            a, da = _sigmoid(w, p)
        f = g * y * a - kh * w - target
        if abs(f) <= tol:
            return w
        if f < 0.0:
            lo = y
        else:
            hi = y
        if hi - lo <= 1e-15 * (abs(y) + p[T0]):
            return w
        df = g * (a + y * da * dw) - kh * dw
        yn = y - f / df if df > 0.0 else 0.5 * (lo + hi)
        if not (yn > lo and yn < hi):
            yn = 0.5 * (lo + hi)
        y = yn
    return w
