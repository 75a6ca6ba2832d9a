"""The one result type every method returns."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class OptimizeResult:
    """The outcome of ``minimize``.

    Attributes
    ----------
    x : ndarray, shape (n,)
        The best parameters found, in the units of ``bounds``.
    fun : float
        Their score (+inf if every evaluation failed).
    nfev : int
        Calls of ``fun`` (all of them: SA speculation and partial last generations included).
    nit : int
        Generations (GA, CMA-ES) or step adjustments (SA) completed.
    history : list of float
        Best score so far after each generation / step (length ``nit``).
    history_nfev : list of int
        ``nfev`` at each entry of ``history``.
    success : bool
        True when the method's own convergence rule stopped it (not the budget).
    message : str
        Why it stopped.
    components : dict or None
        Score components of the best point, when ``fun`` returns ``(score, dict)``.
    """

    x: np.ndarray
    fun: float
    nfev: int
    nit: int
    history: list = field(default_factory=list)
    history_nfev: list = field(default_factory=list)
    success: bool = False
    message: str = ""
    method: str = ""
    seed: int = 0
    components: dict | None = None
    checkpoint: str | None = None

    def __repr__(self):
        return (
            f"OptimizeResult(method={self.method!r}, fun={self.fun!r}, nfev={self.nfev}, nit={self.nit}, "
            f"success={self.success}, message={self.message!r}, x={np.array2string(np.asarray(self.x), precision=6)})"
        )
