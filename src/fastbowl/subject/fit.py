"""Fit the nine-parameter maximal voluntary torque surface to dynamometer data (thesis 6.2.1.4).

Simulated annealing (Corana et al. 1987; ``fastbowl.optimise``, method "sa") minimises a weighted
RMS difference that penalises over-estimation of a measured torque less than under-estimation:
a data point below the surface may be a sub-maximal effort, one above it cannot (one-sided noise,
Forrester et al. 2011). With residual e_i = T_fit(theta_i, omega_i) - T_i,

    w_i = 1 if e_i < 0 (surface below the data),  w_i = over_weight if e_i >= 0
    WRMS = sqrt( sum w_i e_i^2 / N )     (Nm, N data points)

(Normalising by N, not by sum w_i: dividing by the weights' sum would reward a surface that sits
BELOW more points, the opposite of the intent.)

Tmax is tied to 1.4 T0 (Table 6.1), so eight numbers are searched. Bounds (Tables 6.1, 6.2):
T0 in [0.4, 1.6] x the peak measured isometric torque; omega_max from a lower bound (the peak
unloaded joint velocity, Table 6.2, when given; else the fastest concentric velocity measured)
to ``omega_max_upper``; omega_c in [0.15, 0.5] omega_max; a_min [0.5, 0.99]; m [0.01, 1] rad/s
(Table 6.1 says 0-1; 0 would make eq 6.5 a step); omega_1 [-3.14, 1.57] rad/s; k2 [0, 2] rad^-2;
theta_opt within the measured angle range widened by ``theta_margin`` on each side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fastbowl.subject.dynamometer import DynamometerData
from fastbowl.subject.torque_surface import TMAX_OVER_T0, t_mvc

#: Default relative weight of squared errors where the surface lies above the data.
OVER_WEIGHT = 0.25
#: Names of the searched vector, in order (omega_c is searched as a fraction of omega_max).
SEARCH_NAMES = ("T0", "omega_max", "omega_c_over_omega_max", "a_min", "m", "omega_1", "k2", "theta_opt")
#: Default evaluation budget of the annealing.
DEFAULT_EVALUATIONS = 40000

#: Table 6.2: peak unloaded joint angular velocities (rad/s), the thesis's omega_max lower bounds.
TABLE_6_2_OMEGA_MAX_MIN = {
    "dorsiflexion": 11.4, "plantarflexion": 10.2, "knee_flexion": 16.8, "knee_extension": 27.0,
    "hip_flexion": 16.6, "hip_extension": 14.8, "shoulder_flexion": 15.0, "shoulder_extension": 12.8,
}


@dataclass(frozen=True)
class FitSettings:
    """Choices of the fit; None = derive from the data (see the module docstring)."""

    omega_max_lower: float | None = None
    omega_max_upper: float = 50.0
    theta_opt_bounds: tuple[float, float] | None = None
    theta_margin: float = 0.5
    over_weight: float = OVER_WEIGHT
    seed: int = 0
    max_evaluations: int = DEFAULT_EVALUATIONS
    workers: int = 1
    polish: bool = True


def search_bounds(data: DynamometerData, s: FitSettings) -> list[tuple[float, float]]:
    """Bounds of the searched vector (order SEARCH_NAMES), in SI units."""
    peak = data.peak_isometric()
    w_lo = s.omega_max_lower if s.omega_max_lower is not None else float(data.velocity.max())
    if not w_lo < s.omega_max_upper:
        raise ValueError(f"omega_max lower bound {w_lo} is not below the upper bound {s.omega_max_upper}")
    if s.theta_opt_bounds is not None:
        th = tuple(s.theta_opt_bounds)
    else:
        th = (float(data.angle.min()) - s.theta_margin, float(data.angle.max()) + s.theta_margin)
    return [(0.4 * peak, 1.6 * peak), (w_lo, s.omega_max_upper), (0.15, 0.5), (0.5, 0.99),
            (0.01, 1.0), (-3.14, 1.57), (0.0, 2.0), th]


def params_from_vector(x) -> dict[str, float]:
    """The nine parameters (SI) from a searched vector."""
    T0, wmax, ratio, amin, m, w1, k2, th = (float(v) for v in x)
    return {"T0": T0, "Tmax": TMAX_OVER_T0 * T0, "omega_max": wmax, "omega_c": ratio * wmax,
            "a_min": amin, "m": m, "omega_1": w1, "k2": k2, "theta_opt": th}


def surface(params: dict, angle, velocity) -> np.ndarray:
    return t_mvc(angle, velocity, params["T0"], params["omega_max"], params["omega_c"],
                 params["a_min"], params["m"], params["omega_1"], params["k2"],
                 params["theta_opt"], Tmax=params["Tmax"])


def wrms(predicted, measured, over_weight: float = OVER_WEIGHT) -> float:
    """Weighted RMS difference (Nm): over-estimates weighted ``over_weight``, under-estimates 1."""
    e = np.asarray(predicted, float) - np.asarray(measured, float)
    w = np.where(e >= 0.0, over_weight, 1.0)
    return float(np.sqrt((w * e * e).mean()))


class WrmsObjective:
    """Picklable score for the optimiser: WRMS of the surface at x against the data (Nm)."""

    def __init__(self, angle, velocity, torque, over_weight):
        self.angle = np.asarray(angle, float)
        self.velocity = np.asarray(velocity, float)
        self.torque = np.asarray(torque, float)
        self.over_weight = over_weight

    def __call__(self, x) -> float:
        pred = surface(params_from_vector(x), self.angle, self.velocity)
        value = wrms(pred, self.torque, self.over_weight)
        return value if math.isfinite(value) else math.inf


@dataclass
class FitResult:
    params: dict[str, float]
    wrms_nm: float
    evaluations: int
    seed: int
    bounds: list[tuple[float, float]]
    fraction_below: float  #: share of data points at or below the fitted surface

    def on_bounds(self, tol: float = 1e-3) -> list[str]:
        """Searched parameters within ``tol`` (fraction of the range) of a bound."""
        x = [self.params["T0"], self.params["omega_max"], self.params["omega_c"] / self.params["omega_max"],
             self.params["a_min"], self.params["m"], self.params["omega_1"], self.params["k2"],
             self.params["theta_opt"]]
        out = []
        for name, v, (lo, hi) in zip(SEARCH_NAMES, x, self.bounds):
            if v - lo <= tol * (hi - lo) or hi - v <= tol * (hi - lo):
                out.append(f"{name} = {v:.4g} (bounds {lo:.4g}, {hi:.4g})")
        return out

    @property
    def wrms_percent_of_tmax(self) -> float:
        return 100.0 * self.wrms_nm / self.params["Tmax"]

    def to_json(self) -> dict:
        """The output JSON of ``fastbowl fit-strength`` (keys fixed by issue 4)."""
        out = {k: self.params[k] for k in ("T0", "Tmax", "omega_max", "omega_c", "a_min", "m",
                                           "omega_1", "k2", "theta_opt")}
        out.update(wrms_percent_of_tmax=self.wrms_percent_of_tmax, seed=self.seed,
                   evaluations=self.evaluations)
        return out


def fit_torque_surface(data: DynamometerData, settings: FitSettings = FitSettings()) -> FitResult:
    """Fit eqs 6.1-6.5 to ``data`` by Corana simulated annealing (same seed -> same result)."""
    from fastbowl.optimise import minimize

    bounds = search_bounds(data, settings)
    objective = WrmsObjective(data.angle, data.velocity, data.torque, settings.over_weight)
    n = len(bounds)
    # Corana's N_T = max(100, 5n) spends 16,000 evaluations per temperature on 8 parameters; the
    # fit is smooth and unimodal enough that 5 step adjustments per temperature (800 evaluations)
    # with r_T = 0.85 reaches the same minimum within a few tens of thousands of evaluations.
    result = minimize(objective, bounds, method="sa", seed=settings.seed,
                      max_evaluations=settings.max_evaluations, workers=settings.workers,
                      progress=False, n_t=5, r_t=0.85, eps=1e-6 * max(1.0, data.peak_isometric()))
    x, nfev = result.x, int(result.nfev)
    if settings.polish:
        x, extra = polish(objective, x, bounds)
        nfev += extra
    params = params_from_vector(x)
    pred = surface(params, data.angle, data.velocity)
    return FitResult(params, wrms(pred, data.torque, settings.over_weight), nfev,
                     settings.seed, bounds, float(np.mean(pred >= data.torque)))


def polish(objective, x, bounds, max_evaluations: int = 4000):
    """Refine the annealing's best point with a bounded Powell search (deterministic).

    The score is flat along the T0 / a(omega) trade-off, where annealing at a finite budget
    stops short; a local search from its best point settles it (as scipy's dual_annealing
    does). Returns (x, evaluations used); x is never worse than the start.
    """
    from scipy.optimize import minimize as local_minimize

    lo = np.array([b[0] for b in bounds])
    hi = np.array([b[1] for b in bounds])
    span = hi - lo
    # Search in the unit cube so Powell's initial steps are comparable across parameters.
    res = local_minimize(lambda u: objective(lo + span * np.clip(u, 0.0, 1.0)),
                         (np.asarray(x, float) - lo) / span, method="Powell",
                         bounds=[(0.0, 1.0)] * len(bounds),
                         options={"maxfev": max_evaluations, "xtol": 1e-6, "ftol": 1e-10})
    start = objective(x)
    if res.fun < start:
        return lo + span * np.clip(res.x, 0.0, 1.0), int(res.nfev)
    return np.asarray(x, float), int(res.nfev)
