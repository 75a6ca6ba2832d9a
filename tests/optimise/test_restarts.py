"""Restarts until converged (fastbowl.optimise.restarts): the plan, the seeds, the criterion on
hand-made runs, and on real runs: the same seed gives the same restarts and answer, a run
broken off mid-restart resumes to the uninterrupted result, the ceiling ends a run that does not
converge."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fastbowl.errors import InputError
from fastbowl.optimise.restarts import (RestartPlan, budget_curve, convergence_check,
                                        minimize_until_converged, restart_seed)
from fastbowl.optimise.result import OptimizeResult
from optimise_testfuns import Breaks


def _res(fun, nfev, history, history_nfev):
    return OptimizeResult(x=np.zeros(1), fun=fun, nfev=nfev, nit=len(history), history=history,
                          history_nfev=history_nfev)


def test_plan_budgets_double_inside_the_ceiling():
    assert RestartPlan(3000, 24000, 0.05).budgets() == [3000, 6000, 12000]
    assert RestartPlan(10, 80, 0.05).budgets() == [10, 20, 40]
    assert RestartPlan(10, 30, 0.05, growth=1.0).budgets() == [10, 10, 10]
    with pytest.raises(InputError):
        RestartPlan(100, 50, 0.05)


def test_restart_seeds_follow_the_seed():
    assert restart_seed(11, 0) == 11
    s = [restart_seed(11, k) for k in range(4)]
    assert len(set(s)) == 4 and s == [restart_seed(11, k) for k in range(4)]
    assert restart_seed(12, 1) != restart_seed(11, 1)


def test_criterion_on_hand_made_runs():
    a = _res(-10.0, 100, [-8.0, -10.0], [50, 100])
    b = _res(-10.03, 200, [-9.0, -10.03], [100, 200])
    assert budget_curve([a, b]) == [[50, -8.0], [100, -10.0], [200, -10.0], [300, -10.03]]
    c = convergence_check([a, b], 0.05)
    # best two 0.03 apart; after 300 evaluations -10.03, after 150: -10.0 (gain 0.03)
    assert c["converged"] and c["spread"] == pytest.approx(0.03)
    assert c["last_doubling_gain"] == pytest.approx(0.03)
    # two restarts agree but the second doubling still gains 0.2: not converged
    d = _res(-10.2, 400, [-9.0, -10.2], [200, 400])
    e = _res(-10.18, 400, [-9.0, -10.18], [200, 400])
    c = convergence_check([a, d, e], 0.05)
    assert c["spread"] == pytest.approx(0.02) and c["last_doubling_gain"] == pytest.approx(0.2)
    assert not c["converged"]
    assert not convergence_check([a], 0.05)["converged"]   # one run tests nothing
    # two that agree are not enough when the plan asks for three
    assert not convergence_check([a, b], 0.05, min_restarts=3)["converged"]
    f = _res(-9.5, 100, [-9.5], [100])
    assert convergence_check([a, b, f], 0.05, min_restarts=3)["converged"]
    with pytest.raises(InputError):
        RestartPlan(10, 30, 0.05, min_restarts=1)
    assert "at least 3 restarts" in RestartPlan(10, 30, 0.05, growth=1.0, min_restarts=3).criterion()


def sphere(x):
    return float(np.sum((x - 0.3) ** 2))


def rugged(x):   # many local optima far apart in value: restarts disagree
    return float(np.sum(x ** 2 - 3.0 * np.cos(9.0 * x)))


def test_same_seed_same_restarts_and_stops_when_converged():
    plan = RestartPlan(60, 2000, 1e-3)
    kw = dict(method="cmaes", workers=1, sigma0=0.3)
    a = minimize_until_converged(sphere, [(-1, 1)] * 2, plan=plan, seed=5, **kw)
    b = minimize_until_converged(sphere, [(-1, 1)] * 2, plan=plan, seed=5, **kw)
    assert a[2]["converged"] and len(a[1]) < len(plan.budgets())
    assert [r.fun for r in a[1]] == [r.fun for r in b[1]] and a[3] == b[3]
    assert np.array_equal(a[0].x, b[0].x)
    assert a[3][0] == 5


def test_ceiling_ends_a_run_that_does_not_converge():
    plan = RestartPlan(20, 140, 1e-9)   # 20, 40, 80: the fourth (160) would pass 140
    best, results, check, seeds = minimize_until_converged(
        rugged, [(-3, 3)] * 4, plan=plan, seed=1, method="cmaes", workers=1)
    assert [r.nfev for r in results] == [20, 40, 80]
    assert not check["converged"] and best.fun == min(r.fun for r in results)



def test_broken_off_mid_restart_resumes_to_the_uninterrupted_result(tmp_path):
    plan = RestartPlan(20, 140, 1e-9)
    ck = tmp_path / "run.sqlite"
    kw = dict(plan=plan, seed=3, method="cmaes", workers=1)
    with pytest.raises(KeyboardInterrupt):
        minimize_until_converged(Breaks(rugged, 75), [(-3, 3)] * 4, checkpoint=ck, **kw)   # in restart 3
    assert (tmp_path / "run-r1.sqlite").exists() and (tmp_path / "run-r3.sqlite").exists()
    r = minimize_until_converged(rugged, [(-3, 3)] * 4, checkpoint=ck, resume=True, **kw)
    w = minimize_until_converged(rugged, [(-3, 3)] * 4, **kw)
    assert [x.fun for x in r[1]] == [x.fun for x in w[1]]
    assert [x.history for x in r[1]] == [x.history for x in w[1]]
    assert np.array_equal(r[0].x, w[0].x) and not math.isnan(r[0].fun)


def test_resume_of_a_missing_run_never_starts_over(tmp_path):
    with pytest.raises(InputError, match="never starts over"):
        minimize_until_converged(sphere, [(-1, 1)] * 2, plan=RestartPlan(10, 30, 0.1), seed=1,
                                 method="cmaes", workers=1, checkpoint=tmp_path / "nope.sqlite",
                                 resume=True)
