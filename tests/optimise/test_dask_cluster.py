"""A real Dask cluster on loopback — one ``dask scheduler`` and two ``dask worker`` processes —
scores the batches, and every method gives exactly the result of the local run with the same seed."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from dask_cluster import local_cluster
from fastbowl.optimise import minimize
from optimise_testfuns import Rastrigin

# Short SA runs on purpose: the "too few temperature stages" warning is expected here.
pytestmark = [pytest.mark.timeout(300), pytest.mark.filterwarnings("ignore:max_evaluations=.*temperature stages:RuntimeWarning")]  # a hung subprocess must not hang the suite

HERE = Path(__file__).resolve().parent


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")]))
    with local_cluster(tmp_path_factory.mktemp("dask"), env=env) as address:
        yield address


@pytest.mark.parametrize(
    "case",
    [
        dict(method="ga", seed=21, max_evaluations=600, population=30),
        dict(method="sa", seed=22, max_evaluations=600, n_t=2, parallel_trials=4),
        dict(method="cmaes", seed=23, max_evaluations=300, popsize=10),
    ],
    ids=lambda c: c["method"],
)
def test_cluster_equals_local(scheduler, case):
    f = Rastrigin(4)
    local = minimize(f, f.bounds, workers=2, **case)
    cluster = minimize(f, f.bounds, scheduler=scheduler, **case)
    assert np.array_equal(local.x, cluster.x)
    assert local.fun == cluster.fun and local.nfev == cluster.nfev == case["max_evaluations"]
    assert local.history == cluster.history
