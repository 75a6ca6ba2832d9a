"""A SIGKILLed `fastbowl optimise` resumes from its checkpoint to the uninterrupted result."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time

import pytest

from fastbowl.cli import main

pytestmark = pytest.mark.timeout(900)

ARGS = ["technique", "--method", "cmaes", "--evaluations", "136", "--seed", "5", "--workers", "1"]


def _steps(path) -> int:
    try:
        con = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=1.0)
        try:
            return con.execute("SELECT count(*) FROM steps").fetchone()[0]
        finally:
            con.close()
    except sqlite3.Error:
        return 0


def test_sigkilled_study_resumes_to_the_uninterrupted_result(tmp_path):
    ck = tmp_path / "run.sqlite"
    killed = tmp_path / "killed"
    p = subprocess.Popen([sys.executable, "-m", "fastbowl.cli", "optimise", *ARGS, "--out", str(killed),
                          "--checkpoint", str(ck)], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 600
    while _steps(ck) < 3 and p.poll() is None and time.monotonic() < deadline:
        time.sleep(0.2)
    assert p.poll() is None, "the study finished before it could be killed: raise --evaluations"
    os.kill(p.pid, signal.SIGKILL)
    p.wait()
    assert p.returncode == -signal.SIGKILL
    assert 3 <= _steps(ck) < 8       # 8 generations of 17 make the whole run
    assert not killed.exists()       # nothing written before the study finished
    assert main(["optimise", *ARGS, "--out", str(killed), "--checkpoint", str(ck), "--resume"]) == 0
    whole = tmp_path / "whole"
    assert main(["optimise", *ARGS, "--out", str(whole)]) == 0
    a = json.loads((killed / "study.json").read_text())
    b = json.loads((whole / "study.json").read_text())
    assert a["x"] == b["x"]
    assert a["optimised_ball_speed_mps"] == b["optimised_ball_speed_mps"]
    assert a["evaluations"] == b["evaluations"] == 136
    assert a["search"]["history"] == b["search"]["history"]
    assert (killed / "bowler.toml").read_text().replace(str(killed), "") == \
        (whole / "bowler.toml").read_text().replace(str(whole), "")
