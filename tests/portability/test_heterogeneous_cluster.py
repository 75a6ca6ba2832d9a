"""A real Dask cluster on loopback whose second worker's glibc runs without its FMA variants (as
on another machine): ``minimize(..., scheduler=...)`` refuses it, naming the worker; the same
cluster with both workers alike is accepted (tests/optimise/test_dask_cluster.py)."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from dask_cluster import local_cluster
from fastbowl.errors import InputError
from fastbowl.optimise import minimize

pytestmark = pytest.mark.timeout(300)

OTHER_LIBM = {"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-FMA,-AVX2"}


@pytest.fixture(scope="module")
def mixed_cluster(tmp_path_factory):
    code = "from fastbowl.provenance import libm_fingerprint as f; print(f())"
    fps = {subprocess.run([sys.executable, "-c", code], env={**os.environ, **e}, capture_output=True,
                          text=True, check=True).stdout for e in ({}, OTHER_LIBM)}
    if len(fps) != 2:
        pytest.skip("this libm has no CPU-dependent variants to tell apart")
    with local_cluster(tmp_path_factory.mktemp("mixed"), workers=(None, OTHER_LIBM)) as address:
        yield address


def test_a_worker_with_another_libm_variant_is_refused(mixed_cluster, monkeypatch):
    bounds = np.array([[-1.0, 1.0]] * 2)   # np.linalg.norm: a score the workers can import
    with pytest.raises(InputError, match=r"1 of 2 worker.*homogeneous"):
        minimize(np.linalg.norm, bounds, method="cmaes", seed=1, max_evaluations=20, scheduler=mixed_cluster)
    monkeypatch.setenv("FASTBOWL_HETEROGENEOUS_CLUSTER", "1")
    r = minimize(np.linalg.norm, bounds, method="cmaes", seed=1, max_evaluations=20, scheduler=mixed_cluster)
    assert r.nfev == 20
