"""One time base for a simulation and a recording: the recording's own samples.

The recorded series are never resampled: the ground reaction is compared at the analog samples
of ``grf.csv``, the angles at the marker frames of ``angles.csv`` (both seconds from front foot
contact). The simulation's output series are linearly interpolated onto those samples.

The window is the recorded samples with 0 <= t <= t_end, where

    t_end = min(recorded release, last simulated output sample at or before the simulated release)

so neither series is extrapolated: a simulation that releases early is compared up to its
release (its output ends there), one that releases late up to the recorded release (the
recording's phase ends there). The difference in duration is scored by S5 (matching), and in
determination the release parameter lies inside the recorded release window (7.2.2.2), so the
simulated release is never later than the recorded one. The thesis sums over its own N =
(t_BR - t_FFC) / intstep integration steps; averaging over the recorded samples weighs every
recorded sample once whatever the integrator did.
"""

from __future__ import annotations

import numpy as np

#: a recorded sample within this of t_end (s) still belongs to the window (float round-off of
#: times written as text)
TIME_TOLERANCE_S = 1e-9


def window_end(sim_time, sim_release_s: float | None, rec_release_s: float) -> float:
    """t_end (s) of the common window: see the module docstring.

    ``sim_time``: (n,) simulated output times (s); ``sim_release_s``: the simulated release time,
    or None for a run that did not release (its last sample ends it).
    """
    t = np.asarray(sim_time, dtype=float)
    last = float(t[-1]) if sim_release_s is None else float(t[t <= sim_release_s + TIME_TOLERANCE_S][-1])
    return min(last, float(rec_release_s))


def in_window(rec_time, t_end: float) -> np.ndarray:
    """Boolean mask of the recorded samples in [0, t_end] (s)."""
    t = np.asarray(rec_time, dtype=float)
    return (t >= -TIME_TOLERANCE_S) & (t <= t_end + TIME_TOLERANCE_S)


def resample(sim_time, values, rec_time, hold: bool = False) -> np.ndarray:
    """Linear interpolation of a simulated series onto recorded times.

    ``values``: (n,) or (n, k) on ``sim_time`` (n,); ``rec_time``: (m,) inside
    [sim_time[0], sim_time[-1]]: no extrapolation (ValueError), unless ``hold``, which holds the
    first/last simulated value outside (only for a run that ended before the first recorded
    sample, see :func:`window`). Returns (m,) or (m, k).
    """
    ts = np.asarray(sim_time, dtype=float)
    tr = np.asarray(rec_time, dtype=float)
    v = np.asarray(values, dtype=float)
    if not hold and tr.size and (tr[0] < ts[0] - TIME_TOLERANCE_S or tr[-1] > ts[-1] + TIME_TOLERANCE_S):
        raise ValueError(f"recorded times [{tr[0]}, {tr[-1]}] s outside the simulated "
                         f"[{ts[0]}, {ts[-1]}] s: no extrapolation")
    if v.ndim == 1:
        return np.interp(tr, ts, v)
    return np.column_stack([np.interp(tr, ts, v[:, k]) for k in range(v.shape[1])])


def resample_angle(sim_time, angle, rec_time, hold: bool = False) -> np.ndarray:
    """:func:`resample` for an angle (rad): unwrapped first, so a 2 pi wrap between two output
    samples (hips and shoulders are reduced to [0, 2 pi) per sample) is not interpolated across."""
    return resample(sim_time, np.unwrap(np.asarray(angle, dtype=float)), rec_time, hold)


def window(rec_time, t_end: float) -> tuple[np.ndarray, bool]:
    """(mask of the recorded samples in the window [0, t_end], hold).

    A run that ended before the first recorded sample of the phase is compared at that one
    sample, its last state held (``hold`` True): it is scored, not refused."""
    m = in_window(rec_time, t_end)
    if m.any():
        return m, False
    m = np.zeros(np.shape(rec_time), dtype=bool)
    m[int(np.argmax(np.asarray(rec_time) >= -TIME_TOLERANCE_S))] = True
    return m, True
