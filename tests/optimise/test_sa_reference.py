"""Simulated annealing against a second, plain implementation of Corana et al. (1987).

The reference below is the paper's algorithm written as one straight loop (steps 1-6 of
Corana's section 3), using the same random numbers as fastbowl's SA (the seed's stream for the
T0 sample, then one stream per step-adjustment block). fastbowl's version is an ask/tell state
machine with speculation trees and resumable batches; both must visit exactly the same points.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fastbowl.optimise import minimize
from optimise_testfuns import Rastrigin

pytestmark = pytest.mark.filterwarnings("ignore:max_evaluations=.*temperature stages:RuntimeWarning")


def corana_reference(f, n, seed, n_s=20, n_t=2, r_t=0.85, c=2.0, eps=1e-6, n_eps=4, v0=0.25):
    """Corana et al. (1987) SA on [0, 1]^n; returns (every point evaluated, f_opt, x_opt)."""
    seen = []

    def score(u):
        seen.append(u.copy())
        return f(u)

    rng = np.random.default_rng(seed)
    key = int(rng.integers(2**62))
    sample = rng.random((max(10, 2 * n), n))
    fs = np.array([score(u) for u in sample])
    T = float(np.std(fs))
    x = sample[int(np.argmin(fs))].copy()
    fx = float(fs.min())
    xopt, fopt = x.copy(), fx
    v = np.full(n, v0)
    fstar = []
    block, j = 0, 0
    while True:
        for _ in range(n_t):  # step 5: N_T step adjustments per temperature
            g = np.random.default_rng([key, block])
            u_met, r, fallback = g.random(n_s * n), g.uniform(-1, 1, (n_s * n, 8)), g.random(n_s * n)
            accepted = np.zeros(n)
            for p in range(n_s * n):  # steps 1-3: N_S cycles over the coordinates
                h = j % n
                trial = x.copy()
                trial[h] = fallback[p]
                for rr in r[p]:
                    if 0.0 <= x[h] + rr * v[h] <= 1.0:
                        trial[h] = x[h] + rr * v[h]
                        break
                ft = score(trial)
                if ft <= fx or u_met[p] < math.exp(-(ft - fx) / T):
                    x, fx = trial, ft
                    accepted[h] += 1
                    if ft < fopt:
                        xopt, fopt = trial.copy(), ft
                j += 1
            a = accepted / n_s  # step 4: step-vector adjustment
            for h in range(n):
                if a[h] > 0.6:
                    v[h] *= 1 + c * (a[h] - 0.6) / 0.4
                elif a[h] < 0.4:
                    v[h] /= 1 + c * (0.4 - a[h]) / 0.4
            v = np.clip(v, 1e-15, 1.0)
            block += 1
        fstar.append(fx)  # step 6: termination test, then cool and restart from the optimum
        if len(fstar) > n_eps and all(abs(fstar[-1] - fstar[-1 - q]) <= eps for q in range(1, n_eps + 1)) \
                and fstar[-1] - fopt <= eps:
            return seen, fopt, xopt
        T *= r_t
        x, fx = xopt.copy(), fopt


@pytest.mark.parametrize("seed", [0, 1])
def test_same_points_as_the_reference(seed):
    """Every evaluated point, the count, and the optimum agree with the reference to 1e-12."""
    f = Rastrigin(3)
    unit = lambda u: f(-5.12 + 10.24 * np.asarray(u))  # noqa: E731 - the problem in unit space
    ref_points, ref_fopt, ref_xopt = corana_reference(unit, 3, seed)
    seen = []

    def recorded(x):
        seen.append(np.array(x))
        return f(x)

    r = minimize(recorded, f.bounds, method="sa", seed=seed, workers=1, n_t=2, schedule="corana")
    assert r.success and r.nfev == len(ref_points)
    assert np.allclose(np.array(seen), -5.12 + 10.24 * np.array(ref_points), rtol=0, atol=1e-12)
    assert r.fun == pytest.approx(ref_fopt, abs=1e-12)
    assert np.allclose(r.x, -5.12 + 10.24 * ref_xopt, atol=1e-12)

    # Speculating 7 points per batch walks the same chain (same number of steps, same stop);
    # its result is the best point evaluated, which a wasted speculative point may improve on.
    spec = minimize(f, f.bounds, method="sa", seed=seed, workers=1, n_t=2, parallel_trials=7,
                    schedule="corana")
    assert spec.success and spec.nit == r.nit and spec.nfev > r.nfev and spec.fun <= r.fun
