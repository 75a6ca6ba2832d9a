"""CMA-ES with constraints (``constraints="al"``, pycma's augmented Lagrangian): a known
constrained optimum, the engine keeps the caller's score as the result, repeatability, and a
broken-off run resumed exactly."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fastbowl.errors import InputError
from fastbowl.optimise import minimize
from fastbowl.optimise.cmaes import AL_CONSTRAINTS, AL_OBJECTIVE
from optimise_testfuns import Breaks

BOUNDS = [(-2.0, 2.0)] * 3


def disk(x):
    """max x0 + x1 + x2 on the unit ball: optimum 1/sqrt(3) each, -sqrt(3); score penalised."""
    g = float(np.sum(x ** 2) - 1.0)
    obj = -float(np.sum(x))
    return obj + 10.0 * max(0.0, g), {AL_OBJECTIVE: obj, AL_CONSTRAINTS: [g]}



def test_al_finds_the_constrained_optimum():
    r = minimize(disk, BOUNDS, method="cmaes", seed=0, max_evaluations=2000, workers=1,
                 constraints="al")
    assert r.fun == pytest.approx(-math.sqrt(3), abs=1e-4)
    assert np.allclose(r.x, 1 / math.sqrt(3), atol=1e-2)
    assert r.components[AL_CONSTRAINTS][0] <= 1e-3


def test_al_repeats_with_its_seed_and_differs_from_the_penalised_ranking():
    a = minimize(disk, BOUNDS, method="cmaes", seed=4, max_evaluations=300, workers=1, constraints="al")
    b = minimize(disk, BOUNDS, method="cmaes", seed=4, max_evaluations=300, workers=1, constraints="al")
    c = minimize(disk, BOUNDS, method="cmaes", seed=4, max_evaluations=300, workers=1)
    assert np.array_equal(a.x, b.x) and a.history == b.history
    assert not np.array_equal(a.x, c.x)


def test_al_broken_off_then_resumed(tmp_path):
    run = tmp_path / "run.sqlite"
    kw = dict(method="cmaes", seed=2, max_evaluations=400, workers=1, constraints="al", popsize=8)
    with pytest.raises(KeyboardInterrupt):
        minimize(Breaks(disk, 131), BOUNDS, checkpoint=run, **kw)
    resumed = minimize(disk, BOUNDS, checkpoint=run, resume=True, **kw)
    whole = minimize(disk, BOUNDS, **kw)
    assert np.array_equal(resumed.x, whole.x) and resumed.fun == whole.fun
    assert resumed.history == whole.history and resumed.nfev == whole.nfev


def test_al_points_without_components_rank_last_not_crash():
    def some_fail(x):
        if x[0] > 1.5:
            return float("nan")
        return disk(x)

    r = minimize(some_fail, BOUNDS, method="cmaes", seed=1, max_evaluations=300, workers=1,
                 constraints="al")
    assert math.isfinite(r.fun)


def test_unknown_constraint_handler_is_refused():
    with pytest.raises(InputError, match="constraints"):
        minimize(disk, BOUNDS, method="cmaes", seed=0, max_evaluations=10, workers=1,
                 constraints="repair")


def test_al_writes_no_files(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)   # pycma's AL logs to ./outcmaes/ unless told not to
    minimize(disk, BOUNDS, method="cmaes", seed=0, max_evaluations=200, workers=1, constraints="al")
    assert list(tmp_path.iterdir()) == []
