"""Evaluate a fixed list of points — a sample or a set of finite-difference steps — in this
process, local worker processes or on a Dask cluster, checkpointed so a killed run resumes.

The points are drawn before any is evaluated (from the study's seed), so the result does not
depend on where, in what order or in how many sessions they were scored. The checkpoint is a
``fastbowl.optimise`` run file (SQLite, docs/optimise.md): every evaluation with its outputs,
committed a chunk at a time; a resumed run checks that it is the same study (name, seed, the
points' fingerprint) and scores only the points not yet committed.
"""

from __future__ import annotations

import hashlib
import json
import sys
import time

import numpy as np

from fastbowl.errors import InputError

CHUNK = 32


def fingerprint(X: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(X, dtype=float).tobytes()).hexdigest()


def evaluate_points(fun, X, *, study: dict, workers=None, scheduler=None, checkpoint=None,
                    resume=False, progress=None) -> list[dict]:
    """``fun(x) -> (score, outputs)`` at each row of X; returns the outputs (dicts) in row
    order. ``study``: what identifies the run in its checkpoint (name, seed, ...)."""
    from fastbowl.optimise.evaluate import make_evaluator
    from fastbowl.optimise.store import RunStore

    X = np.atleast_2d(np.asarray(X, dtype=float))
    n = X.shape[0]
    ident = {"kind": "sample", **study, "n_points": int(n), "points": fingerprint(X)}
    out: list[dict] = []
    store = None
    if checkpoint is not None:
        if resume:
            store = RunStore.open(checkpoint)
            if store.problem != json.loads(json.dumps(ident, sort_keys=True)):
                raise InputError(str(checkpoint), "problem",
                                 "the checkpoint belongs to another study (name, seed or points differ)")
            rows = store.con.execute("SELECT components FROM evaluations ORDER BY id").fetchall()
            out = [json.loads(r[0]) for r in rows]
        else:
            store = RunStore.create(checkpoint, ident)
    elif resume:
        raise InputError(None, "resume", "needs a checkpoint file")
    if progress is None:
        progress = sys.stderr.isatty()
    evaluator = make_evaluator(fun, workers, scheduler)
    t0 = time.perf_counter()
    try:
        while len(out) < n:
            i0 = len(out)
            chunk = X[i0:i0 + max(CHUNK, 2 * getattr(evaluator, "workers", 1))]
            scores = evaluator(chunk)
            for k, (score, comps) in enumerate(scores):
                comps = dict(comps or {})
                out.append(comps)
                if store is not None:
                    store.add_evaluation(i0 + k + 1, 0, chunk[k], score, comps)
            if store is not None:
                store.commit(len(out), {"done": len(out)},
                             {"nfev": len(out), "best": None, "message": "sampling"})
            if progress:
                el = time.perf_counter() - t0
                print(f"\r  {len(out)}/{n} runs, {el:.0f} s", end="", file=sys.stderr, flush=True)
        if progress:
            print(file=sys.stderr)
    finally:
        evaluator.close()
        if store is not None:
            store.close()
    return out

