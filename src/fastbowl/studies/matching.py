"""The matching study of chapter 8: the 119 parameters of section 8.2 and the score of eq 8.3.

A study is a parameter table and a score function. :func:`matching_table` builds the table on a
prepared torque-mode ``Simulator`` (bounds that are offsets or translations are relative to the
bowler's own values); :class:`MatchObjective` runs one simulation per parameter vector and scores
it with ``fastbowl.scoring.score(..., kind="matching")`` (eq 8.3 plus the 8.3.2 penalties, and
the two front-foot-contact rows of :data:`FOOT_PENALTIES`) against
a :class:`~fastbowl.scoring.Recording` (``--performance``: all six components) or
:class:`~fastbowl.scoring.Targets` (``--targets``: the components the targets define).

The table (docs/match.md has it with every bound):

- 10 initial conditions (8.2.1, ``initial`` offsets): COM velocity x, y +-0.1 m/s; trunk angle
  and front ankle, knee and hip angles +-1 deg; their angular velocities +-1 rad/s.
- 91 activation parameters (8.2.3, Table 8.1): 13 profiles x (a0, a1, ts1, tr1, a2, ts2, tr2);
  a0 in [0.25, 0.5] for the co-contracting front ankle, knee and hip, < 0.5 for the bowling
  shoulder; ts1 in [-0.035, 0.25] s ([-0.035, 0.2] s for the bowling shoulder); ts2 is the delay
  after the first ramp's end (the Simulator's layout), so its Table 8.1 bounds ts1 + tr1 ..
  ts1 + tr1 + 0.25 become [0, 0.25] s.
- 10 trunk-function translations (8.2.5, ``trunk_shift``): the thesis's five functions, each
  shifted horizontally +-2 deg of trunk angle and vertically +-2 cm (the three lengths),
  +-7.5 deg (pelvis orientation), +-5 deg (shoulder orientation). The bowler file's sixth
  function, ``hip_shoulder_length`` (the shoulder centre's distance along the trunk from the hip
  centre, model.layout ``lsr``), is held at the bowler's values: the thesis's model has no such
  function and section 8.2.5 gives it no translation, so the 8.2.6 count stays 10.
- 7 passive parameters (8.2.4, ``passive``): the front MTP stiffness and the six bowling-elbow
  parameters of eq 6.17. The thesis prints no bounds for them; fastbowl takes a factor of 2
  either side of the bowler's value. With the bowler's ``front_mtp_model = "locked"`` the MTP
  joint is held at its initial angle and the stiffness has no effect on the run: it stays in the
  table (the 119 of 8.2.6) but :func:`inert_parameters` names it and the match writes the
  bowler's own value back.
- 1 release parameter (8.2.2, ``release``): the bowler's release rule's parameter; the thesis
  prints no window, fastbowl takes +-10 deg about the bowler's shoulder angle (or +-2 m about
  its landing distance).
"""

from __future__ import annotations

import math

import numpy as np

from fastbowl.errors import InputError
from fastbowl.model import layout as L
from fastbowl.muscles.layout import ACTIONS
from fastbowl.scoring import PenaltyRule
from fastbowl.muscles.passive import EL_KD, EL_KS, EL_NAT, EL_P1, EL_P2, EL_P3, MTP_K
from fastbowl.simulate.simulator import ACT_COLUMNS, IC_NAMES
from fastbowl.studies.parameters import Parameter, ParameterTable

DEG = math.pi / 180.0

#: 8.2.1: the initial conditions varied, with their +- bounds (SI)
INITIAL_BOUNDS = {
    "com_vx": (0.1, "m/s"), "com_vy": (0.1, "m/s"),
    "trunk_angle": (DEG, "rad"), "trunk_angular_velocity": (1.0, "rad/s"),
    "front_ankle_angle": (DEG, "rad"), "front_ankle_velocity": (1.0, "rad/s"),
    "front_knee_angle": (DEG, "rad"), "front_knee_velocity": (1.0, "rad/s"),
    "front_hip_angle": (DEG, "rad"), "front_hip_velocity": (1.0, "rad/s"),
}

#: Table 8.1 bounds per activation column (SI: s); ts2 is the delay after ramp 1's end
ACT_BOUNDS = {"a0": (0.0, 1.0), "a1": (0.0, 1.0), "ts1": (-0.035, 0.25), "tr1": (0.07, 0.25),
              "a2": (0.0, 1.0), "ts2": (0.0, 0.25), "tr2": (0.07, 0.25)}
#: the front-leg joints in co-contraction before impact (8.2.3): a0 in [0.25, 0.5]
COCONTRACTION = ("front_ankle", "front_knee", "front_hip")
COCONTRACTION_A0 = (0.25, 0.5)
BOWLING_SHOULDER_A0 = (0.0, 0.5)
BOWLING_SHOULDER_TS1 = (-0.035, 0.2)

#: 8.2.5: (horizontal +- rad of trunk angle, vertical +- in the function's unit, unit)
TRUNK_SHIFT_BOUNDS = {
    "pelvis_orientation": (2 * DEG, 7.5 * DEG, "rad"),
    "shoulder_orientation": (2 * DEG, 5 * DEG, "rad"),
    "pelvis_length": (2 * DEG, 0.02, "m"),
    "shoulder_length": (2 * DEG, 0.02, "m"),
    "trunk_head_length": (2 * DEG, 0.02, "m"),
}
#: the bowler file's function the thesis does not have: held fixed (module docstring)
FIXED_FUNCTIONS = ("hip_shoulder_length",)

#: 8.2.4: the passive parameters varied (name, packed index, unit)
PASSIVE = (("front_mtp_stiffness", MTP_K, "Nm/rad"), ("bowling_elbow_k_es", EL_KS, "Nm/rad"),
           ("bowling_elbow_k_ed", EL_KD, "Nm s/rad"), ("bowling_elbow_p1", EL_P1, "Nm"),
           ("bowling_elbow_p2", EL_P2, "1/rad"), ("bowling_elbow_p3", EL_P3, "rad"),
           ("bowling_elbow_natural_angle", EL_NAT, "rad"))
PASSIVE_FACTOR = 2.0
#: release parameter half-widths (fastbowl's choice: the thesis prints no window)
RELEASE_HALF_WIDTH = {"shoulder_angle": (10 * DEG, "rad"), "landing_distance": (2.0, "m")}

#: the physical range of each kind of value: a bound outside it is an input error
PHYSICAL = {
    "activation_level": (0.0, 1.0),
    "ramp_time": (1e-3, math.inf),
    "delay": (0.0, math.inf),
    "start_time": (-math.inf, math.inf),
    "passive": (0.0, math.inf),
    "shoulder_angle": (0.0, 2 * math.pi),
    "landing_distance": (0.0, math.inf),
}


def _act_kind(col: str) -> str:
    return {"a0": "activation_level", "a1": "activation_level", "a2": "activation_level",
            "tr1": "ramp_time", "tr2": "ramp_time", "ts1": "start_time", "ts2": "delay"}[col]


def activation_bounds(action: str, col: str) -> tuple[float, float, str]:
    """Table 8.1 bounds (SI) of one activation parameter and their source."""
    joint = action.rsplit("_", 1)[0]
    lo, hi = ACT_BOUNDS[col]
    src = "Table 8.1"
    if col == "a0" and joint in COCONTRACTION:
        (lo, hi), src = COCONTRACTION_A0, "Table 8.1 (co-contraction, 8.2.3 text: 0.25-0.5)"
    elif action == "bowling_shoulder_extension" and col == "a0":
        (lo, hi), src = BOWLING_SHOULDER_A0, "8.2.3 (bowling shoulder a0 below 0.5)"
    elif action == "bowling_shoulder_extension" and col == "ts1":
        (lo, hi), src = BOWLING_SHOULDER_TS1, "8.2.3 (bowling shoulder -35 to 200 ms)"
    elif col == "ts2":
        src = "Table 8.1 (ts1 + tr1 .. ts1 + tr1 + 0.25 s, as the delay after ramp 1)"
    return lo, hi, src


def _release_rule(sim) -> str:
    return str(sim.bowler["release"].get("rule", "shoulder_angle"))


def matching_table(sim, overrides: dict | None = None, source: str | None = None) -> ParameterTable:
    """The 119-parameter table of section 8.2 on a prepared torque-mode ``Simulator``.

    ``overrides``: {parameter name: [low, high]} replacing the default bounds (SI units, absolute
    for activation/passive/release values, offsets for initial conditions and translations);
    an unknown name or a bound outside the physical range -> InputError naming ``source``.
    """
    if sim.mode != "torque":
        raise InputError(source, "mode", "matching varies the torque-driven model (mode torque)")
    base = sim._base
    params: list[tuple[Parameter, str]] = []   # (parameter, physical kind or "")

    for name in IC_NAMES:
        if name not in INITIAL_BOUNDS:
            continue
        half, unit = INITIAL_BOUNDS[name]
        params.append((Parameter(f"initial.{name}", unit, -half, half, "initial",
                                 (IC_NAMES.index(name),), source="8.2.1 (offset from the bowler's "
                                 "[initial] value)"), ""))
    act = base["act"]
    for r, action in enumerate(ACTIONS):
        for c, col in enumerate(ACT_COLUMNS):
            lo, hi, src = activation_bounds(action, col)
            params.append((Parameter(f"activations.{action}.{col}", "s" if col.startswith("t") else "-",
                                     lo, hi, "activations", (r, c), source=src), _act_kind(col)))
    for fname, (h, v, unit) in TRUNK_SHIFT_BOUNDS.items():
        f = L.FUNC_SOURCES.index(fname)
        params.append((Parameter(f"trunk_shift.{fname}.horizontal", "rad", -h, h, "trunk_shift",
                                 (f, 0), source="8.2.5 (translation along the trunk angle)"), ""))
        params.append((Parameter(f"trunk_shift.{fname}.vertical", unit, -v, v, "trunk_shift",
                                 (f, 1), source="8.2.5 (translation of the function's value)"), ""))
    pas = base["pas"]
    for pname, idx, unit in PASSIVE:
        val = float(pas[idx])
        if not (math.isfinite(val) and val > 0):
            raise InputError(sim.bowler.path, f"torque.passive.{pname}",
                             f"must be > 0 to be matched (bounds are a factor {PASSIVE_FACTOR:g} "
                             f"either side), got {val}")
        params.append((Parameter(f"passive.{pname}", unit, val / PASSIVE_FACTOR,
                                 val * PASSIVE_FACTOR, "passive", (idx,),
                                 source=f"8.2.4 (no bounds printed: the bowler's value /x "
                                 f"{PASSIVE_FACTOR:g})"), "passive"))
    rule = _release_rule(sim)
    half, unit = RELEASE_HALF_WIDTH[rule]
    rv = float(base["release_par"][0])
    params.append((Parameter(f"release.{rule}", unit, rv - half, rv + half, "release",
                             source="8.2.2 (no window printed: the bowler's value +- "
                             f"{half / DEG if unit == 'rad' else half:g} {'deg' if unit == 'rad' else unit})"),
                   rule))

    overrides = dict(overrides or {})
    names = [p.name for p, _ in params]
    unknown = sorted(set(overrides) - set(names))
    if unknown:
        raise InputError(source, unknown[0], "unknown matching parameter (names: docs/match.md)")
    out = []
    for p, kind in params:
        lo, hi = p.low, p.high
        if p.name in overrides:
            b = overrides[p.name]
            ok = (isinstance(b, (list, tuple)) and len(b) == 2
                  and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in b))
            if not ok or not all(math.isfinite(v) for v in b) or not b[0] < b[1]:
                raise InputError(source, p.name, f"expected [low, high] with low < high, got {b!r}")
            lo, hi = float(b[0]), float(b[1])
            src = f"{source or 'override'}"
        else:
            src = p.source
        if kind:
            plo, phi = PHYSICAL[kind]
            if lo < plo or hi > phi:
                raise InputError(source, p.name, f"bounds [{lo:g}, {hi:g}] outside the physical "
                                 f"range [{plo:g}, {phi:g}] of a {kind.replace('_', ' ')}")
        out.append(Parameter(p.name, p.unit, lo, hi, p.argument, p.index, source=src))
    return ParameterTable(out)


def inert_parameters(sim, table: ParameterTable) -> list[int]:
    """Indices of parameters that do not act on this bowler's run: the front MTP stiffness when
    the bowler locks the MTP (``[torque.passive] front_mtp_model = "locked"``)."""
    model = str(sim.bowler["torque"].get("passive", {}).get("front_mtp_model", "spring"))
    if model != "locked":
        return []
    return [i for i, p in enumerate(table) if p.name == "passive.front_mtp_stiffness"]


def bowler_outside(sim, table: ParameterTable) -> dict[str, float]:
    """The parameters whose bowler value lies outside the table's bounds (name -> value)."""
    x = table.base_values(sim)
    b = table.bounds
    return {p.name: float(v) for p, v, (lo, hi) in zip(table, x, b) if not lo <= v <= hi}


#: penalties added to 8.3.2 (fastbowl's, the thesis prints none): the thesis's FFC is the first
#: frame with the ground reaction above 25 N (5.5.1) and its bowler lands mid-foot first (10.1.1).
#: The initial-condition offsets (8.2.1) turn the foot about the toe; these rows keep the run's
#: start a front foot contact: under 25 N at t = 0 and the heel not yet touching (with the
#: built-in foot, under 25 N at t = 0 lands the MTP before the heel: docs/front-foot.md).
FFC_FORCE_N = 25.0
FOOT_PENALTIES = (
    PenaltyRule("ffc_vertical_force_excess_N", "N", 0.0, 1.0, "5.5.1 (fastbowl)", False,
                f"front vertical force at t = 0 above {FFC_FORCE_N:g} N (1 % per N)"),
    PenaltyRule("ffc_heel_force_N", "N", 0.0, 1.0, "10.1.1 (fastbowl)", False,
                "front heel already loaded at t = 0 (1 % per N)"),
)


def foot_quantities(result) -> dict[str, float]:
    """The quantities of :data:`FOOT_PENALTIES` from a run's first output sample."""
    f0 = float(np.asarray(result.grf["front_total"])[0, 1])
    h0 = float(np.asarray(result.grf["front_heel"])[0, 1])
    return {"ffc_vertical_force_excess_N": max(0.0, f0 - FFC_FORCE_N),
            "ffc_heel_force_N": max(0.0, h0)}


class MatchObjective:
    """``fun(x) -> (score %, components)`` for ``fastbowl.optimise.minimize``: one torque-driven
    run with the table's values, scored by eq 8.3 (+ 8.3.2 penalties) against ``against``.

    Picklable (the Simulator rebuilds on unpickling): a worker builds the model once."""

    def __init__(self, sim, table: ParameterTable, against):
        self.sim = sim
        self.table = table
        self.against = against

    def evaluate(self, x, observe: str = "summary"):
        """(result, score dict) of the run with values x."""
        from fastbowl.scoring import apply_penalties, score

        r = self.sim.run(**self.table.kwargs(x, self.sim), observe=observe)
        s = score(r, self.against, "matching")
        q = foot_quantities(r)
        total, per = apply_penalties(q, FOOT_PENALTIES)
        s["penalties"] = {**s["penalties"], **per}
        s["penalty_quantities"] = {**s["penalty_quantities"], **q}
        s["penalty_percent"] += total
        s["score_percent"] += total
        s["penalties_incurred"] = any(v != 0.0 for v in s["penalties"].values())
        return r, s

    def __call__(self, x):
        try:
            r, s = self.evaluate(x)
        except (FloatingPointError, ValueError, ZeroDivisionError):
            return math.inf, {}
        if r.summary.get("status") != "ok" or not math.isfinite(s["score_percent"]):
            return math.inf, {}
        comps = {k: float(s[k]) for k in s.get("components_used", []) if s.get(k) is not None}
        comps["penalty_percent"] = float(s["penalty_percent"])
        return float(s["score_percent"]), comps
