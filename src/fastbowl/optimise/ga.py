"""A real-coded genetic algorithm in the spirit of Carroll's FORTRAN GA driver (Carroll 2001).

Carroll D.L. (2001) "FORTRAN genetic algorithm (GA) driver", version 1.7a (ga170.f) — the code
the thesis used for model evaluation, matching and the technique optimisations (thesis 8.3, 9.2).
Carroll's operators are kept; his binary coding is replaced by real genes in [0, 1]:

* **Tournament selection** of size 2 (Carroll ``itourny = 1``).
* **Uniform crossover** (``iunifrm = 1``): each gene of a pair of parents is swapped with
  probability ``p_cross`` = 0.5 (Carroll's ``pcross``).
* **Jump mutation**: a gene is redrawn uniformly on [0, 1] with probability ``p_jump`` =
  1 / population (Carroll's advice ``pmutate = 1/npopsiz``).
* **Creep mutation** (``icreep = 1``): a gene moves a little with probability ``p_creep`` =
  min(0.5, 15 / population) — Carroll's ``pcreep = (nchrome/nparam)/npopsiz`` for 15-bit
  parameters (his default ``nposibl = 32768``). Carroll creeps by one quantisation step; real
  genes creep by a normal step whose size is the population's spread (interquartile range) in that gene (fastbowl's
  choice: large while the population is diverse, fine as it converges, so the GA can refine).
* **Elitism** (``ielite = 1``): the best individual is carried into the next generation (and not
  scored again).
* **Micro-GA** (``micro = True``; Carroll ``microga = 1`` after Krishnakumar 1989): a population
  of 5, no mutation, and a restart — the best kept, the rest random — whenever the population has
  converged (fewer than 5 % of genes differ from the best by more than 1 % of their range;
  Carroll's test counts differing bits).

Each generation is one batch: its children are scored in parallel. The random generator is the
only source of randomness, so the same seed gives the same run.
"""

from __future__ import annotations

import numpy as np

from fastbowl.errors import InputError
from fastbowl.optimise.base import Optimiser, rng_state, set_rng_state
from fastbowl.optimise.problem import SOURCE

#: Carroll's ga.inp ``maxgen``: the generation limit when no evaluation budget is given.
DEFAULT_MAX_GENERATIONS = 200


class GeneticAlgorithm(Optimiser):
    """Carroll-style GA; see the module docstring.

    Options: ``population`` (None: 10 n, at least 20 and at most 200 — fastbowl's choice, tried on
    the test functions; Carroll's binary-coding rule would ask for more; 5 for the micro-GA), ``p_cross`` = 0.5,
    ``p_jump`` (None: 1/population), ``p_creep`` (None: min(0.5, 15/population)),
    ``elitism`` = True, ``micro`` = False, ``max_generations`` (None: no limit, or 200 when
    ``minimize`` has no ``max_evaluations``), ``x0`` (a start point placed in the first
    population, in [0, 1]^n; ``minimize`` converts it from parameter units).
    """

    name = "ga"
    defaults = dict(population=None, p_cross=0.5, p_jump=None, p_creep=None, elitism=True, micro=False,
                    max_generations=None, x0=None)

    def __init__(self, n, seed, options=None):
        super().__init__(n, seed, options)
        o = self.options
        micro = bool(o["micro"])
        pop = o["population"] if o["population"] is not None else (5 if micro else min(200, max(20, 10 * self.n)))
        if isinstance(pop, bool) or not isinstance(pop, (int, np.integer)) or pop < 2:
            raise InputError(SOURCE, "population", f"must be an integer >= 2, got {pop!r}")
        self.pop_size = int(pop)
        self.p_cross = _prob(o, "p_cross", o["p_cross"])
        self.p_jump = 0.0 if micro else _prob(o, "p_jump", o["p_jump"] if o["p_jump"] is not None else 1.0 / pop)
        self.p_creep = 0.0 if micro else _prob(
            o, "p_creep", o["p_creep"] if o["p_creep"] is not None else min(0.5, 15.0 / pop))
        mg = o["max_generations"]
        if mg is not None and (isinstance(mg, bool) or not isinstance(mg, (int, np.integer)) or mg < 1):
            raise InputError(SOURCE, "max_generations", f"must be an integer >= 1, got {mg!r}")
        self.micro = micro
        self.elitism = bool(o["elitism"])
        self.pop = np.empty((0, self.n))
        self.fit = np.empty(0)
        self.generation = 0
        self.restarts = 0
        self.restart_pending = False
        self.kids: np.ndarray | None = None  # the generation being scored, shape (k, n)
        self.kids_f: list[float] = []

    # -- ask / tell --------------------------------------------------------------------------
    def ask(self, budget):
        if self.kids is None:
            cap = self.options["max_generations"]
            if cap is None and budget is None:
                cap = DEFAULT_MAX_GENERATIONS
            if cap is not None and self.generation >= cap:
                self.stop_reason = f"converged (max_generations = {cap} reached)"
                return np.empty((0, self.n))
            if self.pop.shape[0] == 0:
                kids = self.rng.random((self.pop_size, self.n))
                if self.options["x0"] is not None:
                    kids[0] = np.asarray(self.options["x0"], dtype=float)
            elif self.restart_pending:
                kids = self.rng.random((self.pop_size - 1, self.n))
            else:
                kids = self._breed()
            self.kids, self.kids_f = kids, []
        # A generation may be scored in pieces (budget cut, checkpoint): hand out what is left.
        start = len(self.kids_f)
        stop = len(self.kids) if budget is None else min(len(self.kids), start + budget)
        return self.kids[start:stop]

    def _breed(self) -> np.ndarray:
        n_kids = self.pop_size - 1 if self.elitism else self.pop_size
        n_pairs = (n_kids + 1) // 2
        rng = self.rng
        # Tournaments of two: the better of two random individuals becomes a parent.
        a, b = rng.integers(self.pop_size, size=(2, 2 * n_pairs))
        parents = np.where(self.fit[a] <= self.fit[b], a, b).reshape(n_pairs, 2)
        mum, dad = self.pop[parents[:, 0]], self.pop[parents[:, 1]]
        swap = rng.random((n_pairs, self.n)) < self.p_cross
        kids = np.concatenate([np.where(swap, dad, mum), np.where(swap, mum, dad)])[:n_kids]
        # Jump mutation: a fresh uniform gene.
        jump = rng.random(kids.shape) < self.p_jump
        kids = np.where(jump, rng.random(kids.shape), kids)
        # Creep mutation: a small step scaled by the population's spread in that gene.
        # The interquartile range (as a normal sigma), not the std: jumped genes are outliers
        # that would otherwise keep the creep coarse after the population has converged.
        q75, q25 = np.percentile(self.pop, [75, 25], axis=0)
        spread = np.maximum((q75 - q25) / 1.349, 1e-12)
        creep = rng.random(kids.shape) < self.p_creep
        kids = np.where(creep, kids + spread * rng.standard_normal(kids.shape), kids)
        # A creep that leaves the box is reflected back in (then clipped, for huge steps).
        kids = np.abs(kids)
        kids = np.where(kids > 1.0, 2.0 - kids, kids)
        return np.clip(kids, 0.0, 1.0)

    def tell(self, u, f):
        self.step_closed = False
        self.kids_f.extend(float(v) for v in f)
        if len(self.kids_f) < len(self.kids):
            return
        kids, fit = self.kids, np.array(self.kids_f)
        self.kids, self.kids_f = None, []
        if self.pop.shape[0] > 0:
            keep = 1 if (self.elitism or self.restart_pending) else 0
            best = np.argsort(self.fit, kind="stable")[:keep]
            kids, fit = np.concatenate([self.pop[best], kids]), np.concatenate([self.fit[best], fit])
        self.pop, self.fit = kids, fit
        self.restart_pending = False
        self.generation += 1
        self.step_closed = True
        if self.micro and self._converged():
            self.restart_pending = True
            self.restarts += 1

    def _converged(self) -> bool:
        best = self.pop[int(np.argmin(self.fit))]
        return float(np.mean(np.abs(self.pop - best) > 0.01)) < 0.05

    # -- checkpoint ----------------------------------------------------------------------------
    _FIELDS = ("pop", "fit", "generation", "restarts", "restart_pending", "stop_reason", "kids", "kids_f")

    def get_state(self):
        return {**{k: getattr(self, k) for k in self._FIELDS}, "rng": rng_state(self.rng)}

    def set_state(self, state):
        for k in self._FIELDS:
            setattr(self, k, state[k])
        set_rng_state(self.rng, state["rng"])

    def summary(self):
        out = {"gen": self.generation}
        if self.micro:
            out["restarts"] = self.restarts
        return out


def _prob(o, key, v):
    try:
        p = float(v)
    except (TypeError, ValueError):
        p = float("nan")
    if not 0.0 <= p <= 1.0:
        raise InputError(SOURCE, key, f"must be a probability in [0, 1], got {v!r}")
    return p
