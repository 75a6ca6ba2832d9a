"""Simulated annealing (Corana et al. 1987): known optima within stated budgets, the paper's
defaults, repeatability, deterministic speculation, bounds and penalised points.

Corana's fixed schedule (``schedule="corana"``; seed 0; SA is a slow, sequential method — these
are what it reaches, stated honestly, with N_T reduced from Corana's max(100, 5n) where said):

* rotated, shifted ellipsoid, 10-D, condition 1e3, N_T = 5: f < 1e-2 within 100 000 evaluations
  (on condition 1e6 it does not get below ~20 in 200 000: coordinate steps and rotation clash);
* shifted Rosenbrock, 10-D, N_T = 3: converges by Corana's rule to f < 1e-4 within 150 000;
* shifted Rastrigin, 4-D (~10^4 local minima in the box), N_T = 20: the global minimum,
  f < 1e-6, within 200 000.

The budget schedule (the default) is tested in ``test_sa_budget.py``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fastbowl.optimise import minimize
from fastbowl.optimise.sa import SimulatedAnnealing
from optimise_testfuns import Ellipsoid, Rastrigin, Rosenbrock

# Short SA runs on purpose: the "too few temperature stages" warning is expected here.
pytestmark = pytest.mark.filterwarnings("ignore:max_evaluations=.*temperature stages:RuntimeWarning")


@pytest.mark.slow
def test_sa_rotated_ellipsoid_10d():
    f = Ellipsoid(10, cond=1e3)
    r = minimize(f, f.bounds, method="sa", seed=0, max_evaluations=100_000, workers=1, n_t=5,
                 schedule="corana")
    assert r.nfev <= 100_000
    assert r.fun < 1e-2
    assert np.max(np.abs(r.x - f.xopt)) < 0.05


@pytest.mark.slow
def test_sa_rosenbrock_10d_converges_by_corana_rule():
    f = Rosenbrock(10)
    r = minimize(f, f.bounds, method="sa", seed=0, max_evaluations=150_000, workers=1, n_t=3,
                 schedule="corana")
    assert r.success, r.message
    assert r.fun < 1e-4
    assert np.max(np.abs(r.x - f.xopt)) < 0.02


@pytest.mark.slow
def test_sa_rastrigin_4d_finds_global_minimum():
    f = Rastrigin(4)
    r = minimize(f, f.bounds, method="sa", seed=0, max_evaluations=200_000, workers=1, n_t=20,
                 schedule="corana")
    assert r.fun < 1e-6
    assert np.max(np.abs(r.x - f.xopt)) < 1e-3


def test_sa_corana_defaults_are_corana_1987():
    sa = SimulatedAnnealing(9, 0, {"schedule": "corana"})
    o = sa.options
    assert (o["n_s"], sa.r_t, o["c"], o["eps"], o["n_eps"]) == (20, 0.85, 2.0, 1e-6, 4)
    assert sa.n_t == 100 and SimulatedAnnealing(30, 0, {"schedule": "corana"}).n_t == 150  # max(100, 5 n)


def _sphere(x):
    return float(np.sum((x - 0.3) ** 2))


def test_sa_repeatable_same_seed_identical_other_seed_differs():
    kw = dict(method="sa", max_evaluations=3000, workers=1, n_t=3, schedule="corana")
    a = minimize(_sphere, [(-1, 1)] * 5, seed=7, **kw)
    b = minimize(_sphere, [(-1, 1)] * 5, seed=7, **kw)
    c = minimize(_sphere, [(-1, 1)] * 5, seed=8, **kw)
    assert np.array_equal(a.x, b.x) and a.fun == b.fun and a.nfev == b.nfev and a.history == b.history
    assert a.fun != c.fun


def _chain(run):
    """The SA chain's own state in a run file: (x_opt, f_opt, trials, temperature, stages)."""
    import pickle
    import sqlite3

    con = sqlite3.connect(run)
    state = pickle.loads(con.execute("SELECT blob FROM state").fetchone()[0])["optimiser"]
    con.close()
    return state["xopt"].tolist(), state["fopt"], state["j"], state["T"], state["stages"]


def test_sa_speculation_follows_the_same_chain(tmp_path):
    """A speculation tree of 5 points per batch walks exactly Corana's serial chain, at a cost."""
    kw = dict(method="sa", seed=3, workers=1, n_t=3, schedule="corana")
    serial = minimize(_sphere, [(-1, 1)] * 4, parallel_trials=1, checkpoint=tmp_path / "1.sqlite", **kw)
    spec = minimize(_sphere, [(-1, 1)] * 4, parallel_trials=5, checkpoint=tmp_path / "5.sqlite", **kw)
    assert serial.success and spec.success and serial.nit == spec.nit
    assert _chain(tmp_path / "1.sqlite") == _chain(tmp_path / "5.sqlite")
    assert spec.nfev > serial.nfev
    assert spec.fun <= serial.fun  # the best evaluated point: speculation can only add to it


def test_sa_process_pool_matches_serial():
    kw = dict(method="sa", seed=2, max_evaluations=1500, n_t=3, parallel_trials=4, schedule="corana")
    one = minimize(_sphere, [(-1, 1)] * 3, workers=1, **kw)
    two = minimize(lambda x: _sphere(x), [(-1, 1)] * 3, workers=2, **kw)  # a closure: cloudpickle
    assert np.array_equal(one.x, two.x) and one.fun == two.fun and one.nfev == two.nfev == 1500


def test_sa_honours_bounds_and_budget():
    seen = []

    def slope(x):  # minimum outside the box: the search must stop at the bounds
        seen.append(np.array(x))
        return float(np.sum(x))

    low, high = np.array([1.0, -2.0, 0.5]), np.array([3.0, 2.0, 0.75])
    r = minimize(slope, np.column_stack([low, high]), method="sa", seed=0, max_evaluations=4000, workers=1, n_t=3,
                 schedule="corana")
    pts = np.array(seen)
    assert r.nfev == len(seen) == 4000
    assert np.all(pts >= low) and np.all(pts <= high)
    assert np.allclose(r.x, low, atol=0.02)  # within 1 % of the widest side


def test_sa_failed_points_are_penalised_not_fatal():
    def half_fails(x):
        return math.nan if x[0] > 0.2 else _sphere(x)

    r = minimize(half_fails, [(-1, 1)] * 3, method="sa", seed=0, max_evaluations=3000, workers=1, n_t=3,
                 schedule="corana")
    assert math.isfinite(r.fun) and r.x[0] <= 0.2 and r.fun < 0.05


def test_sa_starts_at_x0_in_parameter_units():
    seen = []

    def rec(x):
        seen.append(np.array(x))
        return _sphere(x)

    minimize(rec, [(-1, 1)] * 2, method="sa", seed=0, max_evaluations=5, workers=1, x0=[0.25, -0.5], T0=1.0)
    assert np.allclose(seen[0], [0.25, -0.5])


@pytest.mark.parametrize("opt, value", [("r_t", 1.0), ("n_s", 0), ("T0", -1.0), ("v0", 2.0), ("nonsense", 1),
                                        ("schedule", "linear"), ("T_final", 0.0), ("T_final", 1.0)])
def test_sa_bad_options(opt, value):
    from fastbowl.errors import InputError

    with pytest.raises(InputError, match=opt):
        minimize(_sphere, [(-1, 1)] * 2, method="sa", seed=0, max_evaluations=10, **{opt: value})


def test_sa_warns_when_the_budget_cannot_cool():
    with pytest.warns(RuntimeWarning, match=r"only 0\.1 temperature stages of N_T\*N_S\*n = 18000"):
        minimize(_sphere, [(-1, 1)] * 9, method="sa", seed=0, max_evaluations=2000, workers=1, schedule="corana")
