"""The optimisation engine: simulated annealing, a genetic algorithm and CMA-ES behind one call.

>>> from fastbowl.optimise import minimize
>>> res = minimize(lambda x: float((x ** 2).sum()), [(-1, 1)] * 3, method="sa", seed=1,
...                max_evaluations=2000, workers=1)

Optimisers search the unit cube and see nothing of the physics; the physics never imports this
package. See ``docs/optimise.md``.
"""

from fastbowl.optimise.minimize import METHODS, minimize
from fastbowl.optimise.result import OptimizeResult

__all__ = ["METHODS", "OptimizeResult", "minimize"]
