"""Right-hand side and variable-step embedded Runge-Kutta integration, all compiled.

State vector y = [q_free (nf), u_free (nf), impulse (4: front x, y, back x, y), extra (ne)]:
the free generalised coordinates and speeds, the ground-reaction impulse integrated as
quadrature states (so the impulse is exact to the integration tolerance), and room for further
states (the torque generators' contractile-component angles).

Discrete state carried between steps (never inside a step): each contact point's touchdown x
(NaN until it touches down; reset at take-off) and whether the hand-ball springs are on. Ball
release is an event: the anatomical bowling-shoulder angle reaching the release angle, located by
bisection on a cubic Hermite interpolant and then stepped to exactly.

``kd`` here is the free-coordinate path's tables (kernel.FreeTables, from kernel.free_tables):
the right-hand side works in the free coordinates directly (kernel.free_system).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, typeof
from numba.core import types

from fastbowl.forces.contact import contact_update, initial_contact
from fastbowl.model import layout as L
from fastbowl.muscles.model import joint_torques_stage
from fastbowl.simulate import ballistics
from fastbowl.simulate.free import grip_stage, wobble_stage_rates, wobble_stage_system
from fastbowl.simulate.jitcache import call
from fastbowl.simulate.kernel import (TRUNK, anatomical_angles, envelope_cholesky_solve,
                                      fill_driven, free_system, trunk_functions)

Q_BOWLING_SHOULDER = L.CI["bowling_shoulder"]
F_ASE = L.FI["ASE"]
A_UPPER_ARM = L.AI["h"]
N_IMPULSE = 4

# status codes returned by integrate()
RELEASED = 0
NO_RELEASE = 1      # reached t_max without releasing the ball
DIVERGED_NONFINITE = 2
DIVERGED_STEP = 3   # step size collapsed
DIVERGED_STEPS = 4  # too many steps
DIVERGED_SOLVE = 5  # mass matrix not positive definite


class SimConfig(NamedTuple):
    free: np.ndarray       # int64[nf] full-coordinate indices of the free coordinates
    driven: np.ndarray     # int64[nd] full-coordinate indices of the driven joints
    contact_on: bool
    tau_t: np.ndarray      # float64[nt] times of the joint-torque table (s)
    tau_v: np.ndarray      # float64[nt, N_JOINTS] joint torques (Nm, q-positive) linearly interpolated
    release_rule: int      # which release rule release_g evaluates (RELEASE_* below)
    release_par: np.ndarray  # float64[N_RELEASE_PAR] that rule's parameters (see release_g)
    release_on: bool       # look for the release event
    n_extra: int           # extra states after the impulses (12 CC angles with muscles, else 0)
    muscles_on: bool       # torque generators + passive torques on the torque-driven joints
    gen: np.ndarray        # float64[N_GEN, GEN_NCOL] packed torque generators (fastbowl.muscles)
    act: np.ndarray        # float64[N_GEN, N_ACT_PAR] activation profiles
    pas: np.ndarray        # float64[PAS_N] passive torques
    cc_activation: bool    # differential activation at the CC velocity (thesis literal) instead
                           # of at the joint velocity (default; well conditioned)
    grip_implicit: bool = True  # IMEX pairs: the ball's two speeds in the implicit part (the grip
                                # dampers; free.grip_stage), else explicit
    wobble_implicit: bool = True  # IMEX pairs: the wobbling dampers in the implicit part
                                  # (free.wobble_stage_system), else explicit


#: release rules (SimConfig.release_rule); release_g evaluates each as data, the loop never changes
RELEASE_SHOULDER_ANGLE = 0   # par[0]: the anatomical bowling-shoulder angle AHSE at release (rad)
RELEASE_LANDING_DISTANCE = 1  # par[0]: landing distance (m), par[1]: ground height (m),
                              # par[2]: gravity magnitude (m/s^2); armed once the bowling upper
                              # arm has passed the vertical (thesis 9.1)
RELEASE_RULES = {"shoulder_angle": RELEASE_SHOULDER_ANGLE,
                 "landing_distance": RELEASE_LANDING_DISTANCE}
N_RELEASE_PAR = 4


class Settings(NamedTuple):
    """Integration settings of integrate() (SI units)."""

    t_max: float           # s: stop here if the ball has not been released
    rtol: float
    atol: float
    h0: float              # s: first step
    hmax: float            # s: largest step (the step of a fixed-step method)
    max_steps: int
    after_release: float   # s of free ball flight simulated after release
    beta: float = 0.0      # step-size control: exponent of the previous accepted error (PI
                           # control, Hairer & Wanner's "stabilized" controller); 0 = the
                           # elementary controller h * 0.9 err^(-1/(p+1))


class Outputs(NamedTuple):
    """Output samples integrate() fills: at times t (s), the state y [n, ny], the touchdown x
    of each contact point x0 [n, 6] (NaN: not in contact) and the hand-ball spring flag ball [n]."""

    t: np.ndarray
    y: np.ndarray
    x0: np.ndarray
    ball: np.ndarray


class Scratch(NamedTuple):
    """Work arrays of integrate() (integrate_scratch): stage slopes k [stages, n]; v [8, n]: y,
    ynew, ytmp, err, yint, fprev, yprev and the state at release; c [3, 6]: x0, pen_prev, xprev;
    inside [6] (bool) and bounces [6] (int64, take-offs of each contact point)."""

    k: np.ndarray
    v: np.ndarray
    c: np.ndarray
    inside: np.ndarray
    bounces: np.ndarray


class Tableau(NamedTuple):
    a: np.ndarray   # [s, s]
    b: np.ndarray   # [s] solution weights
    e: np.ndarray   # [s] error weights (b - b_hat); all zero for a fixed-step method
    c: np.ndarray   # [s]
    order: int      # order used in the step-size exponent (the lower of the pair)
    fsal: bool
    adaptive: bool
    ai: np.ndarray  # [s, s] implicit (ESDIRK) coefficients of an IMEX additive pair, used for the
                    # CC-angle states (all zero for an explicit method); b, e, c are shared
    imex: bool      # additive implicit-explicit pair: CC angles implicit, the rest explicit


def n_states(sim: SimConfig) -> int:
    return 2 * sim.free.shape[0] + N_IMPULSE + sim.n_extra


@njit(cache=True, inline="always")
def _torques(sim, t, tau):
    nt = sim.tau_t.shape[0]
    if nt == 1 or t <= sim.tau_t[0]:
        for j in range(L.N_JOINTS):
            tau[j] = sim.tau_v[0, j]
        return
    if t >= sim.tau_t[nt - 1]:
        for j in range(L.N_JOINTS):
            tau[j] = sim.tau_v[nt - 1, j]
        return
    lo = 0
    hi = nt - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if sim.tau_t[mid] <= t:
            lo = mid
        else:
            hi = mid
    f = (t - sim.tau_t[lo]) / (sim.tau_t[hi] - sim.tau_t[lo])
    for j in range(L.N_JOINTS):
        tau[j] = (1.0 - f) * sim.tau_v[lo, j] + f * sim.tau_v[hi, j]


@njit(cache=True, inline="always")
def set_state(kd, sim, w, t, y):
    """Full q, u from the state vector and the drivers; trunk functions evaluated."""
    nf = sim.free.shape[0]
    for a in range(nf):
        c = sim.free[a]
        w.q[c] = y[a]
        w.u[c] = y[nf + a]
    trunk_functions(kd, w.q[TRUNK], w.fv, w.fd, w.fdd)
    fill_driven(kd, t, sim.driven, sim.driven.shape[0], w)


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def muscle_torques(sim, w, t, y, hg):
    """Torque generators and passive torques (fastbowl.muscles) added to w.tau[0:9]; their
    d(theta_CC)/dt into w.dcc.

    One kernel for every case: joint_torques_stage with hg = 0 is joint_torques (CC-velocity
    differential activation) or joint_torques_joint_a (joint velocity), so only it is compiled.
    """
    c0 = 2 * sim.free.shape[0] + N_IMPULSE
    anatomical_angles(w)
    joint_torques_stage(t, w.ang, w.angvel, y[c0:c0 + L.N_SEC], sim.gen, sim.act, sim.pas,
                        w.tau9, w.dcc, hg, not sim.cc_activation)
    for j in range(L.N_TORQUE_JOINTS):
        w.tau[j] += w.tau9[j]


def muscles_arg(sim: SimConfig):
    """The ``muscles`` argument of rhs, _step and integrate for this configuration: None without
    torque generators, else True.

    It selects code at compile time: numba prunes ``if muscles is not None`` before typing when
    the argument is None, so an angle-mode run never compiles the muscle code (~5 s of JIT, and
    a smaller rhs, _step and integrate). Each value gets its own compiled integrate. (A compiled
    function passed as the argument would select as well, but numba's cache never matches such
    a signature in a new process: it recompiled every run.)
    """
    return True if sim.muscles_on else None


@njit(cache=True, no_cfunc_wrapper=True, _nrt=False)
def rhs(kd, sim, w, t, y, x0, ball_on, dydt, hg, muscles):
    """dy/dt; returns False if the mass matrix could not be factorised.

    ``muscles``: muscles_arg(sim). hg > 0 (IMEX stages, see _step): y's CC angles hold the
    stage's explicit part r and are replaced by the implicit stage values r - hg omega_CC
    (muscles.model.joint_torques_stage); hg = 0.0 elsewhere. hg has no default on purpose: an
    omitted argument is a different type, and rhs would be compiled twice.
    """
    nf = sim.free.shape[0]
    set_state(kd, sim, w, t, y)
    _torques(sim, t, w.tau)
    if muscles is not None:  # pruned before typing when None
        if sim.muscles_on:
            call(muscle_torques, (sim, w, t, y, hg))
    call(free_system, (kd, w, x0, ball_on, sim.contact_on))
    wobble = hg > 0.0 and sim.wobble_implicit
    if wobble:
        wobble_stage_system(kd, w, hg, y, w.gz[4])
    ok = envelope_cholesky_solve(w.Mr, w.Fr, kd.env, nf, w.x, w.G)
    cs = kd.col_of_state
    for a in range(nf):
        dydt[a] = y[nf + a]
        dydt[nf + a] = w.x[cs[a]]
    fx = 0.0
    fy = 0.0
    bx = 0.0
    by = 0.0
    for i in range(3):
        fx += w.grf[i, 0]
        fy += w.grf[i, 1]
        bx += w.grf[3 + i, 0]
        by += w.grf[3 + i, 1]
    dydt[2 * nf] = fx
    dydt[2 * nf + 1] = fy
    dydt[2 * nf + 2] = bx
    dydt[2 * nf + 3] = by
    for i in range(2 * nf + N_IMPULSE, y.shape[0]):
        dydt[i] = 0.0
    if sim.muscles_on:
        c0 = 2 * nf + N_IMPULSE
        for i in range(12):
            dydt[c0 + i] = w.dcc[i]
    if hg > 0.0 and sim.grip_implicit and ok:
        call(grip_stage, (kd, w, ball_on, hg, y, dydt))
    if wobble:
        wobble_stage_rates(kd, hg, w.gz[4], dydt)
    return ok


#: the drag-free landing distance (simulate/ballistics.py)
landing_distance = ballistics.landing_distance


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def release_g(kd, sim, w, t, y, x0, ball_on):
    """The release event function of the configured rule (its sign change from - to + is the
    release instant); leaves w at the state.

    RELEASE_SHOULDER_ANGLE: the anatomical bowling-shoulder angle (AHSE = pi + ASE + q29) minus
    par[0]. RELEASE_LANDING_DISTANCE: -1 until the bowling upper arm has passed the vertical
    (its absolute angle theta_h below pi/2, measured in (-pi/2, 3pi/2]), then par[0] minus the
    ball's predicted landing distance: the ball flies lower as the arm comes over, so the
    predicted distance falls through the target.
    """
    set_state(kd, sim, w, t, y)
    if sim.release_rule == RELEASE_LANDING_DISTANCE:
        call(free_system, (kd, w, x0, ball_on, sim.contact_on))
        th = w.th[A_UPPER_ARM]
        past = (th - 0.5 * math.pi + math.pi) % (2.0 * math.pi) - math.pi < 0.0
        if not past:
            return -1.0
        b = kd.sc_i[2]
        d = landing_distance(w.pos[b, 0], w.pos[b, 1], w.vel[b, 0], w.vel[b, 1],
                             sim.release_par[1], sim.release_par[2])
        return sim.release_par[0] - d
    return math.pi + w.fv[F_ASE] + w.q[Q_BOWLING_SHOULDER] - sim.release_par[0]


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _hermite(t0, y0, f0, t1, y1, f1, t, out):
    h = t1 - t0
    s = (t - t0) / h
    h00 = (1.0 + 2.0 * s) * (1.0 - s) ** 2
    h10 = s * (1.0 - s) ** 2
    h01 = s * s * (3.0 - 2.0 * s)
    h11 = s * s * (s - 1.0)
    for i in range(y0.shape[0]):
        out[i] = h00 * y0[i] + h10 * h * f0[i] + h01 * y1[i] + h11 * h * f1[i]


@njit(cache=True, inline="always")
def _contact_update(kd, sim, w, x0, inside, pen_prev, xprev, bounces):
    """fastbowl.forces.contact.contact_update (the touchdown/take-off bookkeeping)."""
    return call(contact_update, (kd, w, x0, inside, pen_prev, xprev, bounces))


@njit(cache=True, inline="always")
def _put_x0(out_x0, i, x0):
    # element-wise: a row assignment would compile numba's shape-mismatch error path (seconds)
    for j in range(L.N_CONTACT):
        out_x0[i, j] = x0[j]


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _err_norm(y, ynew, err, rtol, atol):
    s = 0.0
    n = y.shape[0]
    for i in range(n):
        sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
        r = err[i] / sc
        s += r * r
    return math.sqrt(s / n)


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _step(kd, sim, w, tab, t, y, h, k, x0, ball_on, ytmp, ynew, err, muscles):
    """One Runge-Kutta step from (t, y) with stage 0 already in k[0]. Returns False on a failed
    solve.

    Explicit tableau: every component explicit. IMEX pair (tab.imex): the 12 CC angles (muscles
    on) and the ball's two speeds (sim.grip_implicit) use the ESDIRK coefficients tab.ai, each
    stage implicit in them (the stage's CC balance is solved with theta_CC = r + h a_ii
    dtheta_CC/dt, and the grip stage in closed form, free.grip_stage, inside rhs), everything
    else the explicit tab.a; the stages' slopes k are shared and so are b and e (Kennedy & Carpenter
    2003 additive Runge-Kutta). The implicit part makes the stiff CC states (eigenvalues to
    ~5e6 /s, docs/simulator.md) cost nothing in step size. With sim.wobble_implicit the wobbling
    dampers are the implicit part of an additive split (free.wobble_stage_system): the wobbling
    speeds stay at their explicit-table value in ytmp (where the rest of F_r is evaluated) and
    their ESDIRK combination r_w goes to w.gz[4] (where the dampers are evaluated, at r_w + hg a_w).
    """
    s = tab.b.shape[0]
    n = y.shape[0]
    c0 = n
    c1 = n
    if tab.imex and sim.muscles_on:
        c0 = 2 * sim.free.shape[0] + N_IMPULSE
        c1 = c0 + 12
    grip = tab.imex and sim.grip_implicit
    wobble = tab.imex and sim.wobble_implicit
    su = kd.spring_u
    rw = w.gz[4]
    nf = sim.free.shape[0]
    ia = nf + kd.sc_i[6]
    ip = nf + kd.sc_i[7]
    ok = True
    for st in range(1, s):
        for i in range(n):
            acc = 0.0
            for j in range(st):
                acc += tab.a[st, j] * k[j, i]
            ytmp[i] = y[i] + h * acc
        hg = 0.0
        if c1 > c0:
            for i in range(c0, c1):
                acc = 0.0
                for j in range(st):
                    acc += tab.ai[st, j] * k[j, i]
                ytmp[i] = y[i] + h * acc
            hg = h * tab.ai[st, st]
        if grip:
            acc = 0.0
            acp = 0.0
            for j in range(st):
                acc += tab.ai[st, j] * k[j, ia]
                acp += tab.ai[st, j] * k[j, ip]
            ytmp[ia] = y[ia] + h * acc
            ytmp[ip] = y[ip] + h * acp
            hg = h * tab.ai[st, st]
        if wobble:
            # the wobbling speeds' ESDIRK explicit part; ytmp keeps their explicit-table value
            # (the point F_E is evaluated at; free.wobble_stage_system)
            for s_ in range(su.shape[0]):
                for jj in range(3):
                    a = su[s_, jj]
                    if a >= 0:
                        acc = 0.0
                        for j in range(st):
                            acc += tab.ai[st, j] * k[j, nf + a]
                        rw[a] = y[nf + a] + h * acc
            hg = h * tab.ai[st, st]
        ok = call(rhs, (kd, sim, w, t + tab.c[st] * h, ytmp, x0, ball_on, k[st], hg,
                        muscles)) and ok
    for i in range(n):
        acc = 0.0
        ea = 0.0
        for j in range(s):
            acc += tab.b[j] * k[j, i]
            ea += tab.e[j] * k[j, i]
        ynew[i] = y[i] + h * acc
        err[i] = h * ea
    return ok


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _imex_first_stage(sim, tab, k):
    """IMEX pair, after k[0] was evaluated at the new state: its CC-angle slopes become the last
    implicit stage's (stiffly accurate ESDIRK: that stage IS the new CC state), not the fresh
    explicit CC solve at the new state. The explicit solve would multiply the O(h^p) difference
    between the ERK's new joint angles and the last stage's by the CC stiffness (to ~5e7 /s),
    or, with T_theta = 0, switch between the bracket ends: garbage in k[0] and an O(h) error
    estimate (measured: 5 us steps instead of 50 us around 7 ms of the reference run, 3x the
    evaluations over 0.3 s)."""
    if tab.imex and sim.muscles_on:
        c0 = 2 * sim.free.shape[0] + N_IMPULSE
        s = tab.b.shape[0]
        for i in range(c0, c0 + L.N_SEC):
            k[0, i] = k[s - 1, i]


def integrate_scratch(tab: Tableau, n: int) -> Scratch:
    """The scratch arrays integrate() works in, for a state of n components (see Scratch)."""
    nc = L.N_CONTACT
    return Scratch(np.zeros((tab.b.shape[0], n)), np.zeros((8, n)), np.zeros((3, nc)),
                   np.zeros(nc, np.bool_), np.zeros(nc, np.int64))


@njit(cache=True, no_cfunc_wrapper=True, _nrt=False)
def integrate(kd, sim, w, tab, y0, st, out, scr, muscles):
    """Integrate from t = 0 until release (+ ``st.after_release`` s of free ball flight) or
    st.t_max (st: Settings).

    Outputs are sampled at the times in out.t (cubic Hermite between steps; out: Outputs).
    scr: integrate_scratch(tab, y0.shape[0]). Returns (status, t_end, n_out, n_rhs, n_steps,
    n_rejected, t_release); the state at release is left in scr.v[7] (NaN if none), the number
    of take-offs of each contact point in scr.bounces.
    """
    t_max = st.t_max
    rtol = st.rtol
    atol = st.atol
    hmax = st.hmax
    max_steps = st.max_steps
    after_release = st.after_release
    out_t = out.t
    out_y = out.y
    out_x0 = out.x0
    out_ball = out.ball
    k = scr.k
    v = scr.v
    c = scr.c
    inside = scr.inside
    bounces = scr.bounces
    n = y0.shape[0]
    s = tab.b.shape[0]
    y = v[0]
    ynew = v[1]
    ytmp = v[2]
    err = v[3]
    yint = v[4]
    fprev = v[5]
    yprev = v[6]
    y_rel = v[7]
    for i in range(n):
        y[i] = y0[i]
        y_rel[i] = np.nan
    x0 = c[0]
    pen_prev = c[1]
    xprev = c[2]
    for i in range(6):
        x0[i] = np.nan
        inside[i] = False
        bounces[i] = 0
    # a plain (non-literal) boolean: numba would otherwise compile rhs, _step and assemble twice,
    # once for Literal[bool](True) and once for bool
    ball_on = n > 0
    t = 0.0
    t_stop = t_max
    t_rel = np.nan
    status = NO_RELEASE
    n_rhs = 0
    n_steps = 0
    n_rej = 0
    n_out = 0
    n_out_max = out_t.shape[0]

    # initial contact state and first stage
    ok = call(rhs, (kd, sim, w, t, y, x0, ball_on, k[0], 0.0, muscles))
    n_rhs += 1
    call(initial_contact, (kd, w, x0, inside, pen_prev, xprev))
    ok = call(rhs, (kd, sim, w, t, y, x0, ball_on, k[0], 0.0, muscles)) and ok
    n_rhs += 1
    if not ok:
        return DIVERGED_SOLVE, t, n_out, n_rhs, n_steps, n_rej, t_rel
    while n_out < n_out_max and out_t[n_out] <= t + 1e-15:
        for i in range(n):
            out_y[n_out, i] = y[i]
        _put_x0(out_x0, n_out, x0)
        out_ball[n_out] = ball_on
        n_out += 1
    g_prev = call(release_g, (kd, sim, w, t, y, x0, ball_on)) if sim.release_on else -1.0
    h = min(st.h0, hmax)
    beta = st.beta
    expo1 = 1.0 / (tab.order + 1) - 0.75 * beta
    en_old = 1e-4
    rejected = False
    while True:
        if t >= t_stop - 1e-14:
            break
        if n_steps >= max_steps:
            status = DIVERGED_STEPS
            break
        if h < 1e-12:
            status = DIVERGED_STEP
            break
        last = False
        if t + h >= t_stop:
            h = t_stop - t
            last = True
        ok = call(_step, (kd, sim, w, tab, t, y, h, k, x0, ball_on, ytmp, ynew, err, muscles))
        n_rhs += s - 1
        finite = True
        for i in range(n):
            if not math.isfinite(ynew[i]):
                finite = False
                break
        if tab.adaptive:
            en = _err_norm(y, ynew, err, rtol, atol) if finite else 1e10
            if not ok:
                en = 1e10
            if en > 1.0:
                n_rej += 1
                h = h * max(0.2, 0.9 * en ** (-1.0 / (tab.order + 1)))
                rejected = True
                continue
            if beta > 0.0:
                # PI control: damp the growth by the previous accepted error; no growth right
                # after a rejection (Hairer, Norsett & Wanner I, II.4 / Hairer & Wanner IV.2)
                fac = min(5.0, max(0.2, 0.9 * max(en, 1e-10) ** (-expo1) * en_old ** beta))
                if rejected:
                    fac = min(fac, 1.0)
                en_old = max(en, 1e-4)
                rejected = False
            else:
                fac = 5.0 if en == 0.0 else min(5.0, max(0.2, 0.9 * en ** (-1.0 / (tab.order + 1))))
        else:
            if not finite or not ok:
                status = DIVERGED_NONFINITE if not finite else DIVERGED_SOLVE
                break
            fac = 1.0
        # accepted: keep the interval for output interpolation and event location
        t_old = t
        for i in range(n):
            yprev[i] = y[i]
            fprev[i] = k[0, i]
        t = t + h
        for i in range(n):
            y[i] = ynew[i]
        n_steps += 1
        if tab.fsal:
            for i in range(n):
                k[0, i] = k[s - 1, i]
        else:
            ok = call(rhs, (kd, sim, w, t, y, x0, ball_on, k[0], 0.0, muscles))
            n_rhs += 1
            _imex_first_stage(sim, tab, k)
        released_now = False
        if sim.release_on and ball_on:
            g = call(release_g, (kd, sim, w, t, y, x0, ball_on))
            if g_prev < 0.0 and g >= 0.0:
                # locate the crossing on the Hermite interpolant, then step there exactly
                lo = t_old
                hi = t
                for _ in range(60):
                    mid = 0.5 * (lo + hi)
                    call(_hermite, (t_old, yprev, fprev, t, y, k[0], mid, yint))
                    if call(release_g, (kd, sim, w, mid, yint, x0, ball_on)) >= 0.0:
                        hi = mid
                    else:
                        lo = mid
                    if hi - lo < 1e-13:
                        break
                t_ev = hi
                for i in range(n):
                    y[i] = yprev[i]
                    k[0, i] = fprev[i]
                ok = call(_step, (kd, sim, w, tab, t_old, y, t_ev - t_old, k, x0, ball_on, ytmp,
                                  ynew, err, muscles))
                n_rhs += s - 1
                t = t_ev
                for i in range(n):
                    y[i] = ynew[i]
                released_now = True
            g_prev = g
        # outputs inside (t_old, t]
        if not released_now:
            while n_out < n_out_max and out_t[n_out] <= t + 1e-15:
                call(_hermite, (t_old, yprev, fprev, t, y, k[0], out_t[n_out], out_y[n_out]))
                _put_x0(out_x0, n_out, x0)
                out_ball[n_out] = ball_on
                n_out += 1
        # the discrete state changes only between steps. w already holds the kinematics at (t, y):
        # from the FSAL last stage or the new first stage (release_g re-sets the same state);
        # only a located release moved the state since (k[0] is re-evaluated below then)
        if released_now:
            call(rhs, (kd, sim, w, t, y, x0, ball_on, k[0], 0.0, muscles))
            n_rhs += 1
        changed = _contact_update(kd, sim, w, x0, inside, pen_prev, xprev, bounces)
        if released_now:
            # outputs before the release instant use the pre-release interval: linear is enough
            while n_out < n_out_max and out_t[n_out] < t - 1e-15:
                f = (out_t[n_out] - t_old) / (t - t_old)
                for i in range(n):
                    out_y[n_out, i] = (1.0 - f) * yprev[i] + f * y[i]
                _put_x0(out_x0, n_out, x0)
                out_ball[n_out] = ball_on
                n_out += 1
            ball_on = False
            t_rel = t
            for i in range(n):
                y_rel[i] = y[i]
            status = RELEASED
            t_stop = min(t_max, t + after_release)
            changed = True
        if changed or released_now:
            ok = call(rhs, (kd, sim, w, t, y, x0, ball_on, k[0], 0.0, muscles))
            n_rhs += 1
            _imex_first_stage(sim, tab, k)
        if not ok:
            status = DIVERGED_SOLVE
            break
        finite = True
        for i in range(n):
            if not math.isfinite(y[i]):
                finite = False
        if not finite:
            status = DIVERGED_NONFINITE
            break
        if tab.adaptive and not last:
            h = min(h * fac, hmax)
        if released_now and after_release <= 0.0:
            break
    return status, t, n_out, n_rhs, n_steps, n_rej, t_rel


def kernel_types(ft, sim: SimConfig, w, tab: Tableau, st: Settings, out: Outputs, scr: Scratch,
                 muscles) -> dict:
    """The argument types each compiled kernel of an integration is called with (integrate's
    arguments; the others as integrate and the Python callers call them): {dispatcher:
    argtypes}, for compiling them ahead (fastbowl.simulate.precompile)."""
    T = typeof
    f8 = types.float64
    b1 = types.boolean
    kd, sc, ww, tb, mus = T(ft), T(sim), T(w), T(tab), T(muscles)
    y = T(np.zeros(1))
    ks = {
        integrate: (kd, sc, ww, tb, y, T(st), T(out), T(scr), mus),
        rhs: (kd, sc, ww, f8, y, y, b1, y, f8, mus),
        _step: (kd, sc, ww, tb, f8, y, f8, T(scr.k), y, b1, y, y, y, mus),
        release_g: (kd, sc, ww, f8, y, y, b1),
        free_system: (kd, ww, y, b1, b1),
        grip_stage: (kd, ww, b1, f8, y, y),
        contact_update: (kd, ww, y, T(scr.inside), y, y, T(scr.bounces)),
        initial_contact: (kd, ww, y, T(scr.inside), y, y),
        _hermite: (f8, y, y, f8, y, y, f8, y),
    }
    if sim.muscles_on:
        ks[muscle_torques] = (sc, ww, f8, y, f8)
    return ks
