"""minimize's contract: bad input gives a clear InputError; scores, components, callback, progress."""

from __future__ import annotations

import json
import math
import sqlite3

import numpy as np
import pytest

from fastbowl.errors import InputError
from fastbowl.optimise import OptimizeResult, minimize

# Short SA runs on purpose: the "too few temperature stages" warning is expected here.
pytestmark = pytest.mark.filterwarnings("ignore:max_evaluations=.*temperature stages:RuntimeWarning")


def _sphere(x):
    return float(np.sum((x - 0.3) ** 2))


@pytest.mark.parametrize(
    "bounds, field",
    [
        ([(1.0, 1.0)], "bounds[0]"),
        ([(0.0, 1.0), (2.0, 1.0)], "bounds[1]"),
        ([(0.0, math.inf)], "bounds[0]"),
        ([(math.nan, 1.0)], "bounds[0]"),
        ([], "bounds"),
        ([[0.0, 1.0, 2.0]], "bounds"),
        ("abc", "bounds"),
    ],
)
def test_bad_bounds(bounds, field):
    with pytest.raises(InputError) as exc:
        minimize(_sphere, bounds, method="sa", max_evaluations=10)
    assert exc.value.field == field


@pytest.mark.parametrize("budget", [0, -3, 2.5, "ten", True])
def test_bad_max_evaluations(budget):
    with pytest.raises(InputError, match="max_evaluations"):
        minimize(_sphere, [(0, 1)], method="sa", max_evaluations=budget)


def test_unknown_method_names_the_choices():
    with pytest.raises(InputError, match="unknown method 'nelder'.*cmaes, ga, sa|unknown method 'nelder'.*sa, ga, cmaes"):
        minimize(_sphere, [(0, 1)], method="nelder", max_evaluations=10)


@pytest.mark.parametrize("kw, field", [({"seed": -1}, "seed"), ({"workers": 0}, "workers"), ({"x0": [5.0]}, "x0"),
                                       ({"x0": [0.1, 0.2]}, "x0"), ({"resume": True}, "resume")])
def test_bad_arguments(kw, field):
    with pytest.raises(InputError) as exc:
        minimize(_sphere, [(0, 1)], method="ga", max_evaluations=10, **kw)
    assert exc.value.field == field


def test_fun_returning_garbage_is_a_clear_error():
    with pytest.raises(TypeError, match="must return a float"):
        minimize(lambda x: "fast", [(0, 1)], method="sa", max_evaluations=10, workers=1)


def test_components_are_stored_and_returned(tmp_path):
    def scored(x):
        return _sphere(x), {"speed": float(x[0]), "penalty": 0.0}

    run = tmp_path / "run.sqlite"
    r = minimize(scored, [(-1, 1)] * 2, method="ga", seed=0, max_evaluations=200, workers=1, population=10, checkpoint=run)
    assert r.components == {"speed": r.x[0], "penalty": 0.0}
    con = sqlite3.connect(run)
    rows = con.execute("SELECT id, x, score, components FROM evaluations ORDER BY id").fetchall()
    assert [row[0] for row in rows] == list(range(1, 201))
    best = min(rows, key=lambda row: row[2])
    assert json.loads(best[3])["speed"] == json.loads(best[1])[0] and best[2] == r.fun


def test_callback_stops_and_a_finished_run_resumes_without_evaluating(tmp_path):
    seen = []

    def cb(res):
        assert isinstance(res, OptimizeResult)
        seen.append(res.nfev)
        return len(seen) == 3

    run = tmp_path / "run.sqlite"
    r = minimize(_sphere, [(-1, 1)] * 2, method="ga", seed=0, max_evaluations=500, workers=1, population=10,
                 callback=cb, checkpoint=run)
    assert r.message == "stopped by callback" and r.nit == 3 and r.nfev == seen[-1] == 28

    def boom(x):
        raise AssertionError("a finished run must not evaluate again")

    again = minimize(boom, [(-1, 1)] * 2, method="ga", seed=0, max_evaluations=500, workers=1, population=10,
                     checkpoint=run, resume=True)
    assert again.nfev == r.nfev and again.fun == r.fun and np.array_equal(again.x, r.x)


def test_all_failed_is_inf_not_a_crash():
    r = minimize(lambda x: math.nan, [(0, 1)] * 2, method="sa", seed=0, max_evaluations=300, workers=1, n_t=2)
    assert r.fun == math.inf and r.nfev == 300 and r.x.shape == (2,)


def test_quiet_when_stderr_is_not_a_terminal(capfd):
    minimize(_sphere, [(0, 1)] * 2, method="ga", seed=0, max_evaluations=100, workers=1, population=10)
    assert capfd.readouterr().err == ""
    minimize(_sphere, [(0, 1)] * 2, method="ga", seed=0, max_evaluations=100, workers=1, population=10, progress=True)
    err = capfd.readouterr().err
    assert "eval" in err and "best=" in err


def test_exception_in_fun_propagates_and_leaves_a_resumable_run(tmp_path):
    calls = {"n": 0}

    def flaky(x):
        calls["n"] += 1
        if calls["n"] == 150:
            raise RuntimeError("simulation bug")
        return _sphere(x)

    run = tmp_path / "run.sqlite"
    kw = dict(method="ga", seed=2, max_evaluations=400, workers=1, population=10)
    with pytest.raises(RuntimeError, match="simulation bug"):
        minimize(flaky, [(-1, 1)] * 2, checkpoint=run, **kw)
    resumed = minimize(_sphere, [(-1, 1)] * 2, checkpoint=run, resume=True, **kw)
    fresh = minimize(_sphere, [(-1, 1)] * 2, **kw)
    assert resumed.fun == fresh.fun and resumed.nfev == fresh.nfev and resumed.history == fresh.history
