"""The ask/tell interface every optimiser implements, and the options helper they share.

An optimiser lives in the unit cube [0, 1]^n. The engine (``minimize``) repeatedly calls
``ask`` for a batch of points, scores them (in parallel), and hands the scores back with
``tell``. Everything an optimiser needs to continue — its random generator included — is in
``get_state()``, so a checkpoint taken between a ``tell`` and the next ``ask`` resumes exactly.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fastbowl.errors import InputError
from fastbowl.optimise.problem import SOURCE


class Optimiser:
    """Base class: subclasses set ``name`` and ``defaults`` and implement the methods below.

    ``defaults`` maps each option to its default value; ``__init__`` rejects unknown options.
    """

    name = "base"
    defaults: dict[str, Any] = {}
    #: whether batches usually hold several points (worth a pool of worker processes)
    parallel = True
    #: whether ``tell`` takes the points' score components too (``tell(u, f, components)``)
    wants_components = False

    def __init__(self, n: int, seed: int, options: dict[str, Any] | None = None):
        self.n = int(n)
        self.seed = int(seed)
        self.options = resolve_options(self.name, self.defaults, options or {})
        self.rng = np.random.default_rng(self.seed)
        #: set by ``tell`` when the batch closed a generation / step (history, checkpoint)
        self.step_closed = False
        #: why the optimiser stopped by its own rule (None while it wants to go on)
        self.stop_reason: str | None = None

    def ask(self, budget: int | None) -> np.ndarray:
        """Points to score next, shape (k, n) in [0, 1]; ``budget`` caps k (None: no cap)."""
        raise NotImplementedError

    def tell(self, u: np.ndarray, f: np.ndarray) -> None:
        """Scores ``f`` (shape (k,), +inf for failed points) of the points ``u`` just asked."""
        raise NotImplementedError

    def get_state(self) -> dict[str, Any]:
        """Everything needed to continue exactly (picklable; numpy arrays allowed)."""
        raise NotImplementedError

    def set_state(self, state: dict[str, Any]) -> None:
        raise NotImplementedError

    def check_budget(self, budget: int | None) -> None:
        """Told ``budget`` (max_evaluations) before the first ``ask``, and again before ``set_state`` on a
        resume: warn when it is too small for the method's own schedule (a method may plan it from it)."""

    def summary(self) -> dict[str, Any]:
        """A few human-readable numbers for the progress bar and history (e.g. temperature)."""
        return {}


def resolve_options(method: str, defaults: dict[str, Any], given: dict[str, Any]) -> dict[str, Any]:
    unknown = sorted(set(given) - set(defaults))
    if unknown:
        raise InputError(
            SOURCE, unknown[0], f"is not an option of method {method!r} (options: {', '.join(sorted(defaults))})"
        )
    out = dict(defaults)
    out.update(given)
    return out


def rng_state(rng: np.random.Generator) -> dict:
    return rng.bit_generator.state


def set_rng_state(rng: np.random.Generator, state: dict) -> None:
    rng.bit_generator.state = state
