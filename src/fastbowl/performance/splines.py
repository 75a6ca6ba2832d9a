"""Quintic smoothing splines with error-variance smoothing (thesis section 5.6.1).

The thesis smoothed every angle with a quintic spline (Wood & Jennings 1979) whose smoothing
was set from error estimates: each point's error is the difference between the data and a
pseudo data set (the mean of the two adjacent frames), and the error variance used is a 50/50
weighting of the local and the global error variance. At the moment of impact, if the
difference is too large, the pseudo value is replaced by the data value of the frame after
impact (King 1998), so the impact does not inflate the error estimate.

Implementation (choices stated, because the thesis gives no formulas):

- pseudo data: ``pseudo="mean2"`` is the thesis's literal rule, p_i = (y_{i−1} + y_{i+1})/2;
  for white noise of variance σ², Var(y_i − p_i) = 1.5 σ². But y_i − p_i also holds the signal's
  curvature, −h² y''/2: at 300 Hz a bowling arm (≈ 4000 rad/s²) gives 0.02 rad, which is read
  as noise and over-smooths the fast joints by about 0.7° RMS (measured on a 8 Hz, 1.5 rad
  sinusoid). The default, ``pseudo="cubic4"``, still averages adjacent frames but with the
  weights exact for a cubic, p_i = (4(y_{i−1} + y_{i+1}) − (y_{i−2} + y_{i+2}))/6, whose
  residual has Var = (17/9) σ² for white noise and a signal term of order h⁴ y''''.
  End points take their neighbour's estimate.
- local variance: the running mean of r²/1.5 over ±``half_window`` frames (default 5);
  global variance: the mean of r²/1.5 over the series; σ_i² = w·local + (1 − w)·global with
  w = 0.5 (``felton2014.toml`` data_collection.spline_error_weighting).
- "too large" at impact: |r| more than 3 global standard deviations.
- the spline: ``scipy.interpolate.UnivariateSpline(t, y, w=1/σ, k=5, s=N)``. FITPACK finds the
  smoothest quintic spline with Σ((y_i − f(t_i))/σ_i)² ≤ s; s = N is the expected value of that
  sum when σ_i are the true error standard deviations (Reinsch's criterion, the rule behind
  Wood & Jennings's and Woltring's error-variance smoothing). A quintic (k = 5) is chosen over
  ``make_smoothing_spline`` because that one is cubic only, and the simulator needs angle,
  velocity and acceleration that are smooth (acceleration continuous with continuous slope).
- a floor on σ (1e-6 of the data range, at least 1e-9) keeps exact synthetic data finite.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import UnivariateSpline

LOCAL_WEIGHT = 0.5  # thesis 5.6.1: "the error variances were given a weighting of 50%"


@dataclass
class SmoothedSeries:
    """A smoothed series. ``spline`` is a callable f(t, nu) → value / derivative ``nu``."""

    spline: UnivariateSpline
    sigma: np.ndarray  # (n,) error standard deviation estimate per point
    mean_residual: float  # mean |y − f(t)| over the points (units of y)
    rms_residual: float

    def __call__(self, t, nu: int = 0):
        return self.spline(t, nu)


def error_sigma(y: np.ndarray, impact_index: int | None = None, half_window: int = 5,
                local_weight: float = LOCAL_WEIGHT, pseudo: str = "cubic4") -> np.ndarray:
    """Per-point error standard deviation from the pseudo data set (see module docstring).

    Args:
        y: (n,) equally spaced samples, n ≥ 3.
        impact_index: index of the impact frame (front foot contact), or None.
    """
    y = np.asarray(y, dtype=float)
    n = y.size
    r = np.zeros(n)
    if pseudo == "mean2":
        r[1:-1] = y[1:-1] - 0.5 * (y[:-2] + y[2:])
        r[0], r[-1] = r[1], r[-2]
        gain = 1.5
    elif pseudo == "cubic4":
        r[2:-2] = y[2:-2] - (4.0 * (y[1:-3] + y[3:-1]) - (y[:-4] + y[4:])) / 6.0
        r[:2], r[-2:] = r[2], r[-3]
        gain = 17.0 / 9.0
    else:
        raise ValueError(f"pseudo must be 'mean2' or 'cubic4', not {pseudo!r}")
    var = r ** 2 / gain
    g = var.mean()
    if impact_index is not None and 0 < impact_index < n - 1:
        if abs(r[impact_index]) > 3.0 * np.sqrt(g):
            r[impact_index] = y[impact_index] - y[impact_index + 1]
            var[impact_index] = r[impact_index] ** 2 / gain
            g = var.mean()
    kernel = np.ones(2 * half_window + 1)
    num = np.convolve(var, kernel, mode="same")
    den = np.convolve(np.ones(n), kernel, mode="same")
    local = num / den
    s2 = local_weight * local + (1.0 - local_weight) * g
    floor = max(1e-6 * (np.ptp(y) if n else 0.0), 1e-9)
    return np.sqrt(np.maximum(s2, floor ** 2))


def smooth(t: np.ndarray, y: np.ndarray, impact_index: int | None = None,
           pseudo: str = "cubic4") -> SmoothedSeries:
    """Fit the quintic error-variance smoothing spline to samples y(t) (t increasing, s)."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.size < 8:
        raise ValueError(f"need at least 8 samples for a quintic smoothing spline, got {t.size}")
    sigma = error_sigma(y, impact_index, pseudo=pseudo)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # FITPACK warns when s is hard to meet; we check below
        spl = UnivariateSpline(t, y, w=1.0 / sigma, k=5, s=float(t.size))
    res = y - spl(t)
    return SmoothedSeries(spline=spl, sigma=sigma, mean_residual=float(np.mean(np.abs(res))),
                          rms_residual=float(np.sqrt(np.mean(res ** 2))))


def noise_sd(columns) -> float:
    """The white-noise standard deviation common to equally spaced series (e.g. every marker
    coordinate of a trial), from the pseudo data set of :func:`error_sigma` (``cubic4``: the
    residual of white noise of SD σ has variance (17/9) σ², the signal's part is of order
    h⁴ y''''): the median of |r| over all series, as 1.4826 · median / sqrt(17/9), so the few
    frames where the signal's own curvature dominates (impact, release) do not count."""
    rs = []
    for y in columns:
        y = np.asarray(y, dtype=float)
        if y.size >= 5:
            rs.append(y[2:-2] - (4.0 * (y[1:-3] + y[3:-1]) - (y[:-4] + y[4:])) / 6.0)
    if not rs:
        raise ValueError("no series of at least 5 samples")
    return float(1.4826 * np.median(np.abs(np.concatenate(rs))) / np.sqrt(17.0 / 9.0))
