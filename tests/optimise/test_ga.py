"""Carroll-style genetic algorithm: known optima within stated budgets, repeatability, micro-GA,
bounds, elitism.

Budgets and tolerances (seed 0, population 100 where said). A GA with coordinate-wise operators
is good on separable multimodal problems and poor on rotated, ill-conditioned ones; these are
what it reaches, stated honestly:

* shifted Rastrigin 10-D (~10^10 local minima in the box), population 100: the global minimum,
  f < 1e-6, within 60 000 evaluations;
* shifted Rastrigin 5-D, micro-GA (population 5, restarts): f < 0.1 (the global basin; the
  nearest local minimum scores ~1) within 12 000;
* rotated, shifted ellipsoid 10-D, condition 1e3, population 100: only f < 2 within 60 000
  (from ~2 000 for the best random point);
* shifted Rosenbrock 10-D, population 100: only f < 10 within 60 000 (it creeps along the valley).
"""

from __future__ import annotations

import numpy as np
import pytest

from fastbowl.optimise import minimize
from fastbowl.optimise.ga import GeneticAlgorithm
from optimise_testfuns import Ellipsoid, Rastrigin, Rosenbrock


def test_ga_rastrigin_10d_global_minimum():
    f = Rastrigin(10)
    r = minimize(f, f.bounds, method="ga", seed=0, max_evaluations=60_000, workers=1)  # population 100
    assert r.nfev == 60_000
    assert r.fun < 1e-6
    assert np.max(np.abs(r.x - f.xopt)) < 1e-3


@pytest.mark.slow
def test_micro_ga_rastrigin_5d():
    f = Rastrigin(5)
    r = minimize(f, f.bounds, method="ga", seed=0, max_evaluations=12_000, workers=1, micro=True)
    assert r.fun < 0.1  # the global basin: the nearest local minimum scores ~1


@pytest.mark.parametrize("f, tol", [(Ellipsoid(10, cond=1e3), 2.0), (Rosenbrock(10), 10.0)])
def test_ga_rotated_problems_within_stated_tolerance(f, tol):
    r = minimize(f, f.bounds, method="ga", seed=0, max_evaluations=60_000, workers=1, population=100)
    assert r.fun < tol
    assert r.history[-1] < r.history[0] / 100  # and it did make progress


def test_ga_defaults_follow_carroll():
    ga = GeneticAlgorithm(10, seed=0)
    assert ga.pop_size == 100 and ga.p_cross == 0.5
    assert ga.p_jump == pytest.approx(1 / 100) and ga.p_creep == pytest.approx(15 / 100)
    micro = GeneticAlgorithm(10, seed=0, options={"micro": True})
    assert micro.pop_size == 5 and micro.p_jump == 0.0 and micro.p_creep == 0.0


def _sphere(x):
    return float(np.sum((x - 0.3) ** 2))


def test_ga_repeatable_and_elitist():
    kw = dict(method="ga", max_evaluations=2000, workers=1, population=20)
    a = minimize(_sphere, [(-1, 1)] * 4, seed=4, **kw)
    b = minimize(_sphere, [(-1, 1)] * 4, seed=4, **kw)
    c = minimize(_sphere, [(-1, 1)] * 4, seed=5, **kw)
    assert np.array_equal(a.x, b.x) and a.fun == b.fun and a.nfev == b.nfev and a.history == b.history
    assert a.fun != c.fun
    # Elitism: the best score never gets worse, and the elite is not scored again
    # (20 for the first generation, then 19 children per generation).
    assert all(p >= q for p, q in zip(a.history, a.history[1:]))
    assert a.history_nfev[:3] == [20, 39, 58]


def test_ga_process_pool_matches_serial():
    kw = dict(method="ga", seed=1, max_evaluations=400, population=16)
    one = minimize(_sphere, [(-1, 1)] * 3, workers=1, **kw)
    two = minimize(_sphere, [(-1, 1)] * 3, workers=2, **kw)
    assert np.array_equal(one.x, two.x) and one.fun == two.fun and one.nfev == two.nfev


def test_ga_honours_bounds():
    seen = []

    def slope(x):
        seen.append(np.array(x))
        return float(-x[0] + x[1])

    r = minimize(slope, [(0.0, 1.0), (5.0, 6.0)], method="ga", seed=0, max_evaluations=1500, workers=1, population=20)
    pts = np.array(seen)
    assert pts[:, 0].min() >= 0 and pts[:, 0].max() <= 1 and pts[:, 1].min() >= 5 and pts[:, 1].max() <= 6
    assert np.allclose(r.x, [1.0, 5.0], atol=1e-2)


def test_ga_stops_at_max_generations_without_budget():
    r = minimize(_sphere, [(-1, 1)] * 2, method="ga", seed=0, workers=1, population=10, max_generations=7)
    assert r.nit == 7 and r.nfev == 10 + 6 * 9 and r.success
