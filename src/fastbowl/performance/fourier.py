"""Third-order Fourier series of the massless-segment orientations and variable lengths against
the trunk angle, fitted across trials (thesis sections 5.6.2–5.6.3, Tables 5.1–5.2).

    f(q3) = a0 + Σ_{n=1..3} [a_n cos(n ω q3) + b_n sin(n ω q3)]

The functions, in the names and conventions of docs/bowler-format.md ``[trunk_functions]``:
``pelvis_orientation`` f = ARE + π/2, ``shoulder_orientation`` f = ASE − π/2 (rad),
``pelvis_length``, ``shoulder_length``, ``trunk_head_length``, ``hip_shoulder_length`` (m).

Samples: every frame of each trial from front foot contact to ball release (the phase the
simulator runs). For a given ω the coefficients are linear least squares. ω is fitted too (as
MATLAB's ``fourier3``, which the thesis's figures suggest, does): a grid over
[0.25, 2] × π / range(q3) then a bounded scalar refinement, minimising the RMSE. Reported:
RMSE (units of f) and R² = 1 − SS_res / SS_tot as a fraction (Tables 5.1/5.2 print it in %).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

ORDER = 3
FUNCTIONS = {
    "pelvis_orientation": ("pelvis_orientation", np.pi / 2),
    "shoulder_orientation": ("shoulder_orientation", -np.pi / 2),
    "pelvis_length": ("pelvis_length", 0.0),
    "shoulder_length": ("shoulder_length", 0.0),
    "trunk_head_length": ("trunk_head_length", 0.0),
    "hip_shoulder_length": ("hip_shoulder_length", 0.0),
}


@dataclass
class FourierFit:
    a0: float
    a: list[float]
    b: list[float]
    omega: float
    rmse: float
    r2: float
    n_samples: int

    def __call__(self, q3):
        q3 = np.asarray(q3, dtype=float)
        n = np.arange(1, len(self.a) + 1)
        arg = np.multiply.outer(q3, n * self.omega)
        return self.a0 + np.cos(arg) @ np.asarray(self.a) + np.sin(arg) @ np.asarray(self.b)


def _design(q3: np.ndarray, omega: float, order: int) -> np.ndarray:
    n = np.arange(1, order + 1)
    arg = np.outer(q3, n * omega)
    return np.column_stack([np.ones_like(q3), np.cos(arg), np.sin(arg)])


def _solve(q3, y, omega, order):
    a = _design(q3, omega, order)
    c, *_ = np.linalg.lstsq(a, y, rcond=None)
    r = y - a @ c
    return c, float(np.sqrt(np.mean(r ** 2)))


def fit_fourier(q3: np.ndarray, y: np.ndarray, order: int = ORDER) -> FourierFit:
    """Fit f(q3) to samples y (n,) at trunk angles q3 (n,) rad; ω fitted (see module docstring)."""
    q3 = np.asarray(q3, dtype=float)
    y = np.asarray(y, dtype=float)
    if q3.size < 2 * order + 2:
        raise ValueError(f"need at least {2 * order + 2} samples, got {q3.size}")
    span = float(np.ptp(q3))
    if span < 1e-3:
        raise ValueError("the trunk angle barely changes: cannot fit a function of it")
    lo, hi = 0.25 * np.pi / span, 2.0 * np.pi / span
    grid = np.linspace(lo, hi, 40)
    errs = [_solve(q3, y, w, order)[1] for w in grid]
    k = int(np.argmin(errs))
    a_, b_ = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
    if b_ > a_:
        opt = minimize_scalar(lambda w: _solve(q3, y, w, order)[1], bounds=(a_, b_), method="bounded")
        omega = float(opt.x) if opt.fun <= errs[k] else float(grid[k])
    else:
        omega = float(grid[k])
    c, rmse = _solve(q3, y, omega, order)
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - rmse ** 2 * y.size / ss_tot if ss_tot > 0 else 1.0
    return FourierFit(a0=float(c[0]), a=[float(v) for v in c[1:order + 1]],
                      b=[float(v) for v in c[order + 1:]], omega=omega, rmse=rmse, r2=float(r2),
                      n_samples=int(y.size))


def trunk_function_samples(angles: dict[str, np.ndarray], release_time: float) -> dict[str, np.ndarray]:
    """From one trial's angles table: q3 and each function's values, FFC (t = 0) to release."""
    t = angles["time"]
    m = (t >= -1e-12) & (t <= release_time + 1e-12)
    out = {"q3": angles["trunk"][m]}
    for name, (col, shift) in FUNCTIONS.items():
        out[name] = angles[col][m] + shift
    return out


def fit_trials(trials: list[dict]) -> dict[str, FourierFit]:
    """Fit every function across trials; ``trials`` are outputs of :func:`trunk_function_samples`.

    Orientation samples of later trials are shifted by whole turns (2πk) so that their mean is
    nearest the first trial's: each trial's branch was chosen at its own contact frame.
    """
    q3 = np.concatenate([tr["q3"] for tr in trials])
    out = {}
    for name in FUNCTIONS:
        parts = [np.asarray(tr[name], dtype=float) for tr in trials]
        if name.endswith("_orientation"):
            ref = parts[0].mean()
            parts = [p - 2 * np.pi * np.round((p.mean() - ref) / (2 * np.pi)) for p in parts]
        out[name] = fit_fourier(q3, np.concatenate(parts))
    return out
