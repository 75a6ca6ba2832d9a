"""Which parameters the data determine: the score's local curvature at a search's optimum.

Beyond the thesis (it reports the found values, not how well the data pin them). Method: a
Gauss-Newton model of the score in scaled parameters u = (x - low) / (high - low) (each bound
range is 1), from the Jacobian J of the score's signed residual vector r
(``fastbowl.scoring.residuals``: |r| is the score without its penalties) by forward finite
differences of step :data:`STEP` (backward at the upper bound): n + 1 runs.

    score(u)^2 ~ |r0 + J du|^2 + lam |du|^2

The ``lam`` term is the bound box as a weak prior: it alone raises the score by the threshold at
one full range from the optimum, so a direction the data do not see gets the whole range. The
interval of a parameter is its **profile**: the values it can take with every other parameter
re-optimised while the modelled score stays within :data:`THRESHOLD_PP` (0.1 percentage point)
of the optimum's score. The profile, not the marginal (others held), because the question is
whether some other combination of parameters can make up for a change: a marginal interval is
never wider than the profile and calls a parameter determined when another can take its place.
For a quadratic model the profile half-width is sqrt(C_ii c) with C = (J^T J + lam I)^-1 and
c = (s0 + 0.1)^2 - s0^2 (s0 = |r0|), centred on the optimum: the search's optimum is taken as
the minimum (it found none better; the gradient term is dropped, as Gauss-Newton does at
convergence). ``model_minimum_percent`` says how far below s0 the linear model itself would go. A parameter is ``identified`` when its interval is narrower
than :data:`IDENTIFIED_FRACTION` of its bound range; two parameters are strongly correlated when
|C_ij| / sqrt(C_ii C_jj) > :data:`CORRELATION` (they trade off against each other).

The model is local: twin experiments test it (docs/match.md, docs/determine.md).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

STEP = 0.01                 # finite-difference step, fraction of each bound range
THRESHOLD_PP = 0.1          # the interval: the score within 0.1 percentage point of the optimum
IDENTIFIED_FRACTION = 0.5   # identified: the interval narrower than half the bound range
CORRELATION = 0.9           # strongly correlated pair: |r| above this


def jacobian(residual: Callable[[np.ndarray], np.ndarray | None], x: np.ndarray, bounds: np.ndarray,
             skip: Sequence[int] = (), step: float = STEP, r0: np.ndarray | None = None):
    """(r0, J in scaled units (m, n), failed parameter indices): forward differences of
    ``residual`` (x -> vector, or None for a failed run) at x. ``skip``: parameters left out
    (inert: their column is 0)."""
    x = np.asarray(x, dtype=float)
    lo, hi = bounds[:, 0], bounds[:, 1]
    rng = hi - lo
    if r0 is None:
        r0 = residual(x)
    if r0 is None:
        raise ValueError("the reference run failed: no curvature")
    J = np.zeros((r0.size, x.size))
    failed = []
    for i in range(x.size):
        if i in skip or rng[i] <= 0:
            continue
        h = step if x[i] + step * rng[i] <= hi[i] else -step
        xi = x.copy()
        xi[i] = x[i] + h * rng[i]
        ri = residual(xi)
        if ri is None or ri.shape != r0.shape or not np.all(np.isfinite(ri)):
            failed.append(i)
            continue
        J[:, i] = (ri - r0) / h
    return r0, J, failed


def analyse(r0: np.ndarray, J: np.ndarray, x: np.ndarray, bounds: np.ndarray,
            names: Sequence[str], score: float | None = None, *, threshold: float = THRESHOLD_PP,
            fraction: float = IDENTIFIED_FRACTION, correlation: float = CORRELATION,
            skip: Sequence[int] = (), failed: Sequence[int] = ()) -> dict:
    """The ``identifiability`` block of match.json / determine.json from r0 and J (scaled).

    ``score``: the optimum's score (%, penalties included); default |r0|."""
    x = np.asarray(x, dtype=float)
    lo, hi = bounds[:, 0], bounds[:, 1]
    rng = hi - lo
    s0 = float(np.linalg.norm(r0)) if score is None else float(score)
    base = float(np.linalg.norm(r0))
    c_prior = (base + threshold) ** 2 - base ** 2
    lam = c_prior  # the threshold reached at one full range (the prior of the bound box)
    H = J.T @ J + lam * np.eye(x.size)
    C = np.linalg.inv(H)
    g = J.T @ r0
    # diagnostic: the model's own minimum of |r|^2 + lam |du|^2 (below |r0|^2 when the linear
    # model sees a descent the search did not find: the model is only local)
    f_min = float(r0 @ r0 - g @ C @ g)
    # the search's optimum is taken as the minimum (it found none better): the interval is
    # centred on it and the score may rise by the threshold, c = (|r0| + 0.1)^2 - |r0|^2
    c = c_prior
    half = np.sqrt(np.clip(np.diag(C), 0.0, None) * c)
    sd = np.sqrt(np.clip(np.diag(C), 0.0, None))
    corr = C / np.outer(sd, sd)
    params = {}
    for i, name in enumerate(names):
        centre = x[i]
        a, b = centre - half[i] * rng[i], centre + half[i] * rng[i]
        inert = i in skip
        params[name] = {
            "value": float(x[i]), "bounds": [float(lo[i]), float(hi[i])],
            "interval": [float(max(a, lo[i])), float(min(b, hi[i]))],
            "interval_unclipped": [float(a), float(b)],
            "interval_fraction_of_range": float(min(1.0, 2 * half[i])),
            "identified": bool(not inert and i not in failed and 2 * half[i] < fraction),
            **({"inert": True} if inert else {}),
            **({"failed_runs": True} if i in failed else {}),
        }
    pairs = []
    n = x.size
    for i in range(n):
        for j in range(i + 1, n):
            if abs(corr[i, j]) > correlation:
                pairs.append({"a": names[i], "b": names[j], "r": float(corr[i, j])})
    pairs.sort(key=lambda d: -abs(d["r"]))
    ident = [nm for nm, d in params.items() if d["identified"]]
    return {
        "method": ("Gauss-Newton curvature of the score's residuals in scaled parameters, forward "
                   f"differences of {STEP:g} of each range; profile intervals where the modelled "
                   f"score stays within {threshold:g} percentage point of the optimum; the bound "
                   "box as a prior that reaches the threshold at one full range"),
        "threshold_pp": threshold, "identified_fraction": fraction, "correlation": correlation,
        "score_percent": s0, "residual_norm_percent": base, "model_minimum_percent": math.sqrt(max(f_min, 0.0)),
        "runs": int(n + 1),
        "identified": ident, "n_identified": len(ident), "n_parameters": n,
        "parameters": params, "correlated_pairs": pairs,
        "rank": int(np.linalg.matrix_rank(J)) if J.size else 0,
    }


def identifiability(residual, x, bounds, names, score=None, skip=(), r0=None, step: float = STEP) -> dict:
    """:func:`jacobian` then :func:`analyse`."""
    bounds = np.asarray(bounds, dtype=float)
    r0, J, failed = jacobian(residual, np.asarray(x, float), bounds, skip=skip, step=step, r0=r0)
    return analyse(r0, J, np.asarray(x, float), bounds, list(names), score, skip=skip, failed=failed)
