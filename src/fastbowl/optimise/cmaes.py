"""CMA-ES (Hansen & Ostermeier 2001; Hansen 2016 tutorial) through the ``cma`` package (pycma).

pycma's defaults are kept — population size lambda = 4 + floor(3 ln n), mu = lambda/2 with
log-weights, the step-size and covariance learning rates of Hansen (2016) — and its termination
criteria (``tolfun`` = 1e-11, ``tolx`` = 1e-11, stagnation, conditioning, ...). fastbowl adds:

* the search space is the unit cube: the bounds [0, 1]^n go to pycma's ``BoundTransform``
  (a smooth, piecewise quadratic/linear map onto the box; Hansen 2009), so every asked point is
  feasible; the initial step size is ``sigma0`` = 0.25 (a quarter of the box) and the initial
  mean the box centre, or ``x0``;
* pycma's normal samples come from a numpy ``Generator`` seeded by ``seed`` (pycma's option
  ``randn``), never from numpy's global generator, so runs repeat and nothing global is touched;
* pycma's screen output and log files are off (it would otherwise write ``outcmaes/``);
* a generation may be scored in pieces (a budget cut, or a checkpoint between pieces): the
  asked population is held until every member is scored, then told at once, so a resumed run
  continues exactly.

Options: ``sigma0`` = 0.25, ``x0`` (None: the centre; in [0, 1]^n, ``minimize`` converts it),
``popsize`` (None: pycma's default), ``cma_options`` (a dict passed to pycma as is; e.g.
``{"CMA_diagonal": True}`` or ``{"tolfun": 1e-9}``), ``constraints`` (None, or ``"al"``).

**Constraints** (``constraints="al"``): pycma's augmented Lagrangian (``cma.ConstrainedFitnessAL``,
Atamna et al. 2017 / Dufosse & Hansen 2021, its defaults: the coefficients updated from the best
point of each generation). ``fun`` must then return ``(score, components)`` with
``components[AL_OBJECTIVE]`` the objective without its constraint terms and
``components[AL_CONSTRAINTS]`` the constraint values g (a list, feasible where every g <= 0);
CMA-ES ranks each generation by objective + the Lagrangian terms, while ``minimize`` keeps the
best ``score`` (the caller's own, e.g. penalised, objective) as the result. A point whose
objective is not finite ranks below every scored one, as without constraints.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from fastbowl.errors import InputError
from fastbowl.optimise.base import Optimiser
from fastbowl.optimise.problem import SOURCE


class _Randn:
    """pycma's ``randn(*shape)`` drawn from our own generator (picklable, unlike a lambda)."""

    def __init__(self, rng: np.random.Generator):
        self.rng = rng

    def __call__(self, *shape):
        return self.rng.standard_normal(shape)


#: the components a constrained run (``constraints="al"``) reads from ``fun``'s dict
AL_OBJECTIVE = "al_objective"
AL_CONSTRAINTS = "al_constraints"
CONSTRAINT_HANDLERS = (None, "al")


class _Told:
    """The objective (``which=0``) or constraint values (1) of the points being told, by their
    bytes: the callables ``ConstrainedFitnessAL`` calls (picklable, unlike a closure)."""

    def __init__(self, table: dict, which: int):
        self.table, self.which = table, which

    def __call__(self, x):
        return self.table[np.asarray(x, dtype=float).tobytes()][self.which]


class CMAES(Optimiser):
    """CMA-ES on the unit cube; see the module docstring."""

    name = "cmaes"
    defaults = dict(sigma0=0.25, x0=None, popsize=None, cma_options=None, constraints=None)

    def __init__(self, n, seed, options=None):
        import cma

        super().__init__(n, seed, options)
        o = self.options
        sigma0 = o["sigma0"]
        if not (isinstance(sigma0, (int, float)) and math.isfinite(sigma0) and sigma0 > 0):
            raise InputError(SOURCE, "sigma0", f"must be a number > 0, got {sigma0!r}")
        opts = {
            "bounds": [0.0, 1.0],
            "randn": _Randn(self.rng),
            "seed": math.nan,  # never reseed numpy's global generator
            "verbose": -9,
            "verb_log": 0,
            "verb_disp": 0,
        }
        if o["popsize"] is not None:
            pop = o["popsize"]
            if isinstance(pop, bool) or not isinstance(pop, (int, np.integer)) or pop < 2:
                raise InputError(SOURCE, "popsize", f"must be an integer >= 2, got {pop!r}")
            opts["popsize"] = int(pop)
        extra = o["cma_options"] or {}
        if not isinstance(extra, dict):
            raise InputError(SOURCE, "cma_options", "must be a dict of pycma options")
        opts.update(extra)
        x0 = np.asarray(o["x0"], dtype=float) if o["x0"] is not None else np.full(self.n, 0.5)
        if self.n == 1:
            # pycma refuses 1-D problems; a 2-D search whose second coordinate is ignored is exact.
            x0 = np.append(x0, 0.5)
        try:
            self.es = cma.CMAEvolutionStrategy(x0, float(sigma0), opts)
        except ValueError as exc:
            raise InputError(SOURCE, "cma_options", str(exc)) from None
        self.pending: np.ndarray | None = None  # the asked population, shape (lambda, n)
        self.pending_f: list[float] = []
        if o["constraints"] not in CONSTRAINT_HANDLERS:
            raise InputError(SOURCE, "constraints",
                             f"must be None or 'al', got {o['constraints']!r}")
        self.cfun = None
        self.pending_c: list = []
        if o["constraints"] == "al":
            self.wants_components = True
            self._told: dict = {}
            self.cfun = cma.ConstrainedFitnessAL(_Told(self._told, 0), _Told(self._told, 1),
                                                 dimension=len(x0), archives=False, logging=0)
            # pycma's AugmentedLagrangian makes file loggers (./outcmaes/) when it is built,
            # whatever ``logging`` says later; its own switch is the module's ``_Logger``
            # (constraints_handler: "assign _Logger = cma.logger.LoggerDummy to turn off
            # logging"): build it with the dummy, then put the module back as it was
            from cma import constraints_handler as ch
            from cma.logger import LoggerDummy

            real, ch._Logger = ch._Logger, LoggerDummy
            try:
                _ = self.cfun.al
            finally:
                ch._Logger = real

    def ask(self, budget):
        if self.pending is None:
            self.pending = np.clip(np.array(self.es.ask()), 0.0, 1.0)
            self.pending_f = []
        start = len(self.pending_f)
        stop = len(self.pending) if budget is None else min(len(self.pending), start + budget)
        return self.pending[start:stop, : self.n]

    def tell(self, u, f, components=None):
        self.step_closed = False
        self.pending_f.extend(float(v) for v in f)
        if self.cfun is not None:
            self.pending_c.extend(self._al_values(c) for c in (components or [None] * len(f)))
        if len(self.pending_f) < len(self.pending):
            return
        fit = np.array(self.pending_f) if self.cfun is None else self._al_fitness()
        bad = ~np.isfinite(fit)
        if bad.any():
            # CMA-ES uses ranks: a failed point ranks below every scored one.
            worst = np.max(fit[~bad]) if (~bad).any() else 0.0
            fit[bad] = worst + 1.0 + abs(worst)
        self.es.tell(list(self.pending), fit.tolist())
        if self.cfun is not None:
            with warnings.catch_warnings():
                # pycma's notes while it sizes the coefficients (iqr of f and g) are not errors
                warnings.simplefilter("ignore", UserWarning)
                self.cfun.update(self.es)
            self._told.clear()
        self.pending, self.pending_f, self.pending_c = None, [], []
        self.step_closed = True
        stop = self.es.stop()
        if stop:
            self.stop_reason = "converged (pycma: " + ", ".join(f"{k}={v}" for k, v in stop.items()) + ")"

    def _al_values(self, comps):
        """(objective, constraint values) of one point's components; a point without them
        (failed) has objective nan."""
        try:
            return float(comps[AL_OBJECTIVE]), [float(g) for g in comps[AL_CONSTRAINTS]]
        except (KeyError, TypeError, ValueError):
            return math.nan, None

    def _al_fitness(self) -> np.ndarray:
        """Objective + augmented-Lagrangian terms of the held population (nan where failed)."""
        m = next((len(g) for _, g in self.pending_c if g is not None), None)
        if m is None:
            return np.full(len(self.pending), math.nan)
        out = []
        for x, (obj, g) in zip(self.pending, self.pending_c):
            if g is None or len(g) != m or not math.isfinite(obj) or not all(map(math.isfinite, g)):
                out.append(math.nan)
                continue
            self._told[np.asarray(x, dtype=float).tobytes()] = (obj, g)
            out.append(float(self.cfun(x)))
        # pycma's AL keeps the f and g of the generation for its update: only scored points
        return np.array(out)

    def get_state(self):
        # The strategy object pickles whole; its sampler holds our generator, so its state goes too.
        return {"es": self.es, "pending": self.pending, "pending_f": list(self.pending_f),
                "pending_c": list(self.pending_c), "cfun": self.cfun,
                "stop_reason": self.stop_reason}

    def set_state(self, state):
        self.es = state["es"]
        self.rng = self.es.opts["randn"].rng
        self.pending, self.pending_f = state["pending"], list(state["pending_f"])
        self.pending_c = list(state.get("pending_c", []))
        self.cfun = state.get("cfun")
        if self.cfun is not None:
            self._told = self.cfun.fun.table
            if self.cfun._al is not None:   # (a run file of a version that logged to files)
                self.cfun._al.logging = 0
        self.stop_reason = state["stop_reason"]

    def summary(self):
        out = {"sigma": float(self.es.sigma)}
        if self.cfun is not None and self.cfun.al.lam is not None:
            out["al_lambda_max"] = float(np.max(self.cfun.al.lam))
        return out
