"""Checkpoint and resume: a run killed with SIGKILL mid-way (or stopped with Ctrl-C) and resumed
gives exactly the x, fun, nfev and history of an uninterrupted run — and the same evaluation
table, row for row: no evaluation lost or repeated."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from fastbowl.optimise import minimize
from optimise_testfuns import SlowSphere

# Short SA runs on purpose: the "too few temperature stages" warning is expected here.
pytestmark = [pytest.mark.timeout(300), pytest.mark.filterwarnings("ignore:max_evaluations=.*temperature stages:RuntimeWarning")]  # a hung subprocess must not hang the suite

HERE = Path(__file__).resolve().parent
BOUNDS = [(-1.0, 1.0)] * 3
CASES = {
    "sa": dict(method="sa", seed=11, max_evaluations=2400, n_t=3),
    "ga": dict(method="ga", seed=12, max_evaluations=1200, population=20),
    "cmaes": dict(method="cmaes", seed=13, max_evaluations=1200, cma_options={"tolfun": 0, "tolx": 0, "tolfunhist": 0}),
}


def _start(path: Path, case: dict, workers: int, delay: float) -> subprocess.Popen:
    code = (
        "import sys; sys.path.insert(0, %r)\n"
        "from optimise_testfuns import SlowSphere\n"
        "from fastbowl.optimise import minimize\n"
        "minimize(SlowSphere(%r), %r, workers=%d, checkpoint=%r, **%r)\n"
    ) % (str(HERE), delay, BOUNDS, workers, str(path), case)
    # the child starts with Ctrl-C at its default action, as from a terminal: a disposition of
    # "ignore" is inherited through exec, and something earlier in a full test session can leave
    # SIGINT ignored in this process (seen on a fresh clone: the child then ran to the end, exit 0)
    return subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            preexec_fn=_default_sigint)


def _default_sigint():
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _committed_steps(path: Path) -> int:
    try:
        con = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=1.0)
        try:
            return con.execute("SELECT count(*) FROM steps").fetchone()[0]
        finally:
            con.close()
    except sqlite3.Error:
        return 0


def _wait_for_steps(proc, path, steps, timeout=60.0):
    t_end = time.monotonic() + timeout
    while _committed_steps(path) < steps:
        assert proc.poll() is None, proc.stderr.read().decode()
        assert time.monotonic() < t_end, "the child run made no progress"
        time.sleep(0.02)


def _table(path):
    con = sqlite3.connect(path)
    try:
        return con.execute("SELECT id, step, x, score FROM evaluations ORDER BY id").fetchall()
    finally:
        con.close()


def _same(a, b):
    assert np.array_equal(a.x, b.x) and a.fun == b.fun and a.nfev == b.nfev
    assert a.history == b.history and a.history_nfev == b.history_nfev


@pytest.mark.parametrize("method", sorted(CASES))
def test_sigkill_then_resume_is_exact(tmp_path, method):
    case = CASES[method]
    ref_path = tmp_path / "reference.sqlite"
    reference = minimize(SlowSphere(), BOUNDS, workers=1, checkpoint=ref_path, **case)

    path = tmp_path / "killed.sqlite"
    proc = _start(path, case, workers=1, delay=0.002)
    _wait_for_steps(proc, path, 5)
    proc.send_signal(signal.SIGKILL)
    proc.wait(30)
    assert proc.returncode == -signal.SIGKILL
    committed = len(_table(path))
    assert 0 < committed < reference.nfev  # killed mid-way

    resumed = minimize(SlowSphere(), BOUNDS, workers=1, checkpoint=path, resume=True, **case)
    _same(resumed, reference)
    assert _table(path) == _table(ref_path)  # every evaluation once, in order


def test_ctrl_c_stops_workers_and_leaves_a_resumable_run(tmp_path):
    case = CASES["ga"]
    path = tmp_path / "interrupted.sqlite"
    # 0.02 s a call: the whole child run takes ~12 s, so it cannot end before the interrupt
    proc = _start(path, case, workers=2, delay=0.02)
    _wait_for_steps(proc, path, 4)
    proc.send_signal(signal.SIGINT)
    sent = 1
    try:
        _, err = proc.communicate(timeout=3)
    except subprocess.TimeoutExpired:
        sent = 2
        # Python drops a KeyboardInterrupt raised inside a __del__ or callback ("Exception
        # ignored"); a user then presses Ctrl-C again. Seen once on a fresh clone.
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    assert proc.returncode != 0 and b"KeyboardInterrupt" in err, (
        proc.returncode, sent, signal.getsignal(signal.SIGINT), err.decode()[-2000:])
    # the parent's only, one per Ctrl-C at most: the workers ignore SIGINT
    assert err.count(b"Traceback") <= sent, (sent, err.decode()[-2000:])
    resumed = minimize(SlowSphere(), BOUNDS, workers=1, checkpoint=path, resume=True, **case)
    _same(resumed, minimize(SlowSphere(), BOUNDS, workers=1, **case))
    assert os.path.getsize(path) > 0


def _children(pid: int) -> list[int]:
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"  # a zombie has ended; only its parent's reaping is left


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
def test_sigkill_leaves_no_worker_processes(tmp_path):
    proc = _start(tmp_path / "run.sqlite", CASES["ga"], workers=2, delay=0.005)
    _wait_for_steps(proc, tmp_path / "run.sqlite", 2)
    workers = _children(proc.pid)
    assert len(workers) >= 2
    proc.send_signal(signal.SIGKILL)
    proc.wait(30)
    t_end = time.monotonic() + 20
    while any(_alive(w) for w in workers) and time.monotonic() < t_end:
        time.sleep(0.05)
    left = [w for w in workers if _alive(w)]
    for w in left:  # never leave them behind, even when the test fails
        os.kill(w, signal.SIGKILL)
    assert not left, "worker processes outlived their parent"
