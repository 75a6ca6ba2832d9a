"""A real Dask cluster on loopback for the tests: one ``dask scheduler`` and one ``dask worker``
process per entry of ``workers`` (each entry: extra environment variables for that worker, or
None), all on 127.0.0.1, torn down on exit. Used by the optimiser's, matching's and the
portability tests."""

from __future__ import annotations

import contextlib
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

BIN = Path(sys.executable).parent


@contextlib.contextmanager
def local_cluster(tmp: Path, workers=(None, None), env: dict | None = None):
    """Start the cluster in folder ``tmp`` (logs, scheduler file, worker folders); yields the
    scheduler's address. ``env``: the environment of every process (default: this one's).
    Skips the test when the venv has no ``dask`` executable."""
    if not (BIN / "dask").exists():
        pytest.skip("the venv has no dask executable")
    base = dict(os.environ if env is None else env)
    sched_file = tmp / "scheduler.json"
    procs = []

    def spawn(args, extra=None):
        log = open(tmp / f"{args[0]}-{len(procs)}.log", "wb")
        procs.append(subprocess.Popen([str(BIN / "dask"), *args], stdout=log,
                                      stderr=subprocess.STDOUT, env={**base, **(extra or {})},
                                      cwd=tmp))

    try:
        spawn(["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
               "--scheduler-file", str(sched_file)])
        t_end = time.monotonic() + 60
        while not sched_file.exists() or not sched_file.read_text().strip():
            assert procs[0].poll() is None and time.monotonic() < t_end, "dask scheduler did not start"
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        for i, extra in enumerate(workers):
            spawn(["worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard", "--host",
                   "127.0.0.1", "--memory-limit", "0", "--local-directory", str(tmp / f"w{i}"),
                   "--name", f"w{i}"], extra)
        from distributed import Client

        with Client(address, timeout=30) as client:
            client.wait_for_workers(len(workers), timeout=60)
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
