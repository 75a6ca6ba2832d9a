"""Checkpoints: a run of another problem, a damaged file, a missing one or an existing one is a clear
InputError — a resumed run never silently starts over."""

from __future__ import annotations

import sqlite3

import numpy as np
import pytest

from fastbowl.errors import InputError
from fastbowl.optimise import minimize

# Short SA runs on purpose: the "too few temperature stages" warning is expected here.
pytestmark = pytest.mark.filterwarnings("ignore:max_evaluations=.*temperature stages:RuntimeWarning")


def _sphere(x):
    return float(np.sum((x - 0.3) ** 2))


BOUNDS = [(-1.0, 1.0)] * 3
KW = dict(method="sa", seed=0, max_evaluations=300, workers=1, n_t=2)


@pytest.fixture
def run(tmp_path):
    path = tmp_path / "run.sqlite"
    minimize(_sphere, BOUNDS, checkpoint=path, **KW)
    return path


@pytest.mark.parametrize(
    "change, field",
    [
        (dict(bounds=[(-1.0, 1.0)] * 4), "n"),
        (dict(bounds=[(-1.0, 1.0), (-1.0, 1.0), (-1.0, 2.0)]), "high"),
        (dict(method="ga"), "method"),
        (dict(seed=1), "seed"),
        (dict(n_t=3), "options"),
    ],
)
def test_resume_refuses_another_problem(run, change, field):
    args = dict(KW, bounds=BOUNDS, max_evaluations=600)
    args.update(change)
    if args["method"] != "sa":
        args.pop("n_t")
    with pytest.raises(InputError) as exc:
        minimize(_sphere, checkpoint=run, resume=True, **args)
    assert exc.value.field == field and "another problem" in exc.value.reason


def test_resume_of_a_missing_file_never_starts_over(tmp_path):
    with pytest.raises(InputError, match="not found"):
        minimize(_sphere, BOUNDS, checkpoint=tmp_path / "nope.sqlite", resume=True, **KW)
    assert not (tmp_path / "nope.sqlite").exists()


def test_an_existing_run_is_not_overwritten(run):
    with pytest.raises(InputError, match="exists"):
        minimize(_sphere, BOUNDS, checkpoint=run, **KW)


def test_garbage_file(tmp_path):
    path = tmp_path / "run.sqlite"
    path.write_bytes(b"this is not a database" * 100)
    with pytest.raises(InputError, match="not a readable fastbowl run file"):
        minimize(_sphere, BOUNDS, checkpoint=path, resume=True, **KW)


def test_truncated_file(run):
    data = run.read_bytes()
    run.write_bytes(data[: len(data) // 3])
    with pytest.raises(InputError):
        minimize(_sphere, BOUNDS, checkpoint=run, resume=True, **dict(KW, max_evaluations=600))


def test_damaged_state(run):
    con = sqlite3.connect(run)
    con.execute("UPDATE state SET blob = ?", (b"\x80\x05garbage",))
    con.commit()
    con.close()
    with pytest.raises(InputError, match="state.*corrupted|corrupted"):
        minimize(_sphere, BOUNDS, checkpoint=run, resume=True, **dict(KW, max_evaluations=600))


def test_state_not_matching_evaluations(run):
    con = sqlite3.connect(run)
    con.execute("DELETE FROM evaluations WHERE id > 100")
    con.commit()
    con.close()
    with pytest.raises(InputError, match="inconsistent"):
        minimize(_sphere, BOUNDS, checkpoint=run, resume=True, **dict(KW, max_evaluations=600))


def test_a_sqlite_file_of_something_else(tmp_path):
    path = tmp_path / "other.sqlite"
    con = sqlite3.connect(path)
    con.execute("CREATE TABLE t (a)")
    con.commit()
    con.close()
    with pytest.raises(InputError, match="not a readable fastbowl run file"):
        minimize(_sphere, BOUNDS, checkpoint=path, resume=True, **KW)
