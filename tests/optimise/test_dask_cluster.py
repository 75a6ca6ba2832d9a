"""A real Dask cluster on loopback — one ``dask scheduler`` and two ``dask worker`` processes —
scores the batches, and every method gives exactly the result of the local run with the same seed."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from fastbowl.optimise import minimize
from optimise_testfuns import Rastrigin

# Short SA runs on purpose: the "too few temperature stages" warning is expected here.
pytestmark = [pytest.mark.timeout(300), pytest.mark.filterwarnings("ignore:max_evaluations=.*temperature stages:RuntimeWarning")]  # a hung subprocess must not hang the suite

HERE = Path(__file__).resolve().parent
BIN = Path(sys.executable).parent


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory):
    if not (BIN / "dask").exists():
        pytest.skip("the venv has no dask executable")
    tmp = tmp_path_factory.mktemp("dask")
    sched_file = tmp / "scheduler.json"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")]))
    procs = []

    def spawn(args):
        log = open(tmp / f"{args[0]}-{len(procs)}.log", "wb")
        procs.append(subprocess.Popen([str(BIN / "dask"), *args], stdout=log, stderr=subprocess.STDOUT, env=env, cwd=tmp))

    try:
        spawn(["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
               "--scheduler-file", str(sched_file)])
        t_end = time.monotonic() + 60
        while not sched_file.exists() or not sched_file.read_text().strip():
            assert procs[0].poll() is None and time.monotonic() < t_end, "dask scheduler did not start"
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        for i in range(2):
            spawn(["worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard", "--host", "127.0.0.1",
                   "--memory-limit", "0", "--local-directory", str(tmp / f"w{i}"), "--name", f"w{i}"])
        from distributed import Client

        with Client(address, timeout=30) as client:
            client.wait_for_workers(2, timeout=60)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait(5)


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
