"""The matching study of chapter 8: the 119 parameters of section 8.2 and the score of eq 8.3.

A study is a parameter table and a score function. :func:`matching_table` builds the table on a
prepared torque-mode ``Simulator``. The bounds that 8.2 gives relative to a value (the initial
conditions, the trunk-function translations) and the windows fastbowl chooses for the passive
and release values are anchored to the bowler file's ``[anchors]`` (the printed or determined
values, kept by every match), never to the bowler's current values: a re-match searches the
same box as the first match (:func:`anchored_centres`). A bowler without ``[anchors]`` anchors
at its own values, and the first match writes them there. :class:`MatchObjective` runs one simulation per parameter vector and scores
it with ``fastbowl.scoring.score(..., kind="matching")`` (eq 8.3 plus the 8.3.2 penalties and
fastbowl's two front-foot-contact rows, ``fastbowl.scoring.foot_contact_rows``) against
a :class:`~fastbowl.scoring.Recording` (``--performance``: all six components) or
:class:`~fastbowl.scoring.Targets` (``--targets``: the components the targets define).

The table (docs/match.md has it with every bound):

- 10 initial conditions (8.2.1, ``initial`` offsets from the bowler's value; the box is the
  anchor's): COM velocity x, y +-0.1 m/s; trunk angle and front ankle, knee and hip angles
  +-1 deg; their angular velocities +-1 rad/s.
- 91 activation parameters (8.2.3, Table 8.1): 13 profiles x (a0, a1, ts1, tr1, a2, ts2, tr2);
  a0 in [0.25, 0.5] for the co-contracting front ankle, knee and hip, < 0.5 for the bowling
  shoulder; ts1 in [-0.035, 0.25] s ([-0.035, 0.2] s for the bowling shoulder); ts2 is the delay
  after the first ramp's end (the Simulator's layout), so its Table 8.1 bounds ts1 + tr1 ..
  ts1 + tr1 + 0.25 become [0, 0.25] s.
- 10 trunk-function translations (8.2.5, ``trunk_shift``): the thesis's five functions, each
  shifted horizontally +-2 deg of trunk angle and vertically +-2 cm (the three lengths),
  +-7.5 deg (pelvis orientation), +-5 deg (shoulder orientation) from the anchor's function
  (``[anchors]`` holds the bowler's function's translation from it). The bowler file's sixth
  function, ``hip_shoulder_length`` (the shoulder centre's distance along the trunk from the hip
  centre, model.layout ``lsr``), is held at the bowler's values: the thesis's model has no such
  function and section 8.2.5 gives it no translation, so the 8.2.6 count stays 10.
- 7 passive parameters (8.2.4, ``passive``): the front MTP stiffness and the six bowling-elbow
  parameters of eq 6.17. The thesis prints no bounds for them; fastbowl takes a factor of 2
  either side of the anchor (the printed value). With the bowler's ``front_mtp_model = "locked"`` the MTP
  joint is held at its initial angle and the stiffness has no effect on the run: it stays in the
  table (the 119 of 8.2.6) but :func:`inert_parameters` names it and the match writes the
  bowler's own value back.
- 1 release parameter (8.2.2, ``release``): the bowler's release rule's parameter; the thesis
  prints no window, fastbowl takes +-10 deg about the anchor's shoulder angle (or +-2 m about
  its landing distance).
"""

from __future__ import annotations

import math

import numpy as np

from fastbowl.errors import InputError
from fastbowl.model import layout as L
from fastbowl.muscles.layout import ACTIONS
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


#: the parameters whose bounds are anchored (their name prefixes); activations are absolute
ANCHORED = ("initial.", "trunk_shift.", "passive.", "release.")


def _initial_value(ini: dict, name: str) -> tuple[float, float]:
    """(the bowler file's value, sign of the offset) of ``initial.<name>``: an offset d of the
    parameter moves the file's value by sign * d (anatomical joint offsets, q-values in the file)."""
    if name in ("com_vx", "com_vy"):
        return float(ini["com_velocity"][0 if name == "com_vx" else 1]), 1.0
    if name in ("trunk_angle", "trunk_angular_velocity"):
        return float(ini[name]), 1.0
    joint, key = name.rsplit("_", 1)  # key: angle or velocity
    return float(ini.get("joints", {}).get(joint, {}).get(key, 0.0)), float(L.ANATOMICAL_TO_Q[joint][0])


def bowler_anchors(bowler) -> dict[str, float]:
    """The bowler file's ``[anchors] values`` (parameter name -> value; docs/match.md)."""
    return {str(k): float(v) for k, v in bowler.get("anchors", {}).get("values", {}).items()}


def current_values(sim, name: str) -> float:
    """The bowler's own value of an anchored parameter, in the anchor's units: the file's
    [initial] value, the function's translation (0: the functions are the file's), the passive or
    release value."""
    base = sim._base
    kind, rest = name.split(".", 1)
    if kind == "initial":
        return _initial_value(sim.bowler["initial"], rest)[0]
    if kind == "trunk_shift":
        return 0.0
    if kind == "passive":
        return float(base["pas"][dict((n, i) for n, i, _ in PASSIVE)[rest]])
    return float(base["release_par"][0])


def anchored_centres(sim, names) -> dict[str, float]:
    """The centre of each anchored parameter's bounds, in the parameter's own space.

    With an anchor A (``[anchors] values``): ``initial.*`` sign * (A - the file's value) (an
    offset); ``trunk_shift.*`` -A (A is the file's function's translation from the anchor's, so
    the offset -A restores the anchor); ``passive.*`` and ``release.*`` A. Without one, the
    bowler's own value (0 for offsets and translations)."""
    anchors = bowler_anchors(sim.bowler)
    out = {}
    for name in names:
        kind, rest = name.split(".", 1)
        cur = current_values(sim, name)
        a = anchors.get(name)
        if kind == "initial":
            _, sign = _initial_value(sim.bowler["initial"], rest)
            out[name] = 0.0 if a is None else sign * (a - cur)
        elif kind == "trunk_shift":
            out[name] = 0.0 if a is None else -a
        else:
            out[name] = cur if a is None else a
    return out


def anchors_after(sim, table: ParameterTable, x) -> dict[str, float]:
    """The ``[anchors] values`` a matched bowler file carries: the bowler's anchors where it has
    them, else its values before this match; each trunk-function translation plus this match's."""
    anchors = bowler_anchors(sim.bowler)
    out = {}
    for p, v in zip(table, np.asarray(x, dtype=float)):
        if not p.name.startswith(ANCHORED):
            continue
        a = anchors.get(p.name)
        if p.name.startswith("trunk_shift."):
            out[p.name] = (0.0 if a is None else a) + float(v)
        else:
            out[p.name] = current_values(sim, p.name) if a is None else a
    return out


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
    anchors = bowler_anchors(sim.bowler)
    known = ([f"initial.{n}" for n in IC_NAMES if n in INITIAL_BOUNDS]
             + [f"trunk_shift.{f}.{d}" for f in TRUNK_SHIFT_BOUNDS for d in ("horizontal", "vertical")]
             + [f"passive.{n}" for n, _, _ in PASSIVE] + [f"release.{_release_rule(sim)}"])
    bad = sorted(set(anchors) - set(known))
    if bad:
        raise InputError(sim.bowler.path, f"anchors.values.{bad[0]}",
                         "not an anchored matching parameter (names: docs/match.md)")
    centre = anchored_centres(sim, known)
    held = ("anchored to [anchors]" if anchors else "anchored to the bowler's own values "
            "(no [anchors])")

    for name in IC_NAMES:
        if name not in INITIAL_BOUNDS:
            continue
        half, unit = INITIAL_BOUNDS[name]
        c = centre[f"initial.{name}"]
        params.append((Parameter(f"initial.{name}", unit, c - half, c + half, "initial",
                                 (IC_NAMES.index(name),), source="8.2.1 (offset from the bowler's "
                                 f"[initial] value; the +- box {held})"), ""))
    act = base["act"]
    for r, action in enumerate(ACTIONS):
        for c, col in enumerate(ACT_COLUMNS):
            lo, hi, src = activation_bounds(action, col)
            params.append((Parameter(f"activations.{action}.{col}", "s" if col.startswith("t") else "-",
                                     lo, hi, "activations", (r, c), source=src), _act_kind(col)))
    for fname, (h, v, unit) in TRUNK_SHIFT_BOUNDS.items():
        f = L.FUNC_SOURCES.index(fname)
        ch, cv = centre[f"trunk_shift.{fname}.horizontal"], centre[f"trunk_shift.{fname}.vertical"]
        params.append((Parameter(f"trunk_shift.{fname}.horizontal", "rad", ch - h, ch + h,
                                 "trunk_shift", (f, 0), source="8.2.5 (translation along the trunk "
                                 f"angle; {held})"), ""))
        params.append((Parameter(f"trunk_shift.{fname}.vertical", unit, cv - v, cv + v,
                                 "trunk_shift", (f, 1), source="8.2.5 (translation of the "
                                 f"function's value; {held})"), ""))
    for pname, idx, unit in PASSIVE:
        val = centre[f"passive.{pname}"]
        if not (math.isfinite(val) and val > 0):
            where = (f"anchors.values.passive.{pname}" if f"passive.{pname}" in anchors
                     else f"torque.passive.{pname}")
            raise InputError(sim.bowler.path, where,
                             f"must be > 0 to be matched (bounds are a factor {PASSIVE_FACTOR:g} "
                             f"either side), got {val}")
        params.append((Parameter(f"passive.{pname}", unit, val / PASSIVE_FACTOR,
                                 val * PASSIVE_FACTOR, "passive", (idx,),
                                 source=f"8.2.4 (no bounds printed: the anchor {val:g} /x "
                                 f"{PASSIVE_FACTOR:g}; {held})"), "passive"))
    rule = _release_rule(sim)
    half, unit = RELEASE_HALF_WIDTH[rule]
    rv = centre[f"release.{rule}"]
    params.append((Parameter(f"release.{rule}", unit, rv - half, rv + half, "release",
                             source=f"8.2.2 (no window printed: the anchor {rv:g} +- "
                             f"{half / DEG if unit == 'rad' else half:g} {'deg' if unit == 'rad' else unit}"
                             f"; {held})"), rule))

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
        from fastbowl.scoring import score

        r = self.sim.run(**self.table.kwargs(x, self.sim), observe=observe)
        return r, score(r, self.against, "matching")

    def identifiability(self, x, score_percent: float | None = None, skip=(), *, folder=None,
                        replicates: int | None = None, seed: int = 0) -> dict:
        """The ``identifiability`` block of match.json at x (fastbowl.studies.identifiability):
        the residual vector of eq 8.3 (or the targets') on the window of the run at x. With the
        recording's performance ``folder``, the noise check: ``replicates`` (default
        NOISE_REPLICATES; 0: none) re-noised replicates of the run at x (:meth:`noise_replicates`)."""
        from fastbowl.scoring import Recording, residuals
        from fastbowl.scoring.timebase import window_end
        from fastbowl.studies.identifiability import NOISE_REPLICATES, identifiability

        t_end = None
        if isinstance(self.against, Recording):
            r = self.sim.run(**self.table.kwargs(x, self.sim), observe="summary")
            t_end = window_end(r.time, r.release_time, self.against.contact_time)

        def resid(xx):
            try:
                r = self.sim.run(**self.table.kwargs(xx, self.sim), observe="summary")
            except (FloatingPointError, ValueError, ZeroDivisionError):
                return None
            if r.summary.get("status") != "ok" or r.release_time is None:
                return None
            return residuals(r, self.against, "matching", t_end=t_end)

        k = NOISE_REPLICATES if replicates is None else int(replicates)
        noise = (self.noise_replicates(x, t_end, folder, k, seed)
                 if k > 0 and folder is not None and t_end is not None else None)
        return identifiability(resid, x, self.table.bounds, self.table.names, score=score_percent,
                               skip=skip, noise=noise)

    def noise_replicates(self, x, t_end: float, folder, replicates: int, seed: int = 0) -> dict:
        """The noise check's replicates (fastbowl.studies.identifiability.noise_check): the run
        at x written as a synthetic trial with the noise measured on the recording's ``folder``
        (identifiability.measured_noise), processed again, and the run at x scored against
        each (eq 8.3's residual vector, aligned on the recording's window)."""
        import tempfile
        from pathlib import Path

        from fastbowl.errors import InputError
        from fastbowl.performance.folder import read_folder
        from fastbowl.scoring import read_recording, residuals
        from fastbowl.scoring.timebase import window, window_end
        from fastbowl.simulate.simulator import Simulator
        from fastbowl.studies.identifiability import align, measured_noise, replicate_folder

        d = read_folder(folder)
        level = measured_noise(d["performance"], d["markers"])
        kw = self.table.kwargs(x, self.sim)
        dense = Simulator(self.sim.bowler, self.sim.mode,
                          **{**self.sim.options, "output_dt": 1.0 / 1500.0, "after_release_s": 0.05}
                          ).run(**kw, observe="full")
        run = self.sim.run(**kw, observe="summary")
        from fastbowl.bowler import TORQUE_JOINTS
        nj = len(TORQUE_JOINTS)

        def sizes(rec, te):
            ng = int(window(rec.grf_time, te)[0].sum())
            na = int(window(rec.angle_time, te)[0].sum())
            return [ng, ng, 2, na, 2, 1] + [na] * nj

        ref = sizes(self.against, t_end)
        out, failed = [], 0
        with tempfile.TemporaryDirectory(prefix="fastbowl-noise-") as tmp:
            for k in range(replicates):
                try:
                    f = Path(tmp) / f"r{k}"
                    replicate_folder(dense, self.sim.bowler, d["performance"], level, f, [seed, k])
                    rec = read_recording(f)
                    te = window_end(run.time, run.release_time, rec.contact_time)
                    e = residuals(run, rec, "matching", t_end=te)
                    out.append(align(e, sizes(rec, te), ref))
                except (InputError, FloatingPointError, ValueError, ZeroDivisionError):
                    failed += 1
        return {"residuals": out, "failed_replicates": failed, "seed": int(seed),
                "measured_noise": [{"trial": 1, "markers_mm": 1e3 * level["markers_m"],
                                    "force_N": level["force_N"]}]}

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
