"""Resume, in-process: a run broken off at any evaluation (here by an exception in fun), or stopped
by its budget and extended, continues exactly as the uninterrupted run — for every method and
variant (speculative SA, micro-GA, a CMA-ES generation cut in pieces)."""

from __future__ import annotations

import numpy as np
import pytest

from fastbowl.optimise import minimize
from optimise_testfuns import Breaks, Rastrigin

pytestmark = pytest.mark.filterwarnings("ignore:max_evaluations=.*temperature stages:RuntimeWarning")

F = Rastrigin(3)
CASES = {
    "sa": dict(method="sa", seed=1, n_t=2),
    "sa-speculative": dict(method="sa", seed=2, n_t=2, parallel_trials=5),
    "ga": dict(method="ga", seed=3, population=12),
    "micro-ga": dict(method="ga", seed=4, micro=True),
    "cmaes": dict(method="cmaes", seed=5, popsize=9),
}



def _same(a, b):
    assert np.array_equal(a.x, b.x) and a.fun == b.fun and a.nfev == b.nfev
    assert a.history == b.history and a.history_nfev == b.history_nfev and a.message == b.message


@pytest.mark.parametrize("name", sorted(CASES))
@pytest.mark.parametrize("at", [37, 401])
def test_broken_off_then_resumed(tmp_path, name, at):
    case = CASES[name]
    run = tmp_path / "run.sqlite"
    with pytest.raises(KeyboardInterrupt):
        minimize(Breaks(F, at), F.bounds, workers=1, max_evaluations=700, checkpoint=run, **case)
    resumed = minimize(F, F.bounds, workers=1, max_evaluations=700, checkpoint=run, resume=True, **case)
    _same(resumed, minimize(F, F.bounds, workers=1, max_evaluations=700, **case))


@pytest.mark.parametrize("name", sorted(CASES))
def test_budget_extended_by_resume(tmp_path, name):
    case = CASES[name]
    run = tmp_path / "run.sqlite"
    first = minimize(F, F.bounds, workers=1, max_evaluations=250, checkpoint=run, **case)
    assert first.nfev == 250
    longer = minimize(F, F.bounds, workers=1, max_evaluations=613, checkpoint=run, resume=True, **case)
    straight = minimize(F, F.bounds, workers=1, max_evaluations=613, **case)
    _same(longer, straight)
