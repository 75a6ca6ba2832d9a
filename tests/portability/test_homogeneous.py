"""A cluster must compute alike: fastbowl refuses Dask workers whose libm (or libm variant, or
library versions) differ from the client's (docs/simulator.md "How far two installs may differ")."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from fastbowl.errors import InputError
from fastbowl.provenance import check_homogeneous, libm_fingerprint, numeric_identity


class FakeClient:
    def __init__(self, identities):
        self.identities = identities

    def run(self, fun):
        return {w: (fun() if ident is None else ident) for w, ident in self.identities.items()}


def _fingerprint_with(env: dict) -> str:
    code = "from fastbowl.provenance import libm_fingerprint; print(libm_fingerprint())"
    return subprocess.run([sys.executable, "-c", code], env={**os.environ, **env}, check=True,
                          capture_output=True, text=True).stdout.strip()


def test_same_workers_are_accepted():
    check_homogeneous(FakeClient({"tcp://a": None, "tcp://b": None}), "--scheduler x")


def test_a_worker_with_another_libm_is_refused(monkeypatch):
    other = ("0000000000000000",) + numeric_identity()[1:]
    client = FakeClient({"tcp://a": None, "tcp://b": other})
    with pytest.raises(InputError, match="1 of 2 worker.*homogeneous"):
        check_homogeneous(client, "--scheduler x")
    monkeypatch.setenv("FASTBOWL_HETEROGENEOUS_CLUSTER", "1")
    check_homogeneous(client, "--scheduler x")


def test_a_worker_with_other_versions_is_refused():
    ident = numeric_identity()
    other = ident[:1] + tuple((k, "0.0" if k == "numba" else v) for k, v in ident[1:])
    with pytest.raises(InputError, match="numba"):
        check_homogeneous(FakeClient({"tcp://a": other}), "--scheduler x")


def test_the_fingerprint_sees_glibcs_fma_variants():
    """Measured: glibc picks FMA variants of exp, sin, cos, pow, log, atan, tanh on a CPU with
    FMA; without them (GLIBC_TUNABLES) about 1 argument in 1,300 gives a result one ulp away, and
    the matched run's ball speed moves by 3.6e-7 (docs/simulator.md). The fingerprint is what
    tells two such processes apart."""
    flags = open("/proc/cpuinfo").read() if os.path.exists("/proc/cpuinfo") else ""
    if " fma " not in flags or "glibc" not in " ".join(os.confstr("CS_GNU_LIBC_VERSION").split()[:1]):
        pytest.skip("needs glibc on a CPU with FMA")
    here = libm_fingerprint()
    assert _fingerprint_with({}) == here            # stable from one process to the next
    assert _fingerprint_with({"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-FMA,-AVX2"}) != here
