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


@njit(cache=True, inline="always")
def _start(activation, a_diff, theta, r, hg, p):
    """Set-up of one CC solve (every variant): the clamps, the bracket and the first guess.

    hg > 0: the implicit stage (solve_omega_cc_stage; ``r`` its explicit part); hg <= 0: the
    explicit balance with theta_CC = ``r`` given (solve_omega_cc if ``a_diff`` < 0, else the
    closed form of solve_omega_cc_joint_a). ``a_diff`` >= 0: the differential activation is
    that fixed value, < 0: the sigmoid at omega_CC.

    Returns the iteration state (y, lo, hi, w, done) and its constants (g, kh, target, tol,
    fstep, fixed): f(y) = g y a - kh omega(y) - target on y = T_omega(omega) in [lo, hi];
    ``done`` True: ``w`` is the answer (a clamp or the closed form), no iteration needed.
    """
    fixed = a_diff >= 0.0
    g = activation * t_theta(theta, p)
    if hg <= 0.0:
        target = p[KSEC] * (theta - r)
        if fixed:
            # closed form: T_omega is strictly decreasing with an analytic inverse
            g = g * a_diff
            if g <= 0.0:
                w = p[WLO] if target > 0.0 else (p[WHI] if target < 0.0 else 0.0)
            else:
                y = target / g
                if y >= p[YLO]:
                    w = p[WLO]
                elif y <= p[YHI]:
                    w = p[WHI]
                else:
                    w = omega_of_t_omega(y, p)[0]
            return 0.0, 0.0, 0.0, w, True, g, 0.0, target, 0.0, 0.0, True
        if g == 0.0 and target == 0.0:
            return 0.0, 0.0, 0.0, 0.0, True, g, 0.0, target, 0.0, 0.0, False
        # P = T_omega a at the bracket ends is packed (PLO, PHI)
        if g * p[PLO] - target <= 0.0:
            return 0.0, 0.0, 0.0, p[WLO], True, g, 0.0, target, 0.0, 0.0, False
        if g * p[PHI] - target >= 0.0:
            return 0.0, 0.0, 0.0, p[WHI], True, g, 0.0, target, 0.0, 0.0, False
        lo = p[YLO]                    # f(lo) < 0 < f(hi)
        hi = p[YHI]
        scale = abs(target) + g * p[T0]
        y = target / (g * p[AZERO])
        if not (y > lo and y < hi):
            y = 0.5 * (lo + hi)
        return y, lo, hi, 0.0, False, g, 0.0, target, REL_TOL * scale, FINAL_STEP * scale, False
    kh = p[KSEC] * hg
    target = p[KSEC] * (theta - r)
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
        return 0.0, 0.0, 0.0, p[WLO], True, g, kh, target, 0.0, 0.0, fixed
    if flo >= 0.0:
        return 0.0, 0.0, 0.0, p[WHI], True, g, kh, target, 0.0, 0.0, fixed
    lo = p[YLO]
    hi = p[YHI]
    scale = abs(target) + g * p[T0] + kh * p[WHI]
    # first guess: the linear interpolation of f between the bracket ends (exact when g = 0 and
    # omega(y) ~ linear), then safeguarded Newton
    y = lo + (hi - lo) * (-flo) / (fhi - flo)
    return y, lo, hi, 0.0, False, g, kh, target, REL_TOL * scale, -1.0, fixed


@njit(cache=True, inline="always")
def _step(y, lo, hi, g, kh, target, tol, fstep, fixed, p):
    """One safeguarded Newton step of a CC solve on f(y) = g y a - kh omega(y) - target (see
    _start); returns the new (y, lo, hi, w, done), ``w`` = omega(y) at the point evaluated.

    Stops when |f| <= tol, when the bracket has collapsed, or (fstep >= 0) after an unchecked
    final Newton step from |f| <= fstep, where the sigmoid bends f little (df near g a) and the
    step does not cross the kink at omega = 0 (y = T0): quadratic convergence leaves a residual
    ~1e-13 scale there.
    """
    w, dw = omega_of_t_omega(y, p)
    if fixed:
        a = 1.0
        da = 0.0
    else:
        a, da = _sigmoid(w, p)
    f = g * y * a - kh * w - target
    if abs(f) <= tol:
        return y, lo, hi, w, True
    if f < 0.0:
        lo = y
    else:
        hi = y
    if hi - lo <= 1e-15 * (abs(y) + p[T0]):
        return y, lo, hi, w, True
    df = g * (a + y * da * dw) - kh * dw
    yn = y - f / df if df > 0.0 else 0.5 * (lo + hi)
    if not (yn > lo and yn < hi):
        yn = 0.5 * (lo + hi)
    elif abs(f) <= fstep and df > 0.5 * g * a and (y - p[T0]) * (yn - p[T0]) > 0.0:
        return yn, lo, hi, omega_of_t_omega(yn, p)[0], True
    return yn, lo, hi, w, False


@njit(cache=True)
def _solve(activation, a_diff, theta, r, hg, p):
    """One CC solve, start to finish (the scalar entry points below)."""
    y, lo, hi, w, done, g, kh, target, tol, fstep, fixed = _start(activation, a_diff, theta, r,
                                                                  hg, p)
    for _ in range(MAX_ITER):
        if done:
            break
        y, lo, hi, w, done = _step(y, lo, hi, g, kh, target, tol, fstep, fixed, p)
    return w


@njit(cache=True, inline="always")
def solve4(s0, s1, s2, s3, p0, p1, p2, p3):
    """Four CC solves at once, from their _start tuples: each does exactly the steps of _solve
    (same iterates, same answer), but the four independent Newton chains are interleaved, so
    the CPU overlaps them instead of waiting on each exp and division in turn. Returns the four
    omega_CC (rad/s)."""
    y0, lo0, hi0, w0, d0, g0, kh0, tg0, tol0, fs0, fx0 = s0
    y1, lo1, hi1, w1, d1, g1, kh1, tg1, tol1, fs1, fx1 = s1
    y2, lo2, hi2, w2, d2, g2, kh2, tg2, tol2, fs2, fx2 = s2
    y3, lo3, hi3, w3, d3, g3, kh3, tg3, tol3, fs3, fx3 = s3
    for _ in range(MAX_ITER):
        if d0 and d1 and d2 and d3:
            break
        if not d0:
            y0, lo0, hi0, w0, d0 = _step(y0, lo0, hi0, g0, kh0, tg0, tol0, fs0, fx0, p0)
        if not d1:
            y1, lo1, hi1, w1, d1 = _step(y1, lo1, hi1, g1, kh1, tg1, tol1, fs1, fx1, p1)
        if not d2:
            y2, lo2, hi2, w2, d2 = _step(y2, lo2, hi2, g2, kh2, tg2, tol2, fs2, fx2, p2)
        if not d3:
            y3, lo3, hi3, w3, d3 = _step(y3, lo3, hi3, g3, kh3, tg3, tol3, fs3, fx3, p3)
    return w0, w1, w2, w3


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
    return _solve(activation, -1.0, theta, theta_cc, 0.0, p)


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
    return _solve(activation, a_diff, theta, theta_cc, 0.0, p)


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
    reference run's hg (~1e-5 s) the balance has three roots in ~1.3 % of the solves (mostly the
    wrist generators, 10 and 11): the bracketed Newton iteration from the linear-interpolation
    guess picks one, deterministically; another first guess picks another there (measured), so
    the guess is part of the model's numerical definition.
    """
    return _solve(activation, a_diff, theta, r, hg, p)
