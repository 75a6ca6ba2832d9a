"""The penalties of sections 7.3.2, 8.3.2 and 9.2.1 as data, and the function that applies them.

A table is a tuple of :class:`PenaltyRule` rows: a penalty quantity (a name that
:func:`penalty_quantities` returns), the bound it may reach freely, and the penalty per unit
beyond it. The quantities of the simulation itself (foot movement, bouncing, wobbling masses,
Table 8.2 ranges) are computed in one place, ``fastbowl.simulate.penalties``: they are already
the excess over the thesis's limit (0 inside it), so their rows have bound 0 and name the limit
in ``note``. :func:`penalty_quantities` adds the five this layer needs: whether the ball was
released, the peak bowling-shoulder and bowling-wrist angular velocities (9.2.1), and the front
foot's vertical and heel force at t = 0 (:data:`FFC_FORCE_N`; the matching rows of
:func:`foot_contact_rows`).

Signs: in determination and matching the penalty is added to the score (% per unit, positive);
in the optimisations of chapter 9 it is added to the objective, the ball release speed (m/s per
unit, negative). Where the thesis prints no size the row says ``printed=False`` and the size is
fastbowl's choice, a keyword argument of the table's function.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from fastbowl.performance.forceplates import CONTACT_THRESHOLD_N
from fastbowl.simulate.penalties import (ANGLE_BOUNDS_DEG, FOOT_HORIZONTAL_LIMIT_M,
                                         FOOT_VERTICAL_LIMIT_M, WOBBLING_LIMITS_M, penalties)

#: chosen sizes where the thesis prints none (7.3.2 gives the limits, not the penalty per unit)
FOOT_PER_M = 1000.0          # 1 % per mm of foot movement beyond 6 cm / 9 cm
WOBBLING_PER_M = 1000.0      # 1 % per mm of wobbling-mass displacement beyond its limit
TAKE_OFF_PERCENT = 10.0      # per time the front foot leaves the ground after first contact
OFF_GROUND_PERCENT = 10.0    # front foot off the ground at release
NOT_RELEASED_PERCENT = 100.0  # the run ended (max_time or divergence) without releasing
#: printed sizes
JOINT_PER_DEG_MATCHING = 1.0          # 8.3.2: 1 % per degree beyond Table 8.2
JOINT_PER_DEG_OPTIMISATION = -1.0     # 9.2.1: -1 per degree beyond Table 8.2
ANGULAR_VELOCITY_PER_DEG_S = -1.0     # 9.2.1: -1 per deg/s beyond the matched run's peak

#: the thesis's front foot contact: the first frame with the vertical force above 25 N (5.5.1)
FFC_FORCE_N = CONTACT_THRESHOLD_N
FFC_PER_N = 1.0             # 1 % per N of front vertical force over 25 N / of heel force at t = 0

#: joints whose peak angular velocity 9.2.1 caps
CAPPED_JOINTS = ("bowling_shoulder", "bowling_wrist")


@dataclass(frozen=True)
class PenaltyRule:
    """One row: penalty = per_unit * max(0, quantity - bound).

    quantity: key of :func:`penalty_quantities`; unit: its unit; bound: in that unit; per_unit:
    penalty per unit beyond (% or m/s of ball speed); source: thesis section; printed: whether
    the thesis prints this size (False = fastbowl's choice, a parameter); note: the limit or why.
    """

    quantity: str
    unit: str
    bound: float
    per_unit: float
    source: str
    printed: bool
    note: str = ""

    def penalty(self, value: float) -> float:
        return self.per_unit * max(0.0, float(value) - self.bound)


def _foot_and_wobbling(foot_per_m, wobbling_per_m, take_off, off_ground, not_released):
    rows = [
        PenaltyRule("foot_vertical_excess_m", "m", 0.0, foot_per_m, "7.3.2", False,
                    f"front ankle beyond {FOOT_VERTICAL_LIMIT_M} m vertically from first contact"),
        PenaltyRule("foot_horizontal_excess_m", "m", 0.0, foot_per_m, "7.3.2", False,
                    f"front ankle beyond {FOOT_HORIZONTAL_LIMIT_M} m horizontally from first contact"),
        PenaltyRule("foot_take_offs", "count", 0.0, take_off, "7.3.2", False,
                    "the front foot 'bounces' out of contact and back"),
        PenaltyRule("foot_off_ground_at_end", "0/1", 0.0, off_ground, "7.3.2", False,
                    "the front foot is not in contact at release"),
    ]
    for seg, lim in WOBBLING_LIMITS_M.items():
        rows.append(PenaltyRule(f"wobbling_{seg}_excess_m", "m", 0.0, wobbling_per_m, "7.3.2", False,
                                f"{seg} wobbling mass displaced beyond {lim} m"))
    rows.append(PenaltyRule("not_released", "0/1", 0.0, not_released, "none (fastbowl)", False,
                            "the run ended without releasing the ball (not in the thesis: its "
                            "runs always released)"))
    return rows


def _joint_rows(per_deg, source, printed=True):
    out = []
    for joint, (lo, hi) in ANGLE_BOUNDS_DEG.items():
        rng = ", ".join(([] if lo is None else [f">= {lo:g} deg"]) + ([] if hi is None else [f"<= {hi:g} deg"]))
        out.append(PenaltyRule(f"{joint}_beyond_range_deg", "deg", 0.0, per_deg, source, printed,
                               f"Table 8.2: {joint} {rng}"))
    return out


def determination_table(*, foot_per_m: float = FOOT_PER_M, wobbling_per_m: float = WOBBLING_PER_M,
                        take_off_percent: float = TAKE_OFF_PERCENT,
                        off_ground_percent: float = OFF_GROUND_PERCENT,
                        not_released_percent: float = NOT_RELEASED_PERCENT) -> tuple[PenaltyRule, ...]:
    """7.3.2 (angle-driven parameter determination): foot, bouncing, contact at release, wobbling."""
    return tuple(_foot_and_wobbling(foot_per_m, wobbling_per_m, take_off_percent,
                                    off_ground_percent, not_released_percent))


def foot_contact_rows(per_n: float = FFC_PER_N) -> tuple[PenaltyRule, ...]:
    """fastbowl's two matching rows (the thesis prints none): the run's start must be a front
    foot contact. The thesis's FFC is the first frame with the vertical force above 25 N (5.5.1)
    and its bowler lands mid-foot first (10.1.1); the 8.2.1 initial-condition offsets turn the
    foot about the toe, so without these rows a match may start inside the contact (with the
    built-in foot, under 25 N at t = 0 lands the MTP before the heel: docs/front-foot.md)."""
    return (
        PenaltyRule("ffc_vertical_force_excess_N", "N", 0.0, per_n, "5.5.1 (fastbowl)", False,
                    f"front vertical force at t = 0 above {FFC_FORCE_N:g} N (1 % per N)"),
        PenaltyRule("ffc_heel_force_N", "N", 0.0, per_n, "10.1.1 (fastbowl)", False,
                    "front heel already loaded at t = 0 (1 % per N)"),
    )


def matching_table(*, joint_per_deg: float = JOINT_PER_DEG_MATCHING, ffc_per_n: float = FFC_PER_N,
                   **sizes) -> tuple[PenaltyRule, ...]:
    """8.3.2 (torque-driven matching): the rows of 7.3.2, 1 % per degree beyond Table 8.2, and
    the two front-foot-contact rows of :func:`foot_contact_rows` (fastbowl's).
    ``sizes``: the keyword arguments of :func:`determination_table`."""
    return (determination_table(**sizes) + tuple(_joint_rows(joint_per_deg, "8.3.2"))
            + foot_contact_rows(ffc_per_n))


def optimisation_table(shoulder_peak_deg_s: float, wrist_peak_deg_s: float, *,
                       joint_per_deg: float = JOINT_PER_DEG_OPTIMISATION,
                       angular_velocity_per_deg_s: float = ANGULAR_VELOCITY_PER_DEG_S) -> tuple[PenaltyRule, ...]:
    """9.2.1 (optimisation for ball speed; penalties in m/s of ball speed, negative): -1 per degree
    beyond Table 8.2, -1 per deg/s of bowling-shoulder / bowling-wrist angular velocity over the
    matched run's peaks (``*_peak_deg_s``: :func:`angular_velocity_peaks` of that run)."""
    rows = _joint_rows(joint_per_deg, "9.2.1")
    for joint, peak in zip(CAPPED_JOINTS, (shoulder_peak_deg_s, wrist_peak_deg_s)):
        rows.append(PenaltyRule(f"{joint}_peak_angular_velocity_deg_s", "deg/s", float(peak),
                                angular_velocity_per_deg_s, "9.2.1", True,
                                f"peak |d{joint}/dt| of the matched run ({peak:.1f} deg/s)"))
    return tuple(rows)


def apply_penalties(quantities: Mapping[str, float], table: Sequence[PenaltyRule]) -> tuple[float, dict[str, float]]:
    """(total, quantity -> penalty) of ``table`` applied to a penalty-quantity dict.

    Every row's quantity must be in ``quantities`` (KeyError naming it otherwise)."""
    per = {}
    for row in table:
        if row.quantity not in quantities:
            raise KeyError(f"penalty quantity {row.quantity!r} not computed")
        per[row.quantity] = row.penalty(quantities[row.quantity])
    return float(sum(per.values())), per


def angular_velocity_peaks(time, joint_angles: Mapping[str, np.ndarray], t_end: float,
                           joints: Sequence[str] = CAPPED_JOINTS) -> dict[str, float]:
    """Peak |d theta / dt| (deg/s) of each joint's anatomical angle over [0, t_end].

    ``time`` (n,) s; ``joint_angles``: name -> (n,) rad (unwrapped first: hips and shoulders are
    reduced to [0, 2 pi) per sample). Derivative: np.gradient (second-order central differences
    inside, one-sided at the ends) on the output samples. Keys ``<joint>_peak_angular_velocity_deg_s``.
    """
    t = np.asarray(time, dtype=float)
    upto = t <= t_end + 1e-12
    out = {}
    for j in joints:
        a = np.unwrap(np.asarray(joint_angles[j], dtype=float)[upto])
        w = np.gradient(a, t[upto]) if a.size >= 2 else np.zeros(1)
        out[f"{j}_peak_angular_velocity_deg_s"] = math.degrees(float(np.abs(w).max()))
    return out


def end_time(result) -> float:
    """The end of the scored phase (s): the release, or for a run that did not release its end."""
    if result.release_time is not None:
        return float(result.release_time)
    return float(result.summary.get("end_time_s", result.time[-1]))


def penalty_quantities(result) -> dict[str, float]:
    """Every penalty quantity of a simulation result over FFC -> release (or the run's end):
    ``fastbowl.simulate.penalties.penalties`` plus ``not_released`` (0/1) and the peak angular
    velocities of :data:`CAPPED_JOINTS` and :func:`foot_contact_quantities`."""
    t_end = end_time(result)
    out = dict(penalties(result, t_end))
    out["not_released"] = 0.0 if result.release_time is not None else 1.0
    out.update(angular_velocity_peaks(result.time, result.joint_angles, t_end))
    out.update(foot_contact_quantities(result))
    return out


def foot_contact_quantities(result) -> dict[str, float]:
    """The quantities of :func:`foot_contact_rows` from a run's first output sample (N): the
    front vertical force above :data:`FFC_FORCE_N`, and the heel's vertical force."""
    f0 = float(np.asarray(result.grf["front_total"])[0, 1])
    h0 = float(np.asarray(result.grf["front_heel"])[0, 1])
    return {"ffc_vertical_force_excess_N": max(0.0, f0 - FFC_FORCE_N),
            "ffc_heel_force_N": max(0.0, h0)}
