"""The IMEX additive Runge-Kutta pairs used for the torque-driven bowler (CC angles implicit,
everything else explicit): their order and coupling conditions, their convergence order on a
split problem with an exact solution, the implicit CC stage solve, the implicit wobbling-damper
stage (its split's convergence order, and its stage equation against finite differences of the
model's damper forces), and the production torque run against a tight reference."""

import itertools
import math

import numpy as np
import pytest

from fastbowl.simulate import simulate
from fastbowl.simulate.tableaus import ORDERS, ark324, ark436, ark548

ARKS = {"ark324": ark324, "ark436": ark436, "ark548": ark548}


# ---- order conditions on bi-coloured rooted trees ---------------------------------------------

def _trees(n):
    """Rooted trees with n nodes, each a sorted tuple of its subtrees."""
    if n == 1:
        return [()]

    def parts(m, cap):
        if m == 0:
            yield []
            return
        for k in range(min(m, cap), 0, -1):
            for rest in parts(m - k, k):
                yield [k] + rest

    out = set()
    for p in parts(n - 1, n - 1):
        for combo in itertools.product(*[_trees(k) for k in p]):
            out.add(tuple(sorted(combo)))
    return sorted(out)


def _size(t):
    return 1 + sum(_size(c) for c in t)


def _density(t):
    return _size(t) * math.prod(_density(c) for c in t)


def _colourings(t):
    """Every way to give each non-root node the explicit (0) or implicit (1) matrix."""
    opts = [[(col, sub) for col in (0, 1) for sub in _colourings(c)] for c in t]
    yield from itertools.product(*opts)


def _weights(coloured, mats):
    v = np.ones(mats[0].shape[0])
    for col, sub in coloured:
        v = v * (mats[col] @ _weights(sub, mats))
    return v


def _worst_residual(b, mats, p):
    worst = 0.0
    for n in range(1, p + 1):
        for t in _trees(n):
            for col in _colourings(t):
                worst = max(worst, abs(b @ _weights(col, mats) - 1.0 / _density(t)))
    return worst


@pytest.mark.parametrize("name", sorted(ARKS))
def test_additive_pair_satisfies_order_and_coupling_conditions(name):
    """Every bi-coloured tree up to the order (the classical conditions of each table and the
    coupling conditions between them) for b, and up to order - 1 for the embedded b_hat; and not
    one order more (the residual at p + 1 is O(1e-3..1e-1))."""
    tab = ARKS[name]()
    p = ORDERS[name]
    mats = (tab.a, tab.ai)
    assert _worst_residual(tab.b, mats, p) < 1e-14
    assert _worst_residual(tab.b - tab.e, mats, p - 1) < 1e-14
    assert _worst_residual(tab.b, mats, p + 1) > 1e-4
    # ESDIRK: explicit first stage, constant diagonal, stiffly accurate (last row = b)
    g = np.diag(tab.ai)
    assert g[0] == 0.0 and np.allclose(g[1:], g[1])
    assert np.allclose(tab.ai[-1], tab.b, atol=1e-15)
    assert np.allclose(tab.a.sum(1), tab.c) and np.allclose(tab.ai.sum(1), tab.c)


# ---- convergence on a split problem with an exact solution ---------------------------------

def _ark_solve(tab, lam, t_end, n):
    """The production step formula (integrator._step) on x' = v, v' = -x + cos 2t + (z - sin x)
    (explicit) and z' = -lam (z - sin x) + v cos x (implicit in z, as the CC angles are).
    Exact: x = 4/3 cos t - 1/3 cos 2t, z = sin x for x(0) = 1, v(0) = 0, z(0) = sin 1."""
    h = t_end / n
    s = tab.b.size
    y = np.array([1.0, 0.0, math.sin(1.0)])

    def f(t, y):
        x, v, z = y
        return np.array([v, -x + math.cos(2 * t) + (z - math.sin(x)),
                         -lam * (z - math.sin(x)) + v * math.cos(x)])

    t = 0.0
    for _ in range(n):
        k = np.zeros((s, 3))
        k[0] = f(t, y)
        for i in range(1, s):
            ys = y + h * (tab.a[i, :i] @ k[:i])
            r = y[2] + h * (tab.ai[i, :i] @ k[:i, 2])
            hg = h * tab.ai[i, i]
            x, v = ys[0], ys[1]
            # the stage's z solves z = r + hg (-lam (z - sin x) + v cos x): linear here
            ys[2] = (r + hg * (lam * math.sin(x) + v * math.cos(x))) / (1.0 + hg * lam)
            k[i] = f(t + tab.c[i] * h, ys)
        y = y + h * (tab.b @ k)
        t += h
    return y


@pytest.mark.parametrize("name", sorted(ARKS))
def test_additive_pair_converges_at_its_order(name):
    tab = ARKS[name]()
    x = 4 / 3 * math.cos(2.0) - 1 / 3 * math.cos(4.0)
    v = -4 / 3 * math.sin(2.0) + 2 / 3 * math.sin(4.0)
    exact = np.array([x, v, math.sin(x)])
    errs = [np.abs(_ark_solve(tab, 5.0, 2.0, n) - exact).max() for n in (20, 40, 80)]
    for e1, e2 in zip(errs, errs[1:]):
        assert math.log2(e1 / e2) == pytest.approx(ORDERS[name], abs=0.4), errs
    # stiff: lam h = 2.5e5..1e6, where an explicit method diverges at once: stable, accurate
    # (the stiff component tracks its manifold z = sin x) and converging, at the reduced
    # (stage) order expected of stiff problems (measured 1.5-3)
    stiff = [np.abs(_ark_solve(tab, 1e7, 2.0, n) - exact).max() for n in (20, 80)]
    assert stiff[1] < 1e-4 and stiff[0] / stiff[1] > 8.0, stiff


# ---- the wobbling-damper split (free.wobble_stage_system): a generalised additive step --------

def _wobble_split_solve(tab, lam, mu, t_end, n, at_r=False):
    """The wobbling stage's step formula (integrator._step + free.wobble_stage_system) on
    x' = u, u' = -lam u + [lam cos t - sin t + mu (u^2 - cos^2 t) + (x - sin x_exact)]: the
    bracket (F_E, nonlinear in u like the Coriolis terms) at the explicit-table stage point,
    -lam u (F_I, the damper) and x' = u at the implicit point u^I = r + hg u', r the ESDIRK
    combination of the earlier stages. Exact: x = sin t, u = cos t. ``at_r``: F_E at r instead
    (the grip stage's form, exact there only because the grip's force is affine in its speeds)."""
    h = t_end / n
    s = tab.b.size
    y = np.array([0.0, 1.0])

    def f_e(t, x, u):
        return lam * math.cos(t) - math.sin(t) + mu * (u * u - math.cos(t) ** 2) + (x - math.sin(t))

    t = 0.0
    for _ in range(n):
        k = np.zeros((s, 2))
        k[0] = [y[1], f_e(t, y[0], y[1]) - lam * y[1]]
        for i in range(1, s):
            ys = y + h * (tab.a[i, :i] @ k[:i])
            r = y[1] + h * (tab.ai[i, :i] @ k[:i, 1])
            hg = h * tab.ai[i, i]
            a = (f_e(t + tab.c[i] * h, ys[0], r if at_r else ys[1]) - lam * r) / (1.0 + hg * lam)
            k[i] = [r + hg * a, a]
        y = y + h * (tab.b @ k)
        t += h
    return y


@pytest.mark.parametrize("name", sorted(ARKS))
def test_wobble_split_converges_at_its_order(name):
    """F_E at the explicit-table point and F_I at the implicit point (each with row sums c, the
    slopes shared) is a generalised additive RK whose order conditions are among the pair's
    coupling conditions: it converges at the pair's order, and stays stable and accurate with
    lam h = 2.5e5..1e6. F_E at r (row sums c - gamma) is first order (measured 1.00-1.02)."""
    tab = ARKS[name]()
    exact = np.array([math.sin(2.0), math.cos(2.0)])
    errs = [np.abs(_wobble_split_solve(tab, 5.0, 0.5, 2.0, n) - exact).max() for n in (20, 40, 80)]
    for e1, e2 in zip(errs, errs[1:]):
        assert math.log2(e1 / e2) == pytest.approx(ORDERS[name], abs=0.4), errs
    stiff = [np.abs(_wobble_split_solve(tab, 1e7, 0.5, 2.0, n) - exact).max() for n in (20, 80)]
    assert stiff[1] < 1e-8 and stiff[0] / stiff[1] > 8.0, stiff
    at_r = [np.abs(_wobble_split_solve(tab, 5.0, 0.5, 2.0, n, True) - exact).max() for n in (40, 80)]
    assert math.log2(at_r[0] / at_r[1]) == pytest.approx(1.0, abs=0.2), at_r


def test_wobble_stage_solves_the_split_stage_equation(felton):
    """At seeded random states (angle mode: no CC stage), rhs at an implicit stage with the
    wobbling dampers implicit returns the accelerations of (M_r + hg C) a = F_r + C (u_w - r_w)
    and the wobbling position rates r_w + hg a_w, with M_r, F_r from free_system at the state and
    C = -dF_r/du_w over the wobbling speeds by differences of the model's own forces with and
    without the wobbling dampers (exact: the damper force is linear in the speeds). C's rows
    outside the wobbling coordinates (the trunk's top spring through its q3-dependent lengths,
    left in F_E) are below 1e-2 of its largest entry."""
    from fastbowl.model import build_model
    from fastbowl.simulate import api
    from fastbowl.simulate import integrator as I
    from fastbowl.simulate.kernel import free_system, free_tables, new_work

    model = build_model(felton, "angle")
    sim = api.make_config(model, "angle", None, True)._replace(grip_implicit=False,
                                                                 wobble_implicit=True)
    w = new_work()
    y0 = api.initial_state(model, sim, w)
    ft = free_tables(model.kd, sim.free, sim.driven)
    nf = sim.free.shape[0]
    cs = ft.col_of_state
    wob = sorted({int(a) for a in ft.spring_u.ravel() if a >= 0})
    assert len(wob) == 15
    rows = np.arange(nf)[:, None] >= np.arange(nf)[None, :]
    inside = np.arange(nf)[None, :] >= ft.env[:, None]
    rng = np.random.default_rng(11)
    x0 = np.full(6, np.nan)

    def m_f(y):
        out = np.zeros_like(y)
        assert I.rhs(ft, sim, w, 0.05, y, x0, True, out, 0.0, None)   # sets w.tau
        free_system(ft, w, x0, True, sim.contact_on)
        low = np.where(rows & inside, w.Mr[:nf, :nf], 0.0)
        return low + low.T - np.diag(np.diag(low)), w.Fr[:nf].copy()

    damping = ft.spring_f[:, 1].copy()
    worst, worst_q, outside = 0.0, 0.0, 0.0
    try:
        for _ in range(6):
            y = y0.copy()
            y[wob] += rng.uniform(-0.02, 0.02, len(wob))
            y[nf:2 * nf] += rng.normal(0.0, 1.0, nf)
            hg = rng.uniform(2e-5, 2e-4)
            rw = y[nf:2 * nf] + rng.normal(0.0, 0.05, nf)
            M, F = m_f(y)
            C = np.zeros((nf, nf))            # reduced rows and columns
            ft.spring_f[:, 1] = 0.0
            F0 = m_f(y)[1]
            for a in wob:
                yp = y.copy()
                yp[nf + a] += 1.0
                Fp0 = m_f(yp)[1]
                ft.spring_f[:, 1] = damping
                Fp = m_f(yp)[1]
                ft.spring_f[:, 1] = 0.0
                C[:, cs[a]] = -((Fp - Fp0) - (F - F0))
            ft.spring_f[:, 1] = damping
            cw = [cs[a] for a in wob]
            other = np.setdiff1d(np.arange(nf), cw)
            outside = max(outside, np.abs(C[other]).max() / np.abs(C).max())
            Cw = np.zeros_like(C)
            Cw[np.ix_(cw, cw)] = C[np.ix_(cw, cw)]
            du = np.zeros(nf)
            du[cw] = y[nf + np.array(wob)] - rw[wob]
            a_ref = np.linalg.solve(M + hg * Cw, F + Cw @ du)
            w.gz[4, :nf] = rw
            out = np.zeros_like(y)
            assert I.rhs(ft, sim, w, 0.05, y, x0, True, out, hg, None)
            a = out[nf:2 * nf]
            worst = max(worst, np.abs(a - a_ref[cs]).max() / np.abs(a_ref).max())
            q_ref = rw[wob] + hg * a[wob]
            worst_q = max(worst_q, np.abs(out[wob] - q_ref).max() / np.abs(q_ref).max())
            assert np.array_equal(np.delete(out[:nf], wob), np.delete(y[nf:2 * nf], wob))
    finally:
        ft.spring_f[:, 1] = damping
    print(f"\nwobble stage: accelerations {worst:.1e}, position rates {worst_q:.1e}, "
          f"C outside the wobbling rows {outside:.1e}")
    assert worst < 1e-9 and worst_q < 1e-14
    assert outside < 1e-2


# ---- the implicit CC stage solve ------------------------------------------------------------

def _generators():
    from fastbowl.bowler import load_bowler
    from fastbowl.simulate.api import muscle_arrays

    gen, _, _ = muscle_arrays(load_bowler("felton2014"))
    return gen


@pytest.mark.parametrize("joint_a", [False, True])
def test_cc_stage_solve_satisfies_the_balance_at_the_stage_value(joint_a):
    """omega from solve_omega_cc_stage: A T_MVC(theta, omega) = k_SEC (theta - theta_CC) at
    theta_CC = r - hg omega (or the clamp), over random states of every generator, including
    T_theta = 0 (far from the optimum angle)."""
    from fastbowl.muscles.sec import solve_omega_cc_stage
    from fastbowl.muscles.torque_surface import (KSEC, THOPT, WHI, WLO, diff_activation,
                                                 t_omega, t_theta)

    gen = _generators()
    rng = np.random.default_rng(3)
    n_clamped = n_zero_g = 0
    for _ in range(4000):
        i = rng.integers(12)
        p = gen[i]
        act = rng.uniform(0.0, 1.0)
        theta = p[THOPT] + rng.uniform(-2.0, 2.0)
        r = theta - rng.normal(0.0, 3.0) * p[0] / p[KSEC]
        hg = 10.0 ** rng.uniform(-7, -3)
        a_diff = diff_activation(rng.uniform(-5, 5), p) if joint_a else -1.0
        w = solve_omega_cc_stage(act, a_diff, theta, r, hg, p)
        assert p[WLO] <= w <= p[WHI]
        cc = r - hg * w
        a = a_diff if joint_a else diff_activation(w, p)
        g = act * t_theta(theta, p)
        n_zero_g += g == 0.0
        lhs = g * t_omega(w, p) * a
        rhs = p[KSEC] * (theta - cc)
        if w in (p[WLO], p[WHI]):
            n_clamped += 1
            # clamped: the CC cannot hold (lengthens at WLO) or take up (WHI) the SEC torque
            assert (rhs >= lhs - 1e-9) if w == p[WLO] else (rhs <= lhs + 1e-9)
        else:
            assert lhs == pytest.approx(rhs, abs=1e-9 * (abs(rhs) + p[0]))
    assert n_clamped > 50 and n_zero_g > 50


def test_cc_stage_solve_is_continuous_where_the_explicit_solve_jumps():
    """With T_theta = 0 (plantarflexion far from its optimum, as for the first 15 ms of the
    reference run) the explicit solve returns WLO or WHI by the sign of theta_SEC (the CC
    chatters about theta_CC = theta); the stage solve's omega is continuous in r and gives
    theta_CC = theta exactly while |theta - r| <= hg omega_max (the sliding-mode limit)."""
    from fastbowl.muscles.sec import solve_omega_cc, solve_omega_cc_stage
    from fastbowl.muscles.torque_surface import K2, THOPT, WHI, WLO, t_theta

    p = _generators()[1]
    theta = p[THOPT] + 1.2 / math.sqrt(p[K2])
    assert t_theta(theta, p) == 0.0
    hg = 1e-4
    assert solve_omega_cc(0.5, theta, theta - 1e-9, p) == p[WLO]
    assert solve_omega_cc(0.5, theta, theta + 1e-9, p) == p[WHI]
    rs = theta + np.linspace(-0.5, 0.5, 201) * hg * p[WHI]
    ws = np.array([solve_omega_cc_stage(0.5, -1.0, theta, r, hg, p) for r in rs])
    assert np.abs(np.diff(ws)).max() < 2 * p[WHI] / 100
    np.testing.assert_allclose(rs - hg * ws, theta, atol=1e-12)


def test_cc_stage_solve_tends_to_the_explicit_solve():
    """hg -> 0: the stage solve returns the explicit root (where that is unique)."""
    from fastbowl.muscles.sec import solve_omega_cc, solve_omega_cc_stage
    from fastbowl.muscles.torque_surface import KSEC, THOPT

    p = _generators()[5]  # front hip extension: strictly monotone P(omega)
    theta = p[THOPT] + 0.1
    for frac in (0.2, 0.5, 0.9):
        r = theta - frac * p[0] / p[KSEC]
        w0 = solve_omega_cc(0.7, theta, r, p)
        w1 = solve_omega_cc_stage(0.7, -1.0, theta, r, 1e-9, p)
        assert w1 == pytest.approx(w0, abs=1e-4 * (1 + abs(w0)))


# ---- the production integrator on the torque-driven bowler ----------------------------------

def _final(r):
    from fastbowl.bowler import JOINTS

    s = r.summary
    return (np.degrees([r.joint_angles[j][-1] for j in JOINTS]), np.array(s["com_velocity_end_mps"]),
            r.velocities["ball"][-1], np.array(s["net_impulse_Ns"]))


def test_torque_run_matches_a_tight_reference(felton):
    """method="auto" (ark436 with the generators on) at the thesis's tolerances (rtol 1e-7,
    atol 1e-8; the defaults are looser, docs/simulator.md "Tolerance") over the first
    0.03 s of the matched trial (FFC impact, the T_theta = 0 sliding phase of plantarflexion and
    the stiffest CC stretch) against ark436 at rtol 1e-11: joint angles within 2e-4 deg, COM
    velocity within 1e-5 m/s, ball velocity within 2e-5 m/s, net impulse within 2e-4 N s
    (measured on the current built-in bowler -- heel at its FFC height, front MTP locked:
    1.1e-4 deg, 8.6e-8 m/s, 8.7e-6 m/s, 7.8e-6 N s with 1,472 right-hand sides; dopri5 at the same
    tolerances: 3.3e-3 deg, 1.1e-6, 2.3e-4 m/s, 9.3e-5 N s with 6,778; the full-run figures are in
    docs/simulator.md), at under a third of dopri5's evaluations."""
    kw = dict(t_max=0.03, release=False, output_dt=0.03)
    auto = simulate(felton, "torque", rtol=1e-7, atol=1e-8, **kw)
    assert auto.summary["integrator"] == "ark436"
    ref = simulate(felton, "torque", method="ark436", rtol=1e-11, atol=1e-12, **kw)
    a, c, b, i = _final(auto)
    ra, rc, rb, ri = _final(ref)
    assert np.abs(a - ra).max() < 2e-4
    assert np.abs(c - rc).max() < 1e-5
    assert np.abs(b - rb).max() < 2e-5
    assert np.abs(i - ri).max() < 2e-4
    assert auto.summary["rhs_evaluations"] < 2000   # measured 1472 (dopri5: 6778)
