"""Independent restarts of ``minimize`` until the answer stops depending on the seed and the budget.

``minimize_until_converged`` runs restart k = 0, 1, 2, ... of one method from the same start,
restart k seeded :func:`restart_seed` (``seed`` itself for k = 0) with the budget
``first_budget * growth**k`` (and, with ``popsize_growth`` > 1, CMA-ES's population
``popsize * popsize_growth**k``: IPOP, Auger & Hansen 2005), and stops after the first restart at
which (after at least ``min_restarts`` restarts) both hold (:func:`convergence_check`):

* the best two restarts' optima agree within ``tolerance`` (units of ``fun``), and
* the last doubling of the budget gained less than ``tolerance``: over the restarts' evaluations
  counted one after another (``budget_curve``), the best after all N of them is within
  ``tolerance`` of the best after the first N/2;

or when the next restart's budget would pass ``ceiling`` evaluations in all (then the answer is
reported as not converged). Each restart has its own checkpoint (``FILE-r1.sqlite``,
``FILE-r2.sqlite``, ...), so an interrupted run resumes (finished restarts are read back, the
broken one continues; the first restart's file must exist), and every choice follows from ``seed``: the same seed gives the same
restarts, the same stop and the same answer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fastbowl.errors import InputError
from fastbowl.optimise.problem import SOURCE


@dataclass(frozen=True)
class RestartPlan:
    """How far to search: restart budgets ``first_budget * growth**k`` inside ``ceiling``
    evaluations in all; converged when the best two restarts and the last doubling of the
    budget agree within ``tolerance`` (units of ``fun``)."""

    first_budget: int
    ceiling: int
    tolerance: float
    growth: float = 2.0
    popsize_growth: float = 1.0
    min_restarts: int = 2

    def __post_init__(self):
        if not (isinstance(self.first_budget, (int, np.integer)) and self.first_budget >= 1):
            raise InputError(SOURCE, "first_budget", f"must be an integer >= 1, got {self.first_budget!r}")
        if not (isinstance(self.ceiling, (int, np.integer)) and self.ceiling >= self.first_budget):
            raise InputError(SOURCE, "ceiling", f"must be an integer >= first_budget, got {self.ceiling!r}")
        if not (isinstance(self.min_restarts, (int, np.integer)) and self.min_restarts >= 2):
            raise InputError(SOURCE, "min_restarts", f"must be an integer >= 2, got {self.min_restarts!r}")
        if not (self.tolerance > 0 and self.growth >= 1 and self.popsize_growth >= 1):
            raise InputError(SOURCE, "tolerance", "tolerance must be > 0, growth factors >= 1")

    def budgets(self) -> list[int]:
        """Every restart's budget, in order, while their sum stays within the ceiling."""
        out, used, k = [], 0, 0
        while True:
            b = int(round(self.first_budget * self.growth ** k))
            if used + b > self.ceiling:
                return out
            out.append(b)
            used += b
            k += 1

    def criterion(self) -> str:
        b = self.budgets()
        return (f"independent restarts (budgets {', '.join(map(str, b))}: x{self.growth:g} each, "
                f"ceiling {self.ceiling} evaluations) until, after at least {self.min_restarts} "
                f"restarts, the best two agree within {self.tolerance:g} and the last doubling of "
                f"the budget gained less than {self.tolerance:g}")


def restart_seed(seed: int, k: int) -> int:
    """Restart k's seed: ``seed`` for k = 0, else a 32-bit draw of ``SeedSequence([seed, k])``."""
    if k == 0:
        return int(seed)
    return int(np.random.SeedSequence([int(seed), int(k)]).generate_state(1)[0])


def checkpoint_for(checkpoint, tag: str | None):
    """``FILE.sqlite`` -> ``FILE-TAG.sqlite`` (None stays None)."""
    if checkpoint is None or tag is None:
        return checkpoint
    p = Path(checkpoint)
    return str(p.with_name(f"{p.stem}-{tag}{p.suffix}"))


def budget_curve(results) -> list[list[float]]:
    """[evaluations, best fun so far] after each generation of the restarts, their evaluations
    counted one after another."""
    out, best, offset = [], math.inf, 0
    for r in results:
        for n, h in zip(r.history_nfev, r.history):
            best = min(best, float(h))
            out.append([int(offset + n), best])
        offset += int(r.nfev)
        if not out or out[-1][0] != offset:
            best = min(best, float(r.fun))
            out.append([offset, best])
    return out


def convergence_check(results, tolerance: float, min_restarts: int = 2) -> dict:
    """spread (best two restarts), gain of the last doubling of the budget, and whether both are
    below ``tolerance`` with at least ``min_restarts`` restarts (fun is minimised)."""
    funs = sorted(float(r.fun) for r in results)
    spread = funs[1] - funs[0] if len(funs) >= 2 else None
    curve = budget_curve(results)
    gain = None
    if curve:
        n = curve[-1][0]
        half = [b for e, b in curve if e <= n / 2]
        gain = (half[-1] - curve[-1][1]) if half else None
    ok = (len(funs) >= min_restarts and spread is not None and gain is not None
          and math.isfinite(spread) and math.isfinite(gain) and spread < tolerance
          and gain < tolerance)
    return {"converged": bool(ok), "spread": spread, "last_doubling_gain": gain, "curve": curve}


def minimize_until_converged(fun, bounds, *, plan: RestartPlan, seed: int = 0, checkpoint=None,
                             resume: bool = False, on_restart=None, **kwargs):
    """Restarts of ``minimize(fun, bounds, **kwargs)`` by ``plan``; see the module docstring.

    Returns (best OptimizeResult, list of every restart's OptimizeResult, convergence_check of
    them, the seeds used). ``on_restart(k, result)`` is called after each restart."""
    from fastbowl.optimise import minimize

    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(SOURCE, "seed", f"must be an integer >= 0, got {seed!r}")
    kwargs.pop("max_evaluations", None)
    results, seeds, check = [], [], None
    pop0 = kwargs.pop("popsize", None)
    for k, budget in enumerate(plan.budgets()):
        s = restart_seed(seed, k)
        kw = dict(kwargs)
        if plan.popsize_growth > 1:
            if pop0 is None:
                n = len(bounds)
                pop0 = 4 + int(3 * math.log(max(n, 2)))   # pycma's default lambda
            kw["popsize"] = int(round(pop0 * plan.popsize_growth ** k))
        elif pop0 is not None:
            kw["popsize"] = pop0
        ck = checkpoint_for(checkpoint, f"r{k + 1}")
        # a resumed run never starts over: the first restart's file must exist, later ones
        # may not have been reached
        again = bool(resume and ck is not None and (k == 0 or Path(ck).exists()))
        r = minimize(fun, bounds, seed=s, max_evaluations=budget, checkpoint=ck, resume=again, **kw)
        results.append(r)
        seeds.append(s)
        if on_restart is not None:
            on_restart(k, r)
        check = convergence_check(results, plan.tolerance, plan.min_restarts)
        if check["converged"]:
            break
    best = min(results, key=lambda r: r.fun)   # ties: the earlier restart
    return best, results, check, seeds
