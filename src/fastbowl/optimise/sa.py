"""Simulated annealing for continuous problems after Corana, Marchesi, Martini & Ridella (1987).

Corana A. et al. (1987) "Minimizing multimodal functions of continuous variables with the
'simulated annealing' algorithm", ACM Trans. Math. Softw. 13(3):262-280 — the method the thesis
used for the torque-generator fits and the parameter determination (thesis 3.7.1.1, 6.2.1.4).

The algorithm, in the unit cube [0, 1]^n:

* From the current point x, a trial point moves one coordinate h at a time, cyclically:
  ``x'_h = x_h + r * v_h`` with r uniform in [-1, 1] and v the step vector. A trial outside the
  box is drawn again (Corana's "return to step 1"); after 8 misses the coordinate is drawn
  uniformly on [0, 1] (what Goffe et al. 1994 do at once), so a trial can never loop.
* Metropolis test: accept if ``f' <= f``, else with probability ``exp(-(f' - f) / T)``.
* After ``n_s`` cycles through all coordinates (N_S = 20) every step length is adjusted from
  its acceptance ratio a_h = accepted_h / N_S so that about half of the moves are accepted:
  ``v_h *= 1 + c (a_h - 0.6) / 0.4`` if a_h > 0.6, ``v_h /= 1 + c (0.4 - a_h) / 0.4`` if
  a_h < 0.4, with c = 2 (Corana's c_u).
* After ``n_t`` step adjustments the temperature is reduced and the search restarts from the
  best point found. Two schedules (option ``schedule``):

  - ``"corana"``, Corana's fixed one: N_T = max(100, 5 n) step adjustments per temperature,
    ``T <- r_T T`` with r_T = 0.85, whatever the budget (a budget of 100 000 evaluations on 6
    parameters cools only 8 times, to 0.27 T0);
  - ``"budget"`` (the default when ``max_evaluations`` is given), fastbowl's: N_T = 5 and the
    cooling derived from the budget so that T falls geometrically from T0 to
    ``T_final * T0`` (T_final = 1e-8) by the end of it. At every stage end the next
    temperature is ``T * (T_final T0 / T) ** (1 / m)``, m the whole stages the evaluations left
    allow at the cost of the last stage (its N_T N_S n trials plus any wasted speculation), and
    the last whole stage runs at ``T_final * T0``. Recomputed from the evaluations actually spent,
    the schedule ends within the budget with speculation too, and a run resumed with a larger
    budget re-plans the rest of its cooling over it (one already at ``T_final * T0`` stays there).

  Without ``schedule``, Corana's is used when ``n_t`` or ``r_t`` is given (a fixed schedule) or
  there is no budget to plan for.
* Termination (Corana's rule): at the end of temperature stage k, stop if
  ``|f*_k - f*_(k-u)| <= eps`` for u = 1..N_eps and ``f*_k - f_opt <= eps`` (eps = 1e-6,
  N_eps = 4), where f*_k is the current score at the end of stage k.

Two choices Corana leaves to the user are made here: the initial temperature ``T0`` (the thesis,
after van Soest & Casius 2003, notes it needs tuning) defaults to the standard deviation of the
scores of a random sample of max(10, 2n) points, the best of which is the starting point (White
1984's rule; Goffe, Ferrier & Rogers 1994 likewise set T0 from the variation of f over the
box); and the initial step vector is ``v0 = 0.25`` (a quarter of the box) for every
coordinate, capped at 1 (the box width; a longer step only produces trials outside the box).

Parallel, deterministic: every trial's random numbers are a function of the seed and the trial's
index alone, never of the path, so the chain of accepted moves is defined without reference to
how it is evaluated. With ``parallel_trials = k > 1`` each batch is a speculation tree of k trial
points — the most probable continuations of the chain (branching on "accepted" / "rejected", with
the acceptance probabilities estimated from the current counts) — evaluated together; the chain
then follows the outcomes through the tree and the points off its path are wasted. The accepted
chain is therefore *identical* for any k under Corana's schedule; what differs is the number of
evaluations spent (the wasted ones count towards ``nfev`` and ``max_evaluations``) and, possibly,
the result: it is the best point *evaluated*, and a wasted speculative point can score better
than the chain's best (so with k > 1 the result is as good or better; for a given k it is
deterministic). Under the budget schedule the temperatures follow the evaluations spent, wasted
ones included, so the chain is the same for a given k, and for another k it takes the same
moves until its first cooling. Since Corana keeps the acceptance
ratio near 0.5, speculation gains roughly log2(k) + 1 chain steps per batch; SA is sequential at
heart. Speculation never crosses a step adjustment, where v changes. A batch cut short by the
budget is kept in the state and finished first when the run is resumed with a larger budget.
"""

from __future__ import annotations

import heapq
import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from fastbowl.errors import InputError
from fastbowl.optimise.base import Optimiser, rng_state, set_rng_state
from fastbowl.optimise.problem import SOURCE

_RETRIES = 8  # redraws of a trial that falls outside the box before drawing it uniformly

#: The budget schedule (fastbowl's): step adjustments per temperature stage, the final temperature
#: as a fraction of T0, and the fewest stages a budget should allow (below it: a warning).
BUDGET_N_T = 5
BUDGET_T_FINAL = 1e-8
BUDGET_MIN_STAGES = 10


@dataclass
class _Node:
    """One trial point of a speculation tree."""

    depth: int  # trials after the current one (0 = the next trial of the chain)
    point: np.ndarray  # shape (n,)
    h: int  # the coordinate it moves
    kids: list = field(default_factory=lambda: [None, None])  # node index if rejected / accepted


class SimulatedAnnealing(Optimiser):
    """Corana et al. (1987) simulated annealing; see the module docstring.

    Options (defaults from Corana et al. 1987 unless marked):

    ``schedule`` = None
        ``"budget"`` (fastbowl: cooling from T0 to ``T_final * T0`` within ``max_evaluations``)
        or ``"corana"`` (N_T, r_T fixed); None: ``"corana"`` if ``n_t`` or ``r_t`` is given or
        there is no budget, else ``"budget"``.
    ``T0``
        initial temperature, in score units; None: std of a random sample (White 1984).
    ``x0``
        start point in [0, 1]^n (``minimize`` converts it from parameter units); None: the best
        point of the T0 sample, or the centre of the box when ``T0`` is given.
    ``n_s`` = 20
        N_S, cycles through all coordinates between step adjustments.
    ``n_t`` = None
        N_T, step adjustments per temperature; None: max(100, 5 n) (Corana), 5 (budget).
    ``r_t`` = None
        temperature reduction factor r_T of Corana's schedule; None: 0.85. Not with ``"budget"``.
    ``T_final`` = 1e-8
        the budget schedule's final temperature as a fraction of T0 (fastbowl's choice).
    ``c`` = 2.0
        step-adjustment factor c_u, the same for every coordinate.
    ``eps`` = 1e-6, ``n_eps`` = 4
        termination tolerance (score units) and the number of stages compared.
    ``v0`` = 0.25
        initial step length in unit-cube units (fastbowl's choice).
    ``parallel_trials`` = 1
        trial points evaluated per batch (speculation tree size); 1 is Corana's serial chain.
    ``t0_samples`` = None
        size of the T0 sample; None: max(10, 2 n).
    """

    name = "sa"
    defaults = dict(
        schedule=None, T0=None, x0=None, n_s=20, n_t=None, r_t=None, c=2.0, eps=1e-6, n_eps=4, v0=0.25,
        parallel_trials=1, t0_samples=None, T_final=BUDGET_T_FINAL,
    )

    def __init__(self, n, seed, options=None):
        super().__init__(n, seed, options)
        o = self.options
        _positive_int(o, "n_s")
        _positive_int(o, "n_eps")
        _positive_int(o, "parallel_trials")
        if o["n_t"] is not None:
            _positive_int(o, "n_t")
        if o["t0_samples"] is not None:
            _positive_int(o, "t0_samples")
        if o["schedule"] not in (None, "budget", "corana"):
            raise InputError(SOURCE, "schedule", f"must be 'budget' or 'corana', got {o['schedule']!r}")
        if o["schedule"] == "budget" and o["r_t"] is not None:
            raise InputError(SOURCE, "r_t", "is Corana's fixed cooling factor; schedule='budget' derives the "
                             "cooling from max_evaluations (pass schedule='corana' to fix it)")
        if o["r_t"] is not None and not 0.0 < float(o["r_t"]) < 1.0:
            raise InputError(SOURCE, "r_t", f"must be in (0, 1), got {o['r_t']!r}")
        if not 0.0 < float(o["T_final"]) < 1.0:
            raise InputError(SOURCE, "T_final", f"must be in (0, 1), got {o['T_final']!r}")
        if not float(o["c"]) > 0.0:
            raise InputError(SOURCE, "c", f"must be > 0, got {o['c']!r}")
        if not float(o["eps"]) >= 0.0:
            raise InputError(SOURCE, "eps", f"must be >= 0, got {o['eps']!r}")
        if not 0.0 < float(o["v0"]) <= 1.0:
            raise InputError(SOURCE, "v0", f"must be in (0, 1], got {o['v0']!r}")
        if o["T0"] is not None and not (math.isfinite(float(o["T0"])) and float(o["T0"]) > 0.0):
            raise InputError(SOURCE, "T0", f"must be a finite number > 0, got {o['T0']!r}")
        self.n_s = int(o["n_s"])
        self.budget = None  # max_evaluations, told by check_budget (not part of the state)
        self.used = 0  # points scored in completed batches (the T0 sample and wasted ones included)
        self.T_first = math.nan  # T0 as used (given or derived)
        self.used_at_stage = 0  # self.used when the current temperature stage began
        self._set_schedule(o["schedule"] or ("corana" if o["n_t"] is not None or o["r_t"] is not None
                                             else "budget"))
        self.block = self.n_s * self.n  # trials between step adjustments
        # Only the T0 sample is a batch in the serial chain: not worth starting worker processes.
        self.parallel = int(o["parallel_trials"]) > 1
        # The key of every per-block random stream; drawn once so the seed fixes all of them.
        self.key = int(self.rng.integers(2**62))
        self.phase = "init"
        self.x = np.full(self.n, 0.5)
        self.f = math.inf
        self.xopt = self.x.copy()
        self.fopt = math.inf
        self.v = np.full(self.n, float(o["v0"]))
        self.T = float(o["T0"]) if o["T0"] is not None else math.nan
        self.j = 0  # trials of the chain so far
        self.t_block = 0  # trials in the current block
        self.blocks = 0  # step adjustments so far
        self.blocks_at_T = 0
        self.nacp = np.zeros(self.n, dtype=np.int64)  # acceptances per coordinate in this block
        self.fstar: list[float] = []  # f at the end of every temperature stage
        self.stages = 0
        self._draws_for = -1
        self._pending = None  # the batch being scored: init rows or speculation-tree nodes
        self._pending_points = None  # its points, shape (k, n)
        self._pending_f: list[float] = []

    # -- the per-block random numbers: a function of (key, block index) only ------------------
    def _draws(self):
        if self._draws_for != self.blocks:
            g = np.random.default_rng([self.key, self.blocks])
            self._u = g.random(self.block)  # Metropolis uniforms
            self._r = g.uniform(-1.0, 1.0, (self.block, _RETRIES))  # step fractions
            self._fallback = g.random(self.block)  # uniform coordinate after _RETRIES misses
            self._draws_for = self.blocks
        return self._u, self._r, self._fallback

    def _trial(self, base: np.ndarray, pos: int, h: int) -> np.ndarray:
        _, r, fallback = self._draws()
        xh, vh = float(base[h]), float(self.v[h])
        point = base.copy()
        point[h] = fallback[pos]
        for rr in r[pos].tolist():  # plain floats: this is the per-trial hot path
            cand = xh + rr * vh
            if 0.0 <= cand <= 1.0:
                point[h] = cand
                break
        return point

    def _p_accept(self, h: int) -> float:
        # Laplace estimate of this coordinate's acceptance ratio in the current block; it only
        # shapes the speculation tree (efficiency), never the chain.
        cycles = self.t_block // self.n
        return min(0.98, max(0.02, (self.nacp[h] + 1.0) / (cycles + 2.0)))

    def _set_schedule(self, schedule):
        o = self.options
        self.schedule = schedule
        if schedule == "corana":
            self.n_t = int(o["n_t"]) if o["n_t"] is not None else max(100, 5 * self.n)
            self.r_t = float(o["r_t"]) if o["r_t"] is not None else 0.85
        else:
            self.n_t = int(o["n_t"]) if o["n_t"] is not None else BUDGET_N_T
            self.r_t = math.nan  # derived at every stage end from the evaluations left

    def check_budget(self, budget):
        self.budget = budget
        if budget is None and self.schedule == "budget":
            if self.options["schedule"] == "budget":
                raise InputError(SOURCE, "max_evaluations", "schedule='budget' plans the cooling from "
                                 "max_evaluations: give one (or pass schedule='corana')")
            self._set_schedule("corana")  # no budget to plan for: Corana's schedule and stopping rule
        stage = self.n_t * self.block  # evaluations per temperature (serial chain)
        if budget is None:
            return
        if self.schedule == "corana" and budget < 10 * stage:
            warnings.warn(
                f"max_evaluations={budget} allows only {budget / stage:.1f} temperature stages of "
                f"N_T*N_S*n = {stage} evaluations; Corana's schedule cools by r_T={self.r_t} "
                "per stage and needs tens of them: pass a smaller n_t (or a larger budget)",
                RuntimeWarning, stacklevel=3)
        elif self.schedule == "budget" and budget < BUDGET_MIN_STAGES * stage:
            stages = max(1, budget // stage)
            warnings.warn(
                f"max_evaluations={budget} allows only {budget / stage:.1f} temperature stages of "
                f"N_T*N_S*n = {stage} evaluations; the budget schedule cools from T0 to T_final*T0 = "
                f"{self.options['T_final']:g}*T0 and would divide T by "
                f"{float(self.options['T_final']) ** (-1.0 / stages):.3g} per stage (at least "
                f"{BUDGET_MIN_STAGES} stages advised): give a larger budget",
                RuntimeWarning, stacklevel=3)

    # -- ask / tell --------------------------------------------------------------------------
    def ask(self, budget):
        if self.schedule == "budget" and self.budget is None:  # a budget run resumed without one
            raise InputError(SOURCE, "max_evaluations", "this run follows the budget schedule, planned from "
                             "max_evaluations: give one")
        if self._pending is None:
            if self.phase == "init":
                self._pending = self._pending_points = self._init_rows()
            else:
                self._pending = self._tree(int(self.options["parallel_trials"]))
                self._pending_points = np.array([nd.point for nd in self._pending])
            self._pending_f = []
        # A batch is built whole, whatever the budget, and may be scored in pieces (a budget cut,
        # then a resume with a larger one), so the run is the same as if it had been scored at once.
        start = len(self._pending_f)
        stop = len(self._pending_points) if budget is None else min(len(self._pending_points), start + budget)
        return self._pending_points[start:stop]

    def _init_rows(self) -> np.ndarray:
        rows = []
        if self.options["x0"] is not None:
            rows.append(np.asarray(self.options["x0"], dtype=float))
        if self.options["T0"] is None:
            m = self.options["t0_samples"] or max(10, 2 * self.n)
            rows.extend(self.rng.random((m, self.n)))
        elif not rows:
            rows.append(np.full(self.n, 0.5))
        return np.array(rows)

    def _tree(self, k: int) -> list[_Node]:
        """The k most probable next trials of the chain (k = 1: just the next trial)."""
        max_depth = self.block - self.t_block
        nodes: list[_Node] = []
        heap = [(-1.0, 0, -1, 0, self.x)]  # (-path probability, tie, parent, outcome, base point)
        tie = 1
        while heap and len(nodes) < k:
            negp, _, parent, outcome, base = heapq.heappop(heap)
            depth = 0 if parent < 0 else nodes[parent].depth + 1
            h = (self.j + depth) % self.n
            node = _Node(depth, self._trial(base, self.t_block + depth, h), h)
            nodes.append(node)
            if parent >= 0:
                nodes[parent].kids[outcome] = len(nodes) - 1
            if depth + 1 < max_depth and k > 1:
                pa = self._p_accept(h)
                heapq.heappush(heap, (negp * (1.0 - pa), tie, len(nodes) - 1, 0, base))
                heapq.heappush(heap, (negp * pa, tie + 1, len(nodes) - 1, 1, node.point))
                tie += 2
        return nodes

    def tell(self, u, f):
        self.step_closed = False
        self._pending_f.extend(np.asarray(f, dtype=float).tolist())
        if len(self._pending_f) < len(self._pending_points):
            return
        f = np.array(self._pending_f)
        nodes, points = self._pending, self._pending_points
        self.used += len(points)
        self._pending = self._pending_points = None
        self._pending_f = []
        if self.phase == "init":
            self._tell_init(points, f)
            return
        metropolis, _, _ = self._draws()
        i = 0
        while i is not None:
            node, fn = nodes[i], float(f[i])
            du = metropolis[self.t_block]
            accept = fn <= self.f or du < math.exp(-(fn - self.f) / self.T)
            if accept:
                self.x, self.f = node.point, fn
                self.nacp[node.h] += 1
                if fn < self.fopt:
                    self.xopt, self.fopt = node.point, fn
            self.j += 1
            self.t_block += 1
            i = node.kids[1 if accept else 0]
        if self.t_block == self.block:
            self._end_block()

    def _tell_init(self, u, f):
        x0_given = self.options["x0"] is not None
        if self.options["T0"] is None:
            sample = f[1:] if x0_given else f
            finite = sample[np.isfinite(sample)]
            sd = float(np.std(finite)) if finite.size >= 2 else 0.0
            self.T = sd if sd > 0.0 else 1.0
        self.T_first = self.T
        self.used_at_stage = self.used
        i = 0 if x0_given else int(np.argmin(f))  # argmin of all-inf picks the first
        self.x, self.f = u[i].copy(), float(f[i])
        self.xopt, self.fopt = self.x.copy(), self.f
        self.phase = "run"
        self.step_closed = True

    def _end_block(self):
        a = self.nacp / self.n_s
        c = float(self.options["c"])
        v = self.v.copy()
        up, down = a > 0.6, a < 0.4
        v[up] *= 1.0 + c * (a[up] - 0.6) / 0.4
        v[down] /= 1.0 + c * (0.4 - a[down]) / 0.4
        # Capped at the box width; floored so a step can always grow again from a plateau.
        self.v = np.clip(v, 1e-15, 1.0)
        self.nacp[:] = 0
        self.t_block = 0
        self.blocks += 1
        self.blocks_at_T += 1
        self.step_closed = True
        if self.blocks_at_T < self.n_t:
            return
        # End of a temperature stage: Corana's termination test, then cool and restart at x_opt.
        self.fstar.append(self.f)
        eps, n_eps = float(self.options["eps"]), int(self.options["n_eps"])
        if len(self.fstar) > n_eps:
            last = self.fstar[-1]
            flat = all(abs(last - self.fstar[-1 - q]) <= eps for q in range(1, n_eps + 1))
            if flat and last - self.fopt <= eps:
                self.stop_reason = "converged (Corana et al. 1987 termination rule)"
                return
        self.T = self._next_T()
        self.x, self.f = self.xopt.copy(), self.fopt
        self.blocks_at_T = 0
        self.stages += 1
        self.used_at_stage = self.used

    def _next_T(self) -> float:
        """The temperature of the next stage."""
        if self.schedule == "corana":
            return self.T * self.r_t
        # Geometric from the current T down to T_final * T0, spread over the stages the evaluations
        # left allow, so the last whole stage runs at T_final * T0; recomputed at every stage end
        # from the evaluations actually spent (speculation's wasted points, a budget extended by a
        # resume), so the schedule always ends within the budget.
        t_end = float(self.options["T_final"]) * self.T_first
        if self.T <= t_end:
            return self.T
        # A stage costs what the last one did: N_T * N_S * n trials, plus the wasted speculation.
        stages_left = (self.budget - self.used) // max(1, self.used - self.used_at_stage)
        if stages_left <= 1:
            return t_end
        return self.T * (t_end / self.T) ** (1.0 / stages_left)

    # -- checkpoint ----------------------------------------------------------------------------
    _FIELDS = ("key", "phase", "x", "f", "xopt", "fopt", "v", "T", "j", "t_block", "blocks",
               "blocks_at_T", "nacp", "fstar", "stages", "stop_reason", "_pending", "_pending_points",
               "_pending_f", "schedule", "used", "T_first", "used_at_stage")

    def get_state(self):
        state = {k: getattr(self, k) for k in self._FIELDS}
        state["rng"] = rng_state(self.rng)
        return state

    def set_state(self, state):
        # A run file written before the budget schedule existed holds a Corana run.
        state = {**_BEFORE_BUDGET_SCHEDULE, **state}
        for k in self._FIELDS:
            setattr(self, k, state[k])
        self._set_schedule(self.schedule)  # the run's own schedule, whatever the budget now
        set_rng_state(self.rng, state["rng"])
        self._draws_for = -1

    def summary(self):
        return {"T": self.T, "stage": self.stages, "step": float(np.mean(self.v))}


_BEFORE_BUDGET_SCHEDULE = {"schedule": "corana", "used": 0, "T_first": math.nan, "used_at_stage": 0}


def _positive_int(o, key):
    v = o[key]
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
        raise InputError(SOURCE, key, f"must be an integer >= 1, got {v!r}")
