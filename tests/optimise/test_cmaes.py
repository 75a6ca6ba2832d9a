"""CMA-ES through pycma: known optima within stated budgets, repeatability without numpy's global
generator, bounds, failed points.

Budgets and tolerances (seed 0, pycma defaults, sigma0 = 0.25 of the box):
rotated, shifted ellipsoid (condition 1e6) 10-D: f < 1e-10 within 10 000 evaluations, 20-D within
40 000; shifted Rosenbrock 10-D: f < 1e-10 within 15 000.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fastbowl.optimise import minimize
from optimise_testfuns import Ellipsoid, Rosenbrock


@pytest.mark.slow
@pytest.mark.parametrize("n, budget", [(10, 10_000), (20, 40_000)])
def test_cmaes_rotated_ellipsoid(n, budget):
    f = Ellipsoid(n, cond=1e6)
    r = minimize(f, f.bounds, method="cmaes", seed=0, max_evaluations=budget, workers=1)
    assert r.nfev <= budget
    assert r.fun < 1e-10
    assert np.max(np.abs(r.x - f.xopt)) < 1e-4


def test_cmaes_rosenbrock_10d():
    f = Rosenbrock(10)
    r = minimize(f, f.bounds, method="cmaes", seed=0, max_evaluations=15_000, workers=1)
    assert r.success, r.message
    assert r.fun < 1e-10
    assert np.max(np.abs(r.x - f.xopt)) < 1e-4


def test_cmaes_repeatable_and_leaves_numpy_global_generator_alone():
    f = Rosenbrock(4)
    np.random.seed(1)
    a = minimize(f, f.bounds, method="cmaes", seed=5, max_evaluations=600, workers=1)
    after = np.random.rand()
    np.random.seed(1)
    assert np.random.rand() == after  # pycma drew nothing from the global generator
    np.random.seed(99)
    b = minimize(f, f.bounds, method="cmaes", seed=5, max_evaluations=600, workers=1)
    c = minimize(f, f.bounds, method="cmaes", seed=6, max_evaluations=600, workers=1)
    assert np.array_equal(a.x, b.x) and a.fun == b.fun and a.nfev == b.nfev and a.history == b.history
    assert a.fun != c.fun


def test_cmaes_honours_bounds():
    seen = []

    def outside(x):  # unconstrained minimum at (10, -10), outside the box
        seen.append(np.array(x))
        return float((x[0] - 10.0) ** 2 + (x[1] + 10.0) ** 2)

    r = minimize(outside, [(0.0, 2.0), (-1.0, 1.0)], method="cmaes", seed=0, max_evaluations=1500, workers=1)
    pts = np.array(seen)
    assert pts[:, 0].min() >= 0.0 and pts[:, 0].max() <= 2.0
    assert pts[:, 1].min() >= -1.0 and pts[:, 1].max() <= 1.0
    assert np.allclose(r.x, [2.0, -1.0], atol=1e-3)


def test_cmaes_failed_points_rank_last():
    def fails_right(x):
        return math.inf if x[0] > 0.5 else float(np.sum((x - 0.2) ** 2))

    r = minimize(fails_right, [(-1, 1)] * 3, method="cmaes", seed=0, max_evaluations=2000, workers=1)
    assert r.fun < 1e-8 and r.x[0] <= 0.5


def test_cmaes_one_dimension():
    r = minimize(lambda x: float((x[0] - 0.7) ** 2), [(0, 1)], method="cmaes", seed=0, max_evaluations=800, workers=1)
    assert r.x.shape == (1,) and abs(r.x[0] - 0.7) < 1e-4
