"""Seven-parameter activation profile (thesis eqs 4.13-4.15; conventions.md section 9).

Packed row (float64[7], Appendix 11 column order): ``a0, a1, ts1, tr1, a2, ts2, tr2``

- a0: level before the first ramp; a1: level after it; a2: final level (-, 0..1).
- ts1: start of ramp 1 (s from front foot contact); tr1: its duration (s).
- ts2: DELAY (s) from the END of ramp 1 to the start of ramp 2; tr2: duration of ramp 2 (s).
  So ramp 2 runs over [ts1 + tr1 + ts2, ts1 + tr1 + ts2 + tr2]. This reading follows from the
  Table 8.1 bounds (ts2 in ts1 + tr1 .. ts1 + tr1 + 0.25 s) and Appendix 11, where 10 of 13 rows
  read as absolute times would start ramp 2 before ramp 1 ended.

Each ramp is a + (b - a) S(z), S(z) = z^3 (6 z^2 - 15 z + 10), z = (t - t_i) / (t_f - t_i): the
quintic of Yeadon and Hiley (2000) with zero velocity and acceleration at both ends. S covers the
thesis's ramp up (A = S) and ramp down (A = 1 - S). A ramp of zero (or negative) duration is a step.
"""

from __future__ import annotations

from numba import njit

from fastbowl.errors import InputError
from fastbowl.model import layout as L

A0, A1, TS1, TR1, A2, TS2, TR2 = range(L.N_ACT_PAR)
COLUMNS = L.ACTIVATION_COLUMNS
ACT_NCOL = L.N_ACT_PAR

#: Joint actions whose a0 is bounded to the co-contraction range of Table 8.1 (front ankle, knee, hip).
COCONTRACTION_ACTIONS = (
    "front_ankle_dorsiflexion", "front_ankle_plantarflexion", "front_knee_flexion",
    "front_knee_extension", "front_hip_flexion", "front_hip_extension",
)


@njit(cache=True)
def quintic(z):
    """S(z) = z^3 (6 z^2 - 15 z + 10), clipped to 0 for z <= 0 and 1 for z >= 1."""
    if z <= 0.0:
        return 0.0
    if z >= 1.0:
        return 1.0
    return z * z * z * (z * (6.0 * z - 15.0) + 10.0)


@njit(cache=True)
def _ramp(t, start, duration, a, b):
    if t < start:
        return a
    if duration <= 0.0 or t >= start + duration:
        return b
    return a + (b - a) * quintic((t - start) / duration)


@njit(cache=True)
def activation_level(t, row):
    """Activation A(t) (-) at time t (s from FFC) for one packed profile row (float64[7])."""
    end1 = row[TS1] + row[TR1]
    if t < end1:
        return _ramp(t, row[TS1], row[TR1], row[A0], row[A1])
    return _ramp(t, end1 + row[TS2], row[TR2], row[A1], row[A2])


# ---- Table 8.1 bounds (Python side) -------------------------------------------------------------

_EPS = 1e-9


def activation_bounds(action: str) -> dict[str, tuple[float, float]]:
    """Table 8.1 bounds (section 8.2.3) for one joint action, as {column: (low, high)}.

    a0, a1, a2 in 0..1 (a0 in 0.25..0.5 for the co-contracting front ankle, knee and hip; a0 <= 0.5
    for the bowling shoulder), ts1 in -0.035..0.25 s (-0.035..0.2 s for the bowling shoulder),
    tr1 and tr2 in 0.07..0.25 s (70 ms minimum ramp, Freund and Budingen 1978), ts2 (the delay
    after ramp 1) in 0..0.25 s.
    """
    b = {"a0": (0.0, 1.0), "a1": (0.0, 1.0), "ts1": (-0.035, 0.25), "tr1": (0.07, 0.25),
         "a2": (0.0, 1.0), "ts2": (0.0, 0.25), "tr2": (0.07, 0.25)}
    if action in COCONTRACTION_ACTIONS:
        b["a0"] = (0.25, 0.5)
    if action == "bowling_shoulder_extension":
        b["a0"] = (0.0, 0.5)
        b["ts1"] = (-0.035, 0.2)
    return b


def check_activation_bounds(action: str, values: dict, source: str | None = None,
                            allow_out_of_bounds: bool = False) -> list[str]:
    """Check one profile (``values`` maps the seven column names to numbers) against Table 8.1.

    Raises :class:`~fastbowl.errors.InputError` naming the joint action and parameter for the first
    violation, unless ``allow_out_of_bounds``; then returns the list of violation messages.
    """
    problems = []
    for name, (lo, hi) in activation_bounds(action).items():
        v = float(values[name])
        if not (lo - _EPS <= v <= hi + _EPS):
            msg = f"{v:g} is outside the Table 8.1 bounds {lo:g}..{hi:g} for {action}"
            if not allow_out_of_bounds:
                raise InputError(source, f"torque.activations.{action}.{name}",
                                 msg + " (use --allow-out-of-bounds to run anyway)")
            problems.append(f"{action}.{name}: {msg}")
    return problems
