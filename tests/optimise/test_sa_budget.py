"""Simulated annealing's budget schedule (the default when ``max_evaluations`` is given): what it
reaches on shifted test functions at default settings, the cooling it plans (from T0 to
T_final * T0 within the budget, serial and speculative), which schedule the options select, and
resume under it.

Reached at default settings, [-5, 5]^n (``bench/sa_budget.py``: seeds 0-2, and Corana's fixed
schedule at the same budgets, in docs/optimise.md): shifted 6-D sphere 8e-8 in 100 000
evaluations (Corana's schedule: 0.2-0.7) and 1.5e-7, 6.7e-8 in 10 000 (seeds 1, 2); shifted
ellipsoid, condition 1e3, 6-D, 6.9e-6 in 100 000; the same rotated, 10-D, 1.6e-4; shifted
Rosenbrock, 6-D, 1.2e-4 (seed 0 where not said). The assertions leave about a decade of margin.
"""

from __future__ import annotations

import json
import pickle
import sqlite3

import numpy as np
import pytest

from fastbowl.errors import InputError
from fastbowl.optimise import minimize
from fastbowl.optimise.sa import BUDGET_N_T, BUDGET_T_FINAL, SimulatedAnnealing
from optimise_testfuns import Breaks, Ellipsoid, Rastrigin, Rosenbrock


def _sphere(n, seed=0):
    """A shifted sphere, minimum 0 at a point drawn from the seed in [-3, 3]^n, box [-5, 5]^n."""
    return Ellipsoid(n, cond=1.0, seed=seed, rotate=False)


def test_shifted_sphere_6d_within_100000_evaluations():
    """Issue 12's must-have: f < 0.01 on a shifted 6-D sphere within 100 000 evaluations at
    default settings (Corana's fixed schedule ends at 0.2-0.7 there); it reaches 8e-8."""
    f = _sphere(6)
    r = minimize(f, f.bounds, method="sa", seed=0, max_evaluations=100_000, workers=1)
    assert r.nfev <= 100_000
    assert r.fun < 1e-6
    assert np.max(np.abs(r.x - f.xopt)) < 1e-3


@pytest.mark.parametrize("seed", [1, 2])
def test_shifted_sphere_6d_within_10000_evaluations(seed):
    """A tenth of the budget: the schedule is planned for it, and still ends converged (~1e-7;
    Corana's schedule: ~1.5)."""
    f = _sphere(6, seed)
    r = minimize(f, f.bounds, method="sa", seed=seed, max_evaluations=10_000, workers=1)
    assert r.nfev <= 10_000 and r.fun < 2e-6


@pytest.mark.slow
def test_shifted_ellipsoid_cond_1e3_6d():
    f = Ellipsoid(6, cond=1e3, rotate=False)
    r = minimize(f, f.bounds, method="sa", seed=0, max_evaluations=100_000, workers=1)
    assert r.nfev <= 100_000 and r.fun < 1e-4


@pytest.mark.slow
def test_rotated_shifted_ellipsoid_cond_1e3_10d():
    f = Ellipsoid(10, cond=1e3)
    r = minimize(f, f.bounds, method="sa", seed=0, max_evaluations=100_000, workers=1)
    assert r.nfev <= 100_000 and r.fun < 2e-3


@pytest.mark.slow
def test_shifted_rosenbrock_6d():
    f = Rosenbrock(6)
    r = minimize(f, f.bounds, method="sa", seed=0, max_evaluations=100_000, workers=1)
    assert r.nfev <= 100_000 and r.fun < 1.5e-3
    assert np.max(np.abs(r.x - f.xopt)) < 0.05


# -- the schedule ---------------------------------------------------------------------------------

def _temperatures(run):
    """(nfev, T) at every step of a run file, and the optimiser's final state."""
    con = sqlite3.connect(run)
    steps = [(nfev, json.loads(summary)["T"]) for nfev, summary in
             con.execute("SELECT nfev, summary FROM steps ORDER BY step")]
    state = pickle.loads(con.execute("SELECT blob FROM state").fetchone()[0])["optimiser"]
    con.close()
    return steps, state


@pytest.mark.parametrize("k", [1, 4])
def test_cooling_reaches_T_final_within_the_budget(tmp_path, k):
    """T falls from T0 to T_final * T0 and reaches it in the last stages of the budget, with
    speculation (whose wasted points count) too; serially by one constant factor per stage."""
    f, budget = Rosenbrock(4), 24_000
    run = tmp_path / "run.sqlite"
    r = minimize(f, f.bounds, method="sa", seed=0, max_evaluations=budget, workers=1, parallel_trials=k,
                 eps=0.0, checkpoint=run)  # eps = 0: no early stop by Corana's rule
    steps, state = _temperatures(run)
    assert r.nfev == budget and state["schedule"] == "budget"
    t0, t_end = state["T_first"], BUDGET_T_FINAL * state["T_first"]
    temps = [t for _, t in steps[1:]]  # step 0 is the T0 sample
    assert temps[0] == t0 and temps[-1] == t_end
    assert all(b <= a for a, b in zip(temps, temps[1:]))
    first_at_end = next(nfev for nfev, t in steps if t == t_end)
    stage = budget / state["stages"]  # evaluations per stage, on average
    assert budget - 3 * stage <= first_at_end < budget - stage
    if k == 1:
        distinct = sorted(set(temps), reverse=True)
        ratios = np.diff(np.log(distinct))
        assert np.allclose(ratios, ratios[0], rtol=1e-9)
        assert len(distinct) == state["stages"]  # (4 * 20 * 5 = 400 evaluations a stage)
        assert state["stages"] == (budget - 10) // (BUDGET_N_T * 20 * 4)


def test_which_schedule_the_options_select():
    def schedule(options, budget):
        sa = SimulatedAnnealing(3, 0, options)
        sa.check_budget(budget)
        return sa.schedule, sa.n_t

    assert schedule({}, 10**6) == ("budget", BUDGET_N_T)
    assert schedule({}, None) == ("corana", 100)  # nothing to plan for: Corana's rule stops it
    assert schedule({"n_t": 3}, 10**6) == ("corana", 3)  # a fixed schedule asked for
    assert schedule({"r_t": 0.9}, 10**6) == ("corana", 100)
    assert schedule({"schedule": "budget", "n_t": 3}, 10**6) == ("budget", 3)
    assert schedule({"schedule": "corana"}, 10**6) == ("corana", 100)
    with pytest.raises(InputError, match="max_evaluations"):
        schedule({"schedule": "budget"}, None)
    with pytest.raises(InputError, match="r_t"):
        schedule({"schedule": "budget", "r_t": 0.9}, 10**6)


def test_warns_when_the_budget_allows_few_stages():
    with pytest.warns(RuntimeWarning, match=r"only 2\.2 temperature stages of N_T\*N_S\*n = 900"):
        minimize(lambda x: float(np.sum(x**2)), [(-1, 1)] * 9, method="sa", seed=0, max_evaluations=2000,
                 workers=1)


# -- resume under the budget schedule ---------------------------------------------------------------

F = Rastrigin(3)



def _same(a, b):
    assert np.array_equal(a.x, b.x) and a.fun == b.fun and a.nfev == b.nfev
    assert a.history == b.history and a.history_nfev == b.history_nfev and a.message == b.message


@pytest.mark.parametrize("k", [1, 5])
def test_broken_off_then_resumed_is_the_uninterrupted_run(tmp_path, k):
    kw = dict(method="sa", seed=1, max_evaluations=6000, workers=1, parallel_trials=k)
    run = tmp_path / "run.sqlite"
    with pytest.raises(KeyboardInterrupt):
        minimize(Breaks(F, 2345), F.bounds, checkpoint=run, **kw)
    resumed = minimize(F, F.bounds, checkpoint=run, resume=True, **kw)
    _same(resumed, minimize(F, F.bounds, **kw))


def test_a_budget_extended_by_resume_replans_the_cooling(tmp_path):
    """Unlike Corana's schedule, the plan depends on the budget: a run of 6000 broken off and
    resumed with 12 000 re-plans its remaining cooling over the new budget; one that has already
    ended at T_final * T0 stays there (more evaluations refine at the final temperature)."""
    kw = dict(method="sa", seed=1, workers=1, eps=0.0)  # eps = 0: no early stop by Corana's rule
    extended, stayed = [], []
    for name in ("a", "b"):
        run = tmp_path / f"{name}.sqlite"
        with pytest.raises(KeyboardInterrupt):
            minimize(Breaks(F, 2345), F.bounds, max_evaluations=6000, checkpoint=run, **kw)
        extended.append(minimize(F, F.bounds, max_evaluations=12_000, checkpoint=run, resume=True, **kw))
        steps, state = _temperatures(run)
        t_end = BUDGET_T_FINAL * state["T_first"]
        first_at_end = next(nfev for nfev, t in steps if t == t_end)
        assert extended[-1].nfev == 12_000 and 12_000 - 3 * 300 <= first_at_end < 12_000 - 300
        run = tmp_path / f"{name}-whole.sqlite"
        minimize(F, F.bounds, max_evaluations=6000, checkpoint=run, **kw)
        assert _temperatures(run)[0][-1][1] == t_end  # same T0 sample, same T0
        stayed.append(minimize(F, F.bounds, max_evaluations=12_000, checkpoint=run, resume=True, **kw))
        steps, _ = _temperatures(run)
        assert stayed[-1].nfev == 12_000 and all(t == t_end for nfev, t in steps if nfev > 6000)
    _same(*extended)
    _same(*stayed)


def test_a_run_file_from_before_the_budget_schedule_resumes_as_corana():
    """A state without the budget schedule's fields (as written before it existed) was a Corana
    run: it continues as one, point for point, even without options that would select it."""

    def drive(opt, calls):
        points = []
        for _ in range(calls):
            u = opt.ask(None)
            opt.tell(u, np.array([F(-5.12 + 10.24 * p) for p in u]))
            points.append(u)
        return np.concatenate(points)

    ref = SimulatedAnnealing(3, 4, {"schedule": "corana"})  # a stage: 100 * 20 * 3 = 6000 trials
    ref.check_budget(None)
    drive(ref, 500)
    old = {k: v for k, v in ref.get_state().items() if k not in ("schedule", "used", "T_first", "used_at_stage")}
    old = pickle.loads(pickle.dumps(old))
    again = SimulatedAnnealing(3, 4, {})  # with a budget: the budget schedule, were it a new run
    again.check_budget(10**6)
    again.set_state(old)
    assert again.schedule == "corana" and again.r_t == 0.85
    t0 = ref.T
    assert np.array_equal(drive(again, 7000), drive(ref, 7000))
    assert again.stages == 1 and again.T == 0.85 * t0  # cooled once, by Corana's r_T


def test_a_budget_run_resumed_without_a_budget_is_refused(tmp_path):
    run = tmp_path / "run.sqlite"
    with pytest.raises(KeyboardInterrupt):
        minimize(Breaks(F, 700), F.bounds, method="sa", seed=0, max_evaluations=6000, workers=1, checkpoint=run)
    with pytest.raises(InputError, match="max_evaluations.*budget schedule"):
        minimize(F, F.bounds, method="sa", seed=0, workers=1, checkpoint=run, resume=True)
