"""The run store: one SQLite file per run holding every evaluation and the latest state.

Tables
------
``meta(key, value)``
    ``format`` (store version), ``problem`` (JSON: method, seed, options, n, bounds), ``created``,
    ``status`` (JSON: nfev, best score, message — as of the last commit).
``evaluations(id, step, x, score, components)``
    every call of ``fun``: ``x`` a JSON list in parameter units, ``score`` (+inf = penalised),
    ``components`` JSON or NULL. ``id`` counts evaluations from 1 (= the running ``nfev``).
``steps(step, nfev, best, elapsed_s, summary)``
    one row per generation / SA step adjustment: best score so far after ``nfev`` evaluations.
``state(id = 1, nfev, blob)``
    the pickled engine and optimiser state (random generator included) after the last commit.

Evaluations, step rows and the state of one step are committed in a single transaction, so after
a crash the file holds a consistent prefix of the run: ``resume`` continues from it and re-runs
only the evaluations that were never committed.
"""

from __future__ import annotations

import json
import math
import pickle
import sqlite3
import time
from pathlib import Path
from typing import Any

import numpy as np

from fastbowl.errors import InputError

FORMAT = "fastbowl-optimise-1"

_SCHEMA = """
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE evaluations (id INTEGER PRIMARY KEY, step INTEGER NOT NULL, x TEXT NOT NULL,
                          score REAL NOT NULL, components TEXT);
CREATE TABLE steps (step INTEGER PRIMARY KEY, nfev INTEGER NOT NULL, best REAL NOT NULL,
                    elapsed_s REAL NOT NULL, summary TEXT);
CREATE TABLE state (id INTEGER PRIMARY KEY CHECK (id = 1), nfev INTEGER NOT NULL, blob BLOB NOT NULL);
"""


def _connect(path: Path) -> sqlite3.Connection:
    con = sqlite3.connect(path, isolation_level=None)  # explicit BEGIN/COMMIT below
    con.execute("PRAGMA journal_mode=WAL")
    # NORMAL in WAL mode: a commit survives a killed process (not necessarily a power cut).
    con.execute("PRAGMA synchronous=NORMAL")
    return con


class RunStore:
    """An open run file. Use ``create`` for a new run, ``open`` to resume or read one."""

    def __init__(self, path: Path, con: sqlite3.Connection, readonly: bool = False):
        self.path = path
        self.readonly = readonly
        self.con = con
        self._evals: list[tuple] = []
        self._steps: list[tuple] = []

    @classmethod
    def create(cls, path, problem: dict) -> "RunStore":
        path = Path(path)
        if path.exists():
            raise InputError(str(path), None, "checkpoint exists; pass resume=True to continue it, or remove it")
        path.parent.mkdir(parents=True, exist_ok=True)
        con = _connect(path)
        con.executescript(_SCHEMA)
        con.execute("BEGIN")
        con.executemany(
            "INSERT INTO meta VALUES (?, ?)",
            [("format", FORMAT), ("problem", json.dumps(problem, sort_keys=True)), ("created", repr(time.time()))],
        )
        con.execute("COMMIT")
        return cls(path, con)

    @classmethod
    def open(cls, path, readonly: bool = False) -> "RunStore":
        path = Path(path)
        if not path.is_file():
            raise InputError(str(path), None, "checkpoint not found (a resumed run never starts over)")
        try:
            if readonly:
                con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
            else:
                con = _connect(path)
            meta = dict(con.execute("SELECT key, value FROM meta"))
            con.execute("SELECT count(*) FROM evaluations").fetchone()
            con.execute("SELECT count(*) FROM steps").fetchone()
        except sqlite3.DatabaseError as exc:
            raise InputError(str(path), None, f"not a readable fastbowl run file ({exc})") from None
        if meta.get("format") != FORMAT:
            raise InputError(str(path), "format", f"expected {FORMAT!r}, got {meta.get('format')!r}")
        store = cls(path, con, readonly)
        try:
            store.problem = json.loads(meta["problem"])
        except (KeyError, ValueError) as exc:
            raise InputError(str(path), "problem", f"missing or corrupted ({exc})") from None
        return store

    # -- writing ---------------------------------------------------------------------------------
    def add_evaluation(self, nfev: int, step: int, x, score: float, components: dict | None):
        comps = None if components is None else json.dumps(components, allow_nan=True)
        self._evals.append((nfev, step, json.dumps(np.asarray(x, dtype=float).tolist()), float(score), comps))

    def add_step(self, step: int, nfev: int, best: float, elapsed: float, summary: dict):
        self._steps.append((step, nfev, float(best), float(elapsed), json.dumps(summary, default=float)))

    def commit(self, nfev: int, state: dict[str, Any], status: dict[str, Any] | None = None):
        """Write the buffered evaluations and steps, the state and a readable ``status`` (JSON in
        ``meta``, for ``fastbowl history``) in one transaction."""
        blob = pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)
        con = self.con
        con.execute("BEGIN IMMEDIATE")
        try:
            con.executemany("INSERT INTO evaluations VALUES (?, ?, ?, ?, ?)", self._evals)
            con.executemany("INSERT INTO steps VALUES (?, ?, ?, ?, ?)", self._steps)
            con.execute("INSERT OR REPLACE INTO state VALUES (1, ?, ?)", (nfev, blob))
            if status is not None:
                con.execute("INSERT OR REPLACE INTO meta VALUES ('status', ?)", (json.dumps(status),))
            con.execute("COMMIT")
        except BaseException:
            con.execute("ROLLBACK")
            raise
        self._evals.clear()
        self._steps.clear()

    # -- reading ---------------------------------------------------------------------------------
    def load_state(self) -> dict[str, Any] | None:
        row = self.con.execute("SELECT nfev, blob FROM state WHERE id = 1").fetchone()
        if row is None:
            return None
        try:
            state = pickle.loads(row[1])
        except Exception as exc:  # any unpickling failure means a damaged file
            raise InputError(str(self.path), "state", f"corrupted ({type(exc).__name__}: {exc})") from None
        n_rows = self.con.execute("SELECT count(*) FROM evaluations").fetchone()[0]
        if not isinstance(state, dict) or state.get("nfev") != row[0] or n_rows != row[0]:
            raise InputError(str(self.path), "state", "inconsistent with the stored evaluations (corrupted)")
        return state

    def status(self) -> dict[str, Any]:
        row = self.con.execute("SELECT value FROM meta WHERE key = 'status'").fetchone()
        return {} if row is None else json.loads(row[0])

    def steps(self) -> list[tuple]:
        return self.con.execute("SELECT step, nfev, best, elapsed_s, summary FROM steps ORDER BY step").fetchall()

    def best_evaluation(self):
        return self.con.execute(
            "SELECT id, x, score, components FROM evaluations ORDER BY score ASC, id ASC LIMIT 1"
        ).fetchone()

    def count(self) -> int:
        return self.con.execute("SELECT count(*) FROM evaluations").fetchone()[0]

    def close(self):
        if not self.readonly:
            # Leave one self-contained file (no -wal/-shm beside it) once the writer is done.
            try:
                self.con.execute("PRAGMA journal_mode=DELETE")
            except sqlite3.DatabaseError:
                pass
        self.con.close()


def check_same_problem(path, stored: dict, wanted: dict):
    """Refuse to resume a run of another problem: name the first field that differs."""
    for key in ("method", "n", "low", "high", "seed", "options"):
        a, b = stored.get(key), wanted.get(key)
        if key in ("low", "high") and a is not None and b is not None:
            same = len(a) == len(b) and all(math.isclose(p, q, rel_tol=0, abs_tol=0) for p, q in zip(a, b))
        else:
            same = a == b
        if not same:
            raise InputError(str(path), key, f"checkpoint is of another problem: stored {a!r}, asked {b!r}")
