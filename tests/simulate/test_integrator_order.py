"""Each integrator's order, measured: halve the step on a problem with an exact solution and the
error must fall by 2^p (diffrax-style check)."""

import math

import numpy as np
import pytest

from fastbowl.simulate import simulate
from fastbowl.simulate.tableaus import METHODS, ORDERS


def _rk_solve(tab, f, y0, t_end, n):
    """Plain fixed-step use of a tableau's propagating weights (the production step formula)."""
    h = t_end / n
    y = np.array(y0, float)
    t = 0.0
    s = tab.b.size
    for _ in range(n):
        k = np.zeros((s, y.size))
        for i in range(s):
            k[i] = f(t + tab.c[i] * h, y + h * (tab.a[i, :i] @ k[:i]))
        y = y + h * (tab.b @ k)
        t += h
    return y


@pytest.mark.parametrize("name", sorted(METHODS))
def test_tableau_order_on_forced_oscillator(name):
    """y'' = -y + cos(2t) (a time-dependent right-hand side, so the c-nodes are exercised too):
    exact y = (4/3) cos t - (1/3) cos 2t for y(0) = 1, y'(0) = 0."""
    tab = METHODS[name]()

    def f(t, y):
        return np.array([y[1], -y[0] + math.cos(2 * t)])

    exact = np.array([4 / 3 * math.cos(2.0) - 1 / 3 * math.cos(4.0),
                      -4 / 3 * math.sin(2.0) + 2 / 3 * math.sin(4.0)])
    errs = [np.abs(_rk_solve(tab, f, [1.0, 0.0], 2.0, n) - exact).max() for n in (20, 40, 80)]
    p = ORDERS[name]
    for e1, e2 in zip(errs, errs[1:]):
        assert math.log2(e1 / e2) == pytest.approx(p, abs=0.35)


def test_embedded_error_estimates_have_the_lower_order():
    """The error weights e = b - b_hat integrate to zero for low-order terms: the estimate of a
    pair p(q) is O(h^(q+1)); check sum(e) = 0 and sum(e c) = 0 (consistency conditions)."""
    for name, make in METHODS.items():
        tab = make()
        if not tab.adaptive:
            continue
        assert abs(tab.e.sum()) < 1e-14, name
        assert abs(tab.e @ tab.c) < 1e-14, name


def test_production_integrator_converges_at_fourth_order(felton):
    """The full model with classical RK4 at fixed steps against a tight dopri5 reference:
    halving the step divides the state error by ~2^4. Smooth configuration: contact and muscles
    off, and no damping in the wobbling springs (their damping term (r . v) r / |r|^2 is not
    smooth where a spring passes through zero length, as every one does at t = 0, which would
    show up as a lower order)."""
    from sim_variants import no_damping, variant

    b = variant(felton, no_damping)
    kw = dict(muscles=False, contact=False, release=False, t_max=0.05, output_dt=0.05)
    ref = simulate(b, "torque", method="dopri5", rtol=1e-13, atol=1e-14, **kw)
    errs = []
    for h in (1e-3, 5e-4, 2.5e-4):
        r = simulate(b, "torque", method="rk4", hmax=h, **kw)
        errs.append(np.abs(r.q[-1] - ref.q[-1]).max())
    for e1, e2 in zip(errs, errs[1:]):
        assert math.log2(e1 / e2) == pytest.approx(4.0, abs=0.5), errs
    assert errs[-1] > 1e-11, "errors must stay above the reference accuracy"
