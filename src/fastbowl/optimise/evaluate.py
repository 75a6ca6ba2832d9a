"""Scoring batches of points: in this process, in local worker processes, or on a Dask cluster.

Every evaluator returns the scores in the order of the points, so an optimiser's result never
depends on where or in what order the points were scored.

``fun`` returns a float, or ``(float, dict)`` with named score components (stored with the
evaluation). ``nan`` and ``inf`` — a failed simulation — become ``+inf``: a penalised point,
never a crash. An exception raised by ``fun`` is a bug, not a score: it propagates.
"""

from __future__ import annotations

import math
import os
import warnings
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Callable

import numpy as np

Score = tuple[float, "dict[str, Any] | None"]


def normalise(ret) -> Score:
    """``fun``'s return value as (score, components); non-finite scores become +inf."""
    comps = None
    if isinstance(ret, tuple):
        if len(ret) != 2 or not isinstance(ret[1], dict):
            raise TypeError(f"fun must return a float or (float, dict), got a tuple of {len(ret)}")
        ret, comps = ret
    try:
        if isinstance(ret, (str, bytes)):
            raise TypeError
        score = float(ret)
    except (TypeError, ValueError):
        raise TypeError(f"fun must return a float or (float, dict), got {type(ret).__name__}") from None
    if not math.isfinite(score):
        score = math.inf
    if comps is not None:
        comps = {str(k): _plain(v) for k, v in comps.items()}
    return score, comps


def _plain(v):
    if isinstance(v, (list, tuple, np.ndarray)):   # e.g. constraint values (CMA-ES "al")
        return [_plain(u) for u in list(v)]
    try:
        return float(v)
    except (TypeError, ValueError):
        return str(v)


def score_chunk(fun: Callable, xs: list) -> list[Score]:
    # A copy each: a fun that changes its argument in place must not change the stored point.
    return [normalise(fun(np.array(x, dtype=float))) for x in xs]


def default_workers() -> int:
    """All the cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


class SerialEvaluator:
    """Scores in the calling process."""

    kind = "serial"
    workers = 1

    def __init__(self, fun: Callable):
        self.fun = fun

    def __call__(self, X: np.ndarray) -> list[Score]:
        return score_chunk(self.fun, list(X))

    def close(self, force: bool = False):
        pass


# In a worker process: the score function, unpickled once by the pool's initializer.
_WORKER_FUN: Callable | None = None


def _init_worker(payload: bytes, parent: int):
    import signal

    import cloudpickle

    # Ctrl-C is the parent's to handle (it stops the pool); workers would only print tracebacks.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent(parent)
    global _WORKER_FUN
    _WORKER_FUN = cloudpickle.loads(payload)


def _die_with_parent(parent: int):
    """End this worker when the parent dies (SIGKILL leaves no chance to stop the pool): the
    kernel's parent-death signal on Linux, else a thread watching the parent's pid."""
    import signal

    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        PR_SET_PDEATHSIG = 1
        if libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0:
            if os.getppid() != parent:  # the parent died before the signal was armed
                os._exit(1)
            return
    except (OSError, AttributeError):
        pass
    import threading
    import time

    def watch():
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


def _worker_chunk(xs: list) -> list[Score]:
    return score_chunk(_WORKER_FUN, xs)


class ProcessEvaluator:
    """Scores on ``workers`` local processes; a batch of one is scored in this process.

    ``fun`` is sent with cloudpickle, so closures and lambdas work. The pool starts with the
    first batch of more than one point and uses the ``fork`` start method where available, so
    scripts need no ``if __name__ == "__main__"`` guard.
    """

    kind = "local"

    def __init__(self, fun: Callable, workers: int):
        self.fun = fun
        self.workers = int(workers)
        self._pool: ProcessPoolExecutor | None = None

    def _start(self):
        import multiprocessing

        import cloudpickle

        try:
            payload = cloudpickle.dumps(self.fun)
        except Exception as exc:  # e.g. a fun holding a lock or an open file
            warnings.warn(f"fun cannot be sent to worker processes ({exc}); scoring in this process",
                          RuntimeWarning, stacklevel=3)
            self.workers = 1
            return
        methods = multiprocessing.get_all_start_methods()
        ctx = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
        self._pool = ProcessPoolExecutor(self.workers, mp_context=ctx, initializer=_init_worker,
                                         initargs=(payload, os.getpid()))

    def __call__(self, X: np.ndarray) -> list[Score]:
        xs = list(X)
        if len(xs) <= 1 or self.workers <= 1:
            return score_chunk(self.fun, xs)
        if self._pool is None:
            self._start()
            if self._pool is None:
                return score_chunk(self.fun, xs)
        # A few chunks per worker: fewer round trips for cheap functions, still balanced.
        size = max(1, math.ceil(len(xs) / (4 * self.workers)))
        chunks = [xs[i : i + size] for i in range(0, len(xs), size)]
        out: list[Score] = []
        for part in self._pool.map(_worker_chunk, chunks):
            out.extend(part)
        return out

    def close(self, force: bool = False):
        """Stop the pool; ``force`` also terminates workers still busy (after Ctrl-C or an error)."""
        if self._pool is None:
            return
        procs = list(getattr(self._pool, "_processes", {}).values()) if force else []
        self._pool.shutdown(wait=not force, cancel_futures=True)
        for p in procs:
            p.terminate()
        for p in procs:
            p.join(5)
        self._pool = None


class DaskEvaluator:
    """Scores on a Dask distributed cluster at ``scheduler`` ("tcp://host:port")."""

    kind = "dask"

    def __init__(self, fun: Callable, scheduler: str, timeout: float = 20.0):
        from distributed import Client

        from fastbowl.errors import InputError

        self.fun = fun
        try:
            self.client = Client(scheduler, timeout=timeout, set_as_default=False)
        except (OSError, TimeoutError, ValueError, TypeError) as exc:
            raise InputError("fastbowl.optimise.minimize", "scheduler",
                             f"cannot connect to the Dask scheduler {scheduler!r} ({exc})") from None
        self.workers = max(1, sum(self.client.nthreads().values()))
        self._fun_future = None
        from fastbowl.provenance import check_homogeneous

        try:   # the same seed gives the same answer only on workers that compute alike
            check_homogeneous(self.client, f"--scheduler {scheduler}")
        except InputError:
            self.close()
            raise

    def __call__(self, X: np.ndarray) -> list[Score]:
        xs = list(X)
        size = max(1, math.ceil(len(xs) / (2 * self.workers)))
        chunks = [xs[i : i + size] for i in range(0, len(xs), size)]
        if self._fun_future is None:
            # Sent once to every worker, not with every task (fun may carry a whole model).
            self._fun_future = self.client.scatter(self.fun, broadcast=True, hash=False)
        # pure=False: two identical points are still two evaluations (nfev counts calls).
        futures = self.client.map(score_chunk, [self._fun_future] * len(chunks), chunks, pure=False)
        out: list[Score] = []
        for part in self.client.gather(futures):
            out.extend(part)
        return out

    def close(self, force: bool = False):
        if self.client is not None:
            self.client.close()
            self.client = None


def make_evaluator(fun: Callable, workers: int | None, scheduler: str | None, n_batch_hint: int = 2):
    """The evaluator for ``workers`` / ``scheduler`` (see ``minimize``)."""
    if scheduler is not None:
        return DaskEvaluator(fun, scheduler)
    if workers is None:
        workers = default_workers()
    if workers <= 1:
        return SerialEvaluator(fun)
    return ProcessEvaluator(fun, workers)
