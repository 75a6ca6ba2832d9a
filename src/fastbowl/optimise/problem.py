"""The problem as the engine sees it: a box of bounds and a map to and from the unit cube.

Optimisers search u in [0, 1]^n and never see the user's units; ``Problem`` converts
``x = low + u * (high - low)`` and back, and validates the bounds and the budget.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fastbowl.errors import InputError

SOURCE = "fastbowl.optimise.minimize"


@dataclass(frozen=True)
class Problem:
    """Box bounds of an n-parameter problem.

    Attributes
    ----------
    low, high : ndarray, shape (n,)
        Lower and upper bound of every parameter, in the user's units; ``low < high``.
    """

    low: np.ndarray
    high: np.ndarray

    @property
    def n(self) -> int:
        return int(self.low.size)

    def from_unit(self, u: np.ndarray) -> np.ndarray:
        """Map points u, shape (..., n) in [0, 1], to parameter space (clipped onto the box)."""
        x = self.low + np.asarray(u, dtype=float) * (self.high - self.low)
        # Rounding in low + u*(high-low) may step just outside; the box is a promise.
        return np.minimum(np.maximum(x, self.low), self.high)

    def to_unit(self, x: np.ndarray) -> np.ndarray:
        """Map points x, shape (..., n), in parameter space to the unit cube."""
        return (np.asarray(x, dtype=float) - self.low) / (self.high - self.low)

    def fingerprint(self) -> dict:
        """A JSON-able description used to refuse resuming a checkpoint of another problem."""
        return {"n": self.n, "low": [float(v) for v in self.low], "high": [float(v) for v in self.high]}


def make_problem(bounds) -> Problem:
    """Validate ``bounds`` — a sequence of (low, high) pairs, or an array of shape (n, 2) —
    or a ``scipy.optimize.Bounds``-like object with ``lb``/``ub``."""
    try:
        if hasattr(bounds, "lb") and hasattr(bounds, "ub"):
            arr = np.column_stack([np.atleast_1d(bounds.lb), np.atleast_1d(bounds.ub)]).astype(float)
        else:
            arr = np.asarray(bounds, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(SOURCE, "bounds", f"must be a sequence of (low, high) pairs ({exc})") from None
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 1:
        raise InputError(SOURCE, "bounds", f"must have shape (n, 2) with n >= 1, got {arr.shape}")
    for i, (lo, hi) in enumerate(arr):
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise InputError(SOURCE, f"bounds[{i}]", f"must be finite, got ({lo}, {hi})")
        if not lo < hi:
            raise InputError(SOURCE, f"bounds[{i}]", f"low must be < high, got ({lo}, {hi})")
    return Problem(low=arr[:, 0].copy(), high=arr[:, 1].copy())


def check_budget(max_evaluations) -> int | None:
    """``max_evaluations`` must be None (the method's own stopping rule) or an integer >= 1."""
    if max_evaluations is None:
        return None
    try:
        whole = not isinstance(max_evaluations, bool) and float(max_evaluations).is_integer()
    except (TypeError, ValueError, OverflowError):
        whole = False
    if not whole:
        raise InputError(SOURCE, "max_evaluations", f"must be an integer >= 1, got {max_evaluations!r}")
    if int(max_evaluations) < 1:
        raise InputError(SOURCE, "max_evaluations", f"must be >= 1, got {max_evaluations!r}")
    return int(max_evaluations)
