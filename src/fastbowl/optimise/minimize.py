"""``minimize``: the engine that drives an optimiser, scores its batches, and checkpoints the run."""

from __future__ import annotations

import importlib
import math
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np

from fastbowl.errors import InputError
from fastbowl.optimise.evaluate import make_evaluator
from fastbowl.optimise.problem import SOURCE, check_budget, make_problem
from fastbowl.optimise.progress import Progress
from fastbowl.optimise.result import OptimizeResult

#: method name -> "module:class"
METHODS = {
    "sa": "fastbowl.optimise.sa:SimulatedAnnealing",
    "ga": "fastbowl.optimise.ga:GeneticAlgorithm",
    "cmaes": "fastbowl.optimise.cmaes:CMAES",
}

#: Between steps, commit at least this often (seconds) so a long step is not lost whole.
CHECKPOINT_SECONDS = 60.0

_DONE = ("converged", "stopped by callback")


def optimiser_class(method: str):
    if method not in METHODS:
        raise InputError(SOURCE, "method", f"unknown method {method!r} (choose from {', '.join(METHODS)})")
    module, cls = METHODS[method].split(":")
    return getattr(importlib.import_module(module), cls)


def minimize(
    fun: Callable[[np.ndarray], Any],
    bounds,
    method: str = "cmaes",
    seed: int = 0,
    max_evaluations: int | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    checkpoint: str | Path | None = None,
    resume: bool = False,
    callback: Callable[[OptimizeResult], Any] | None = None,
    progress: bool | None = None,
    **options,
) -> OptimizeResult:
    """Minimise ``fun`` over the box ``bounds``.

    Parameters
    ----------
    fun : callable
        ``fun(x) -> float`` or ``-> (float, dict)`` (named score components, stored in the
        checkpoint); x has shape (n,) in the units of ``bounds``. ``nan``/``inf`` mark a failed
        point, which is penalised (+inf), never a crash. Must be deterministic for results to
        repeat, and picklable by cloudpickle when run on processes or a cluster.
    bounds : sequence of (low, high), shape (n, 2)
        Finite, with low < high. Optimisers search the unit cube mapped onto this box.
    method : "cmaes", "ga" or "sa"
        CMA-ES (Hansen; the ``cma`` package), a Carroll-style genetic algorithm, or Corana et
        al. (1987) simulated annealing. See ``docs/optimise.md`` and each module.
    seed : int
        Seeds every random choice; the same seed gives the same x, fun and nfev, whatever
        ``workers`` or ``scheduler``.
    max_evaluations : int >= 1 or None
        Budget of calls of ``fun``, never exceeded; None leaves stopping to the method's rule.
    workers : int or None
        Local processes scoring each batch; None: all cores (but this process for serial SA,
        ``parallel_trials=1``, whose batches are single points); 1: this process only. Results
        do not depend on it.
    scheduler : str or None
        Address of a Dask distributed scheduler (``"tcp://host:port"``); overrides ``workers``.
    checkpoint : path or None
        SQLite run file: every evaluation and, after each generation/step, the state.
    resume : bool
        Continue the run in ``checkpoint`` exactly where its last commit left it. A finished
        run is returned as is (or extended, when stopped by a budget that is now larger).
    callback : callable or None
        ``callback(result_so_far)`` after each generation/step; returning True stops the run.
    progress : bool or None
        Show a progress bar; None: only when stderr is a terminal.
    **options
        Method options (see the method's class docstring); ``x0`` is given in bound units.

    Returns
    -------
    OptimizeResult
    """
    problem = make_problem(bounds)
    budget = check_budget(max_evaluations)
    cls = optimiser_class(method)
    if not callable(fun):
        raise InputError(SOURCE, "fun", "must be callable")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(SOURCE, "seed", f"must be an integer >= 0, got {seed!r}")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1):
        raise InputError(SOURCE, "workers", f"must be None or an integer >= 1, got {workers!r}")
    if scheduler is not None and not (isinstance(scheduler, str) and scheduler.strip()):
        raise InputError(SOURCE, "scheduler", f"must be an address like 'tcp://host:8786', got {scheduler!r}")
    if resume and checkpoint is None:
        raise InputError(SOURCE, "resume", "needs a checkpoint file")
    unit_options = dict(options)
    if options.get("x0") is not None:
        unit_options["x0"] = _x0_to_unit(problem, options["x0"])
    opt = cls(problem.n, int(seed), unit_options)
    opt.check_budget(budget)
    ident = {"method": method, "seed": int(seed), "options": _jsonable(options), **problem.fingerprint()}

    # Connect to a cluster before touching the checkpoint, so a bad address leaves no file behind.
    # workers=None means "all cores" only where batches are parallel (not serial SA); a local
    # pool starts with the first batch of more than one point.
    evaluator = make_evaluator(fun, workers if (workers is not None or opt.parallel) else 1, scheduler)
    try:
        return _run(fun, problem, budget, method, seed, opt, ident, evaluator, checkpoint, resume, callback,
                    progress)
    except BaseException:
        # Ctrl-C or a failing fun: the last commit stands (resumable); stop the workers now.
        evaluator.close(force=True)
        raise
    finally:
        evaluator.close()


def _run(fun, problem, budget, method, seed, opt, ident, evaluator, checkpoint, resume, callback, progress):
    state = {"nfev": 0, "step": 0, "best_x": None, "best_f": math.inf, "best_components": None,
             "history": [], "history_nfev": [], "elapsed": 0.0, "message": None, "success": False}
    store = None
    if checkpoint is not None:
        from fastbowl.optimise import store as run_store

        if resume:
            store = run_store.RunStore.open(checkpoint)
            try:
                run_store.check_same_problem(checkpoint, store.problem, ident)
                saved = store.load_state()
            except BaseException:
                store.close()
                raise
            if saved is not None:
                state = saved
                opt.set_state(state.pop("optimiser"))
        else:
            store = run_store.RunStore.create(checkpoint, ident)
    state.setdefault("best_x", None)

    def result() -> OptimizeResult:
        x = state["best_x"] if state["best_x"] is not None else problem.from_unit(np.full(problem.n, 0.5))
        return OptimizeResult(
            x=np.array(x, dtype=float), fun=float(state["best_f"]), nfev=state["nfev"], nit=state["step"],
            history=list(state["history"]), history_nfev=list(state["history_nfev"]),
            success=bool(state["success"]), message=state["message"] or "running", method=method,
            seed=int(seed), components=state["best_components"],
            checkpoint=None if checkpoint is None else str(checkpoint),
        )

    def commit():
        if store is not None:
            status = {"nfev": state["nfev"], "best": state["best_f"], "message": state["message"] or "running",
                      "success": state["success"], "elapsed_s": state["elapsed"]}
            store.commit(state["nfev"], {**state, "optimiser": opt.get_state()}, status)

    msg = state["message"] or ""
    finished = msg.startswith(_DONE) or (msg.startswith("max_evaluations") and (budget is None or budget <= state["nfev"]))
    if finished:
        if store is not None:
            store.close()
        return result()
    state["message"], state["success"] = None, False

    bar = Progress(budget, state["nfev"], method, progress)
    t_start, t_commit = time.perf_counter() - state["elapsed"], time.perf_counter()
    try:
        while True:
            if opt.stop_reason:
                state["message"], state["success"] = opt.stop_reason, True
                break
            left = None if budget is None else budget - state["nfev"]
            if left is not None and left <= 0:
                state["message"] = f"max_evaluations reached ({budget})"
                break
            u = opt.ask(left)
            if len(u) == 0:  # an optimiser with nothing more to try
                state["message"], state["success"] = "converged (no more points to try)", True
                break
            x = problem.from_unit(u)
            scored = evaluator(x)
            f = np.array([s for s, _ in scored], dtype=float)
            if opt.wants_components:
                opt.tell(u, f, [c for _, c in scored])
            else:
                opt.tell(u, f)
            _record(state, store, x, scored)
            bar.update(len(scored), state["best_f"], opt.summary)
            state["elapsed"] = time.perf_counter() - t_start
            if opt.step_closed:
                state["step"] += 1
                state["history"].append(state["best_f"])
                state["history_nfev"].append(state["nfev"])
                if store is not None:
                    store.add_step(state["step"], state["nfev"], state["best_f"], state["elapsed"], opt.summary())
                commit()
                t_commit = time.perf_counter()
                if callback is not None and callback(result()) is True:
                    state["message"] = "stopped by callback"
                    break
            elif store is not None and time.perf_counter() - t_commit > CHECKPOINT_SECONDS:
                commit()
                t_commit = time.perf_counter()
        state["elapsed"] = time.perf_counter() - t_start
        commit()
    finally:
        bar.close()
        if store is not None:
            store.close()
    return result()


def _record(state, store, x, scored):
    for xi, (score, comps) in zip(x, scored):
        state["nfev"] += 1
        if store is not None:
            store.add_evaluation(state["nfev"], state["step"] + 1, xi, score, comps)
        # Strictly better only: ties keep the earlier point, so the result is order-defined.
        if score < state["best_f"] or state["best_x"] is None:
            state["best_f"], state["best_x"], state["best_components"] = score, np.array(xi), comps


def _x0_to_unit(problem, x0):
    try:
        x0 = np.asarray(x0, dtype=float)
    except (TypeError, ValueError):
        raise InputError(SOURCE, "x0", "must be a vector of numbers") from None
    if x0.shape != (problem.n,):
        raise InputError(SOURCE, "x0", f"must have shape ({problem.n},), got {x0.shape}")
    if not np.all(np.isfinite(x0)) or np.any(x0 < problem.low) or np.any(x0 > problem.high):
        raise InputError(SOURCE, "x0", "must be finite and inside the bounds")
    return problem.to_unit(x0)


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in sorted(obj.items())}
    if isinstance(obj, (list, tuple, np.ndarray)):
        return [_jsonable(v) for v in list(obj)]
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.floating,)):
        return float(obj)
    if obj is None or isinstance(obj, (bool, int, float, str)):
        return obj
    return repr(obj)
