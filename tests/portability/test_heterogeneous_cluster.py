"""A real Dask cluster on loopback whose second worker's glibc runs without its FMA variants (as
on another machine): ``minimize(..., scheduler=...)`` refuses it, naming the worker; the same
cluster with both workers alike is accepted (tests/optimise/test_dask_cluster.py)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from fastbowl.errors import InputError
from fastbowl.optimise import minimize

pytestmark = pytest.mark.timeout(300)

BIN = Path(sys.executable).parent
OTHER_LIBM = {"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-FMA,-AVX2"}


@pytest.fixture(scope="module")
def mixed_cluster(tmp_path_factory):
    if not (BIN / "dask").exists():
        pytest.skip("the venv has no dask executable")
    code = "from fastbowl.provenance import libm_fingerprint as f; print(f())"
    fps = {subprocess.run([sys.executable, "-c", code], env={**os.environ, **e}, capture_output=True,
                          text=True, check=True).stdout for e in ({}, OTHER_LIBM)}
    if len(fps) != 2:
        pytest.skip("this libm has no CPU-dependent variants to tell apart")
    tmp = tmp_path_factory.mktemp("mixed")
    sched_file = tmp / "scheduler.json"
    procs = []

    def spawn(args, extra=None):
        log = open(tmp / f"{args[0]}-{len(procs)}.log", "wb")
        procs.append(subprocess.Popen([str(BIN / "dask"), *args], stdout=log, stderr=subprocess.STDOUT,
                                      env={**os.environ, **(extra or {})}, cwd=tmp))

    try:
        spawn(["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
               "--scheduler-file", str(sched_file)])
        t_end = time.monotonic() + 60
        while not sched_file.exists() or not sched_file.read_text().strip():
            assert procs[0].poll() is None and time.monotonic() < t_end, "dask scheduler did not start"
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        for i, extra in enumerate((None, OTHER_LIBM)):
            spawn(["worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard", "--host",
                   "127.0.0.1", "--memory-limit", "0", "--local-directory", str(tmp / f"w{i}"),
                   "--name", f"w{i}"], extra)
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


def test_a_worker_with_another_libm_variant_is_refused(mixed_cluster, monkeypatch):
    bounds = np.array([[-1.0, 1.0]] * 2)   # np.linalg.norm: a score the workers can import
    with pytest.raises(InputError, match=r"1 of 2 worker.*homogeneous"):
        minimize(np.linalg.norm, bounds, method="cmaes", seed=1, max_evaluations=20, scheduler=mixed_cluster)
    monkeypatch.setenv("FASTBOWL_HETEROGENEOUS_CLUSTER", "1")
    r = minimize(np.linalg.norm, bounds, method="cmaes", seed=1, max_evaluations=20, scheduler=mixed_cluster)
    assert r.nfev == 20
