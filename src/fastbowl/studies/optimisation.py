"""The optimisation studies of chapter 9: how fast could the matched bowler bowl.

Each study is data -- a parameter table (``fastbowl.studies.parameters``) plus the chapter-9
score (ball release speed with the 9.2.1 penalties) on a prepared ``Simulator`` -- and one
driver, :func:`run_study`, runs any of them:

=================  =========================================================================
study              what varies (thesis section)
=================  =========================================================================
technique          the 91 activation parameters, configuration at FFC as matched (9.2.1)
configuration      the 91 activations, the initial angle and angular velocity of the front
                   ankle, knee, hip, front shoulder, back hip and bowling shoulder (12) and
                   the horizontal and vertical translations of the six trunk functions (12):
                   115 parameters (9.2.2)
strength           the 91 activations, from the configuration optimum with the maximal torques
                   of the front ankle, knee, hip and front shoulder x1.05 (9.3)
runup              per horizontal COM velocity at FFC, the 91 activations from the
                   configuration optimum (9.4)
=================  =========================================================================

The release rule of 9.1 (upper arm past the vertical and the ball's predicted landing distance
equal to the matched delivery's; ``[release] rule = "landing_distance"``) is set on the study's
bowler; the landing distance is the matched bowler's own run's (``landing_distance_m``), flight
drag-free to ground level 0 (the pitch surface). The constraints of 9.2.1 are
``fastbowl.scoring.optimisation_table`` (-1 m/s per degree beyond Table 8.2, -1 m/s per deg/s
of bowling-shoulder and bowling-wrist angular velocity beyond the matched run's peaks), plus a
run that ends without releasing (diverged, or ``max_time``) scored -100 m/s (fastbowl's; the
thesis's runs all released); the wrist activation levels are capped at the matched run's
maximum (6.2.2). Reference: docs/optimise-studies.md.
"""

from __future__ import annotations

import json
import math
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from fastbowl.bowler import load_bowler
from fastbowl.errors import InputError
from fastbowl.model import layout as L
from fastbowl.muscles.activation import activation_bounds
from fastbowl.muscles.layout import ACTIONS
from fastbowl.optimise.restarts import checkpoint_for
from fastbowl.scoring import PenaltyRule, apply_penalties, optimisation_table, penalty_quantities
from fastbowl.simulate.simulator import ACT_COLUMNS, IC_NAMES, Simulator
from fastbowl.studies.parameters import Parameter, ParameterTable
from fastbowl.studies.release import with_landing_rule

STUDIES = ("technique", "configuration", "strength", "runup")

#: the thesis's results (section 9.2-9.4; felton2014.toml [section_9_*]); m/s as printed (the
#: printed percentages follow the mph values)
THESIS = {
    "technique": dict(section="9.2.1", baseline_ball_speed_mps=35.3, optimised_ball_speed_mps=38.8,
                      improvement_percent=9.8, baseline="matched simulation",
                      changes="front ankle more extended; front knee straighter; more trunk "
                              "flexion (front hip flexors ramp up); bowling arm delayed; "
                              "slightly higher peak horizontal GRF"),
    "configuration": dict(section="9.2.2, Table 9.1", baseline_ball_speed_mps=35.3,
                          optimised_ball_speed_mps=42.9, improvement_percent=21.5,
                          baseline="matched simulation",
                          changes="bowling shoulder delayed at FFC (71.8 -> 53.9 deg), front "
                                  "shoulder more flexed (322.7 -> 271.9 deg); front knee and "
                                  "hip slightly more extended; lower peak horizontal and "
                                  "vertical GRF"),
    "strength": dict(section="9.3", baseline_ball_speed_mps=42.9, optimised_ball_speed_mps=43.5,
                     improvement_percent=1.3, baseline="the configuration optimum",
                     changes="kinematics similar; front knee slightly straighter"),
    "runup": dict(section="9.4", baseline_ball_speed_mps=42.9, optimised_ball_speed_mps=43.07,
                  improvement_percent=0.4, optimum_com_vx_mps=6.0,
                  baseline="the configuration optimum at 5.28 m/s",
                  changes="optimum near 6 m/s, plateau beyond (about -1 mph per +1 m/s); the "
                          "front knee bends above the optimum; less trunk flexion at 4.5 m/s",
                  note="optimised speed derived: +0.4 % of 42.9 m/s (Figure 9.14 is not "
                       "tabulated)"),
}

#: default speeds of the runup study (9.4)
RUNUP_SPEEDS = (4.5, 5.0, 5.5, 6.0, 6.5, 7.0)
#: strength study: the generators scaled and by how much (9.3: the maximal isometric torques of
#: the ankle, knee, hip and front shoulder +5 %; the bowling shoulder, with no angle or velocity
#: relationships, and the wrist, not subject-specific and sub-maximal, unchanged)
STRENGTH_SCALE = 1.05
STRENGTH_ACTIONS = ("front_ankle_dorsiflexion", "front_ankle_plantarflexion",
                    "front_knee_flexion", "front_knee_extension", "front_hip_flexion",
                    "front_hip_extension", "front_shoulder_flexion", "front_shoulder_extension")
#: a run that ends without releasing (fastbowl's; the thesis's optimisation runs all released)
NOT_RELEASED_MPS = -100.0
#: the wrist generators whose activation levels are capped at the matched run's maximum (6.2.2)
WRIST_ACTIONS = ("bowling_wrist_flexion", "bowling_wrist_extension")
LEVEL_COLUMNS = ("a0", "a1", "a2")

#: configuration study (9.2.2): the joints whose initial angle and angular velocity vary, and
#: the bounds of the offsets from the matched values (the thesis prints none). Lower body: +-10
#: deg (Table 9.1's largest change there is 3.1 deg), +-2 rad/s (twice the +-1 rad/s the matching
#: allowed for measurement error, 8.2.1); shoulders: +-60 deg (Table 9.1: the front shoulder
#: moved 50.8 deg, the bowling shoulder 17.9 deg), +-5 rad/s.
CONFIGURATION_JOINTS = {
    "front_ankle": (10.0, 2.0), "front_knee": (10.0, 2.0), "front_hip": (10.0, 2.0),
    "back_hip": (10.0, 2.0), "front_shoulder": (60.0, 5.0), "bowling_shoulder": (60.0, 5.0),
}
#: trunk-function translations (8.2.5: the ranges the matching allowed, used about the matched
#: functions): horizontal +-2 deg of trunk angle for all; vertical +-7.5 deg (pelvis
#: orientation), +-5 deg (shoulder orientation), +-2 cm (the four lengths)
TRUNK_SHIFT_BOUNDS = {"ARE": (2.0, math.radians(7.5)), "ASE": (2.0, math.radians(5.0)),
                      "lr": (2.0, 0.02), "ls": (2.0, 0.02), "le": (2.0, 0.02), "lsr": (2.0, 0.02)}

#: defaults chosen by bench/studies.py (docs/optimise-studies.md 'Speed')
DEFAULT_METHOD = "cmaes"
#: method options of the studies: CMA-ES starts from the study's starting bowler with a step of
#: 0.02 of each box (pycma's 0.25 puts nearly every sample far beyond the 9.2.1 caps: the matched
#: run sits on them, and 0.25 overshoots the bowling-shoulder peak by 100-500 deg/s, each -1 m/s)
#: and handles the 9.2.1 rows as constraints (pycma's augmented Lagrangian; BallSpeedScore gives
#: it the ball speed and each row's |per_unit| x (quantity - bound)); the reported objective is
#: the thesis's penalised ball speed whichever handler ranks the samples
METHOD_OPTIONS = {"cmaes": {"sigma0": 0.02, "constraints": "al",
                             "cma_options": {"CMA_diagonal": True}},
                   "ga": {}, "sa": {}}
#: --evaluations auto (the default): restarts until converged (fastbowl.optimise.restarts), each
#: restart a ``RESTARTS[study]``-th of the ceiling. Equal budgets: a diagonal CMA-ES restart of
#: the technique study has nearly flattened by 10,000 evaluations (a further 5,000 from its end
#: with a step of 0.003 gain 0.01-0.08 m/s), and restarts end in local optima up to 0.43 m/s
#: apart (ten restarts of seeds 11 and 12: 38.06-38.49 m/s; the best basin, ~38.48 m/s, in
#: two of them), so more flattened restarts, not longer ones, are what lets the best two agree
#: (docs/optimise-studies.md). Six restarts: seed 12 found its second optimum in the best basin
#: at the sixth. Ceilings: technique 60,000 evaluations (~10 min on 2 idle cores: a restart of
#: 10,000 took 102-140 s with --workers 2, 17-19 ms of CPU per evaluation); configuration
#: 90,000 (~15 min: 138-152 s per restart of 15,000); strength 40,000; runup 6,000 per speed.
CONVERGENCE_TOLERANCE_MPS = 0.05
CEILINGS = {"technique": 60000, "configuration": 90000, "strength": 40000, "runup": 6000}
RESTARTS = {"technique": 6, "configuration": 6, "strength": 4, "runup": 3}
#: converged only after at least three restarts: two restarts of the technique study agreed by
#: chance (seed 11: 38.331, 38.316 m/s; seed 12: 38.057, 38.072 m/s) while a third found 38.134
#: and 38.479 m/s (docs/optimise-studies.md)
MIN_RESTARTS = 3
AUTO = "auto"
DEFAULT_EVALUATIONS = {k: AUTO for k in STUDIES}


def restart_plan(study: str, ceiling: int | None = None):
    """The restart plan of ``--evaluations auto`` for a study (``ceiling``: another ceiling)."""
    from fastbowl.optimise.restarts import RestartPlan

    c = int(CEILINGS[study] if ceiling is None else ceiling)
    return RestartPlan(first_budget=max(1, c // RESTARTS[study]), ceiling=c, growth=1.0,
                       tolerance=CONVERGENCE_TOLERANCE_MPS, min_restarts=MIN_RESTARTS)


# ---- constraints (9.1, 9.2.1, 6.2.2) ---------------------------------------------------------

@dataclass
class Constraints:
    """What the matched run fixes for every study: the landing distance of the release rule, the
    angular-velocity caps of 9.2.1 and the wrist activation caps of 6.2.2."""

    landing_distance_m: float
    shoulder_peak_deg_s: float
    wrist_peak_deg_s: float
    wrist_activation_caps: dict = field(default_factory=dict)
    ground_height_m: float = 0.0

    def table(self) -> tuple[PenaltyRule, ...]:
        return optimisation_table(self.shoulder_peak_deg_s, self.wrist_peak_deg_s) + (
            PenaltyRule("not_released", "0/1", 0.0, NOT_RELEASED_MPS, "none (fastbowl)", False,
                        "the run ended (diverged or max_time) without releasing the ball"),)

    def as_dict(self) -> dict:
        return asdict(self)


def matched_constraints(sim: Simulator, result=None) -> Constraints:
    """The constraints from the matched bowler's own run (its own release rule)."""
    r = sim.run() if result is None else result
    if not r.summary["released"]:
        raise InputError(str(sim.bowler.path), "release",
                         "the matched bowler's run does not release: no landing distance")
    q = penalty_quantities(r)
    act = sim._base["act"]
    caps = {a: float(max(act[ACTIONS.index(a), ACT_COLUMNS.index(c)] for c in LEVEL_COLUMNS))
            for a in WRIST_ACTIONS}
    return Constraints(float(r.summary["landing_distance_m"]),
                       float(q["bowling_shoulder_peak_angular_velocity_deg_s"]),
                       float(q["bowling_wrist_peak_angular_velocity_deg_s"]), caps,
                       float(sim.bowler["release"].get("ground_height", 0.0)))


# ---- parameter tables --------------------------------------------------------------------------

def activation_parameters(caps: dict) -> list[Parameter]:
    """The 91 activation parameters, Table 8.1 bounds, wrist levels capped (6.2.2)."""
    out = []
    for r, action in enumerate(ACTIONS):
        b = activation_bounds(action)
        for c, col in enumerate(ACT_COLUMNS):
            lo, hi = b[col]
            src = "Table 8.1"
            if action in caps and col in LEVEL_COLUMNS:
                hi = min(hi, caps[action])
                src = "Table 8.1; 6.2.2 cap (matched run's maximum)"
            out.append(Parameter(f"{action}.{col}", "s" if col.startswith("t") else "-",
                                 lo, hi, "activations", (r, c), source=src))
    return out


def configuration_parameters() -> list[Parameter]:
    """The 24 initial-configuration parameters of 9.2.2 (offsets from the matched values)."""
    out = []
    for joint, (ddeg, drate) in CONFIGURATION_JOINTS.items():
        for kind, d, unit in (("angle", math.radians(ddeg), "rad"), ("velocity", drate, "rad/s")):
            out.append(Parameter(f"initial.{joint}_{kind}", unit, -d, d, "initial",
                                 (IC_NAMES.index(f"{joint}_{kind}"),),
                                 source="fastbowl (9.2.2 prints no bounds; "
                                        "docs/optimise-studies.md)"))
    for f, name in enumerate(L.FUNCS):
        dh, dv = TRUNK_SHIFT_BOUNDS[name]
        out.append(Parameter(f"trunk_shift.{L.FUNC_SOURCES[f]}.horizontal", "rad",
                             -math.radians(dh), math.radians(dh), "trunk_shift", (f, 0),
                             source="8.2.5"))
        out.append(Parameter(f"trunk_shift.{L.FUNC_SOURCES[f]}.vertical",
                             "m" if name.startswith("l") else "rad", -dv, dv, "trunk_shift",
                             (f, 1), source="8.2.5"))
    return out


def study_table(study: str, constraints: Constraints) -> ParameterTable:
    params = activation_parameters(constraints.wrist_activation_caps)
    if study == "configuration":
        params += configuration_parameters()
    return ParameterTable(params)


# ---- the score ---------------------------------------------------------------------------------

class BallSpeedScore:
    """The chapter-9 objective on a prepared simulator, as ``minimize`` takes it: minus (ball
    release speed + the 9.2.1 penalties), components ball speed, penalty and each penalty
    incurred. Pickles (the Simulator rebuilds itself on a worker)."""

    def __init__(self, sim: Simulator, table: ParameterTable, constraints: Constraints,
                 fixed: dict | None = None):
        self.sim = sim
        self.table = table
        self.constraints = constraints
        self.rules = constraints.table()
        self.fixed = dict(fixed or {})   # Simulator.run arguments every run takes (e.g. strength)

    def evaluate(self, x, observe="summary"):
        """(objective m/s, {penalty quantity: penalty}, result) of the values x."""
        return self.evaluate_run(self.table.kwargs(x, self.sim), observe)

    def evaluate_run(self, kwargs: dict, observe="summary"):
        """(objective m/s, {penalty quantity: penalty}, result) of a run with these
        Simulator.run arguments (and the score's ``fixed`` ones)."""
        r = self.sim.run(**{**self.fixed, **kwargs}, observe=observe)
        speed, total, per, _ = self._scored(r)
        return speed + total, per, r

    def _scored(self, r):
        """(ball speed m/s, 0 if not released; total penalty; penalty per row; quantities)."""
        q = penalty_quantities(r)
        total, per = apply_penalties(q, self.rules)
        speed = float(r.summary["ball_release_speed_mps"]) if r.summary["released"] else 0.0
        if not math.isfinite(speed):
            speed = 0.0
        return speed, total, per, q

    def constraint_values(self, quantities: dict) -> list[float]:
        """Each penalty row as a constraint g <= 0: |per_unit| x (quantity - bound), in m/s of
        ball speed (what the penalty would cost per unit beyond, times the excess)."""
        return [abs(row.per_unit) * (float(quantities[row.quantity]) - row.bound)
                for row in self.rules]

    def __call__(self, x):
        r = self.sim.run(**{**self.fixed, **self.table.kwargs(x, self.sim)}, observe="summary")
        speed, total, per, q = self._scored(r)
        comp = {"ball_speed_mps": float(r.summary["ball_release_speed_mps"] or 0.0),
                "penalty_mps": float(sum(per.values()))}
        comp.update({k: v for k, v in per.items() if v})
        # for the constraint-aware search (CMA-ES constraints="al"): the objective without the
        # penalties and each row as a constraint (a row whose bound is +inf -- a cap removed --
        # is never active; nan counts as broken)
        comp["al_objective"] = -speed
        comp["al_constraints"] = [v if math.isfinite(v) else (-1e6 if v < 0 else 1e6)
                                  for v in self.constraint_values(q)]
        return -(speed + total), comp


def study_score(study_dir) -> tuple["BallSpeedScore", ParameterTable]:
    """The score and parameter table of a written study (a technique or configuration folder:
    its study.json and bowler.toml), on the study's optimum: ``table.start(score.sim)`` is the
    optimum, with the study's own constraints."""
    d = Path(study_dir)
    study = json.loads((d / "study.json").read_text())
    cons = Constraints(**study["constraints"])
    sim = Simulator(str(d / "bowler.toml"), "torque")
    table = study_table(study["study"], cons)
    return BallSpeedScore(sim, table, cons), table


# ---- measured features ------------------------------------------------------------------------

def technique_features(result) -> dict:
    """The measured features the thesis discusses (anatomical angles, deg; forces N)."""
    ja = result.joint_angles
    t = np.asarray(result.time)
    t_end = result.release_time if result.release_time is not None else t[-1]
    upto = t <= t_end + 1e-12
    knee = np.degrees(np.asarray(ja["front_knee"])[upto])
    trunk = np.degrees(np.asarray(ja["trunk"])[upto])
    grf = np.asarray(result.grf["front_total"])[upto]
    ankle = np.degrees(np.asarray(ja["front_ankle"])[upto])
    tu = t[upto]
    mid = int(np.argmin(np.abs(tu - 0.5 * tu[-1])))
    s = result.summary
    return {
        "front_knee_ffc_deg": float(knee[0]),
        "front_knee_min_deg": float(knee.min()),
        "front_knee_release_deg": float(knee[-1]),
        "trunk_ffc_deg": float(trunk[0]),
        "trunk_release_deg": float(trunk[-1]),
        "trunk_flexion_ffc_to_release_deg": float(trunk[0] - trunk[-1]),
        "front_ankle_mean_deg": float(ankle.mean()),
        "bowling_shoulder_ffc_deg": float(np.degrees(ja["bowling_shoulder"][0])),
        "bowling_shoulder_mid_deg": float(np.degrees(ja["bowling_shoulder"][mid])),
        "front_shoulder_ffc_deg": float(np.degrees(ja["front_shoulder"][0])),
        "peak_grf_horizontal_N": float(np.abs(grf[:, 0]).max()),
        "peak_grf_vertical_N": float(grf[:, 1].max()),
        "landing_distance_m": float(s["landing_distance_m"]) if s["released"] else None,
        "release_time_s": s["release_time_s"],
        "ball_release_speed_mps": s["ball_release_speed_mps"],
    }


def initial_configuration(result) -> dict:
    """Table 9.1's angles at FFC (anatomical, deg)."""
    names = ("trunk", "front_ankle", "front_knee", "front_hip", "back_hip", "front_shoulder",
             "bowling_shoulder")
    return {n: float(np.degrees(result.joint_angles[n][0])) for n in names}


#: the thesis's technique claims compared with what fastbowl finds: (claim, feature, sense)
#: sense +1: the optimum's feature is larger than the baseline's; -1: smaller
CLAIMS = {
    "technique": (("front ankle more extended (mean angle)", "front_ankle_mean_deg", 1),
                  ("front leg straighter (knee min)", "front_knee_min_deg", 1),
                  ("front leg straighter (knee at release)", "front_knee_release_deg", 1),
                  ("more trunk flexion", "trunk_flexion_ffc_to_release_deg", 1),
                  ("bowling arm delayed (shoulder angle at mid-phase)",
                   "bowling_shoulder_mid_deg", -1),
                  ("higher peak horizontal GRF", "peak_grf_horizontal_N", 1)),
    "configuration": (("bowling shoulder delayed at FFC (smaller angle)",
                       "bowling_shoulder_ffc_deg", -1),
                      ("front shoulder more flexed at FFC (smaller angle)",
                       "front_shoulder_ffc_deg", -1),
                      ("front knee straighter at FFC", "front_knee_ffc_deg", 1),
                      ("front leg straighter (knee min)", "front_knee_min_deg", 1),
                      ("more trunk flexion", "trunk_flexion_ffc_to_release_deg", 1),
                      ("lower peak horizontal GRF", "peak_grf_horizontal_N", -1),
                      ("lower peak vertical GRF", "peak_grf_vertical_N", -1)),
    "strength": (("front knee slightly straighter (knee min)", "front_knee_min_deg", 1),),
    "runup": (),
}


def compare_claims(study: str, base: dict, best: dict) -> list[dict]:
    out = []
    for claim, key, sense in CLAIMS[study]:
        b, o = base[key], best[key]
        out.append({"thesis": claim, "feature": key, "baseline": b, "optimum": o,
                    "change": o - b, "agrees": bool(sense * (o - b) > 0)})
    return out


# ---- bowler files --------------------------------------------------------------------------------

def _write_fixed(src: Path, dest: Path, table: ParameterTable, x, how: str) -> Path:
    """``src`` with fixed study values (strength scales, run-up speed) written in."""
    from fastbowl.studies.write_bowler import write_bowler

    sim = Simulator(str(src), "torque")
    write_bowler(sim.bowler, table, np.asarray(x, float), sim, dest, how)
    return dest


def strength_table() -> ParameterTable:
    return ParameterTable([Parameter(f"strength.{a}", "x", 0.5, 2.0, "strength",
                                     (ACTIONS.index(a),), source="9.3")
                           for a in STRENGTH_ACTIONS])


def com_vx_table() -> ParameterTable:
    return ParameterTable([Parameter("initial.com_vx", "m/s", -5.0, 5.0, "initial",
                                     (IC_NAMES.index("com_vx"),), source="9.4")])


# ---- the driver ----------------------------------------------------------------------------------

def bowler_file_of(bowler) -> Path:
    """The TOML file of a bowler name or path."""
    from fastbowl.studies.write_bowler import bowler_file

    return bowler_file(load_bowler(bowler))


def read_from(from_dir) -> tuple[Path, dict]:
    """A finished study folder (``--from``): its bowler.toml and study.json."""
    d = Path(from_dir)
    js, bt = d / "study.json", d / "bowler.toml"
    for p in (js, bt):
        if not p.is_file():
            raise InputError(str(p), None, "not found: --from needs a finished study folder "
                                           "(study.json and bowler.toml)")
    from fastbowl.schema import load_json

    data = load_json(js, kind="study.json")
    for key in ("study", "constraints"):
        if key not in data:
            raise InputError(str(js), key, "missing (not a fastbowl optimise study.json)")
    if data["study"] != "configuration":
        raise InputError(str(js), "study", f"--from needs the configuration study's optimum, "
                                           f"got {data['study']!r}")
    return bt, data


def parse_speeds(text: str) -> tuple[float, ...]:
    try:
        v = tuple(float(s) for s in str(text).split(",") if s.strip())
    except ValueError:
        raise InputError(None, "--speeds", f"must be comma-separated numbers, got {text!r}") from None
    if not v or any(not (0.5 <= s <= 15.0) for s in v):
        raise InputError(None, "--speeds", f"each speed must be in 0.5..15 m/s, got {text!r}")
    if len(set(v)) != len(v):
        raise InputError(None, "--speeds", "speeds repeat")
    return v


#: (the name the 10.3 questions, studies/question_runs.py, import)
_checkpoint_for = checkpoint_for


def _optimise(score, table, search: dict, progress, checkpoint):
    """One search of a fixed budget (the 10.3 questions' optimisations): the OptimizeResult; a
    resumed question whose optimisation had not started yet starts it."""
    if search.get("resume") and checkpoint is not None and not Path(checkpoint).exists():
        search = dict(search, resume=False)
    return search_study(score, table, search, progress, checkpoint, "technique")[0]


def search_study(score, table, search: dict, progress, checkpoint, study: str):
    """The search of one study (one run speed): (best OptimizeResult, convergence dict).

    ``search["max_evaluations"]`` "auto" (or None): restarts until converged
    (``restart_plan``); a number N: one run of N evaluations (its convergence: not tested)."""
    from fastbowl.optimise import minimize
    from fastbowl.optimise.restarts import (convergence_check, minimize_until_converged,
                                            restart_seed)

    kw = dict(search)
    budget = kw.pop("max_evaluations", None)
    kw.pop("checkpoint", None)
    resume = bool(kw.pop("resume", False))
    ceiling = kw.pop("ceiling", None)
    # every method starts from the study's starting bowler (GA: put into the first population)
    opts = dict(METHOD_OPTIONS.get(kw["method"], {}))
    opts.update(kw.pop("method_options", None) or {})
    x0 = table.start(score.sim)
    tol = CONVERGENCE_TOLERANCE_MPS
    if budget in (None, AUTO):
        plan = restart_plan(study, ceiling)
        criterion = plan.criterion() + " (m/s)"
        done: list = []

        def so_far(k, r):
            # the evidence so far beside the checkpoint, for `fastbowl history CHECKPOINT`
            done.append(r)
            if checkpoint is not None:
                from fastbowl.io import write_json

                seeds_k = [restart_seed(int(kw["seed"]), i) for i in range(len(done))]
                write_json(Path(checkpoint_for(checkpoint, "convergence")).with_suffix(".json"),
                           _convergence(done, seeds_k,
                                        convergence_check(done, tol, plan.min_restarts),
                                        criterion))

        best, results, check, seeds = minimize_until_converged(
            score, table.bounds, plan=plan, checkpoint=checkpoint, resume=resume,
            progress=progress, x0=x0, on_restart=so_far, **opts, **kw)
    else:
        best = minimize(score, table.bounds, max_evaluations=int(budget), checkpoint=checkpoint,
                        resume=resume, progress=progress, x0=x0, **opts, **kw)
        results, seeds = [best], [int(kw["seed"])]
        check = convergence_check(results, tol)
        criterion = (f"fixed budget (--evaluations {int(budget)}): one run, convergence not "
                     f"tested (--evaluations auto tests it)")
    return best, _convergence(results, seeds, check, criterion)


def _convergence(results, seeds, check, criterion) -> dict:
    """study.json's ``convergence`` (m/s: minus the minimised score)."""
    return {
        "converged": bool(check["converged"]),
        "criterion": criterion,
        "restarts": [{"seed": int(sd), "evaluations": int(r.nfev), "optimum_mps": -float(r.fun),
                      "message": r.message} for sd, r in zip(seeds, results)],
        "spread_mps": check["spread"],
        # (the score is minus the objective: a fall of the score is the same rise of m/s)
        "last_doubling_gain_mps": check["last_doubling_gain"],
        "tolerance_mps": CONVERGENCE_TOLERANCE_MPS,
        "budget_curve": [[int(n), -float(b)] for n, b in check["curve"]],
    }


def convergence_line(conv: dict) -> str:
    """One line saying whether the answer converged, and the evidence."""
    n = len(conv.get("restarts") or [])
    spread = conv.get("spread_mps")
    gain = conv.get("last_doubling_gain_mps")
    bits = [f"{n} restart{'s' if n != 1 else ''}"]
    if spread is not None:
        bits.append(f"best two {spread:.3f} m/s apart")
    if gain is not None:
        bits.append(f"last doubling of the budget gained {gain:.3f} m/s")
    word = "true" if conv.get("converged") else "false (NOT converged: the answer may still " \
                                                 "depend on the budget and the seed)"
    return f"converged: {word}; " + ", ".join(bits) + f" [{conv.get('criterion', '')}]"


def run_study(study: str, out, *, bowler="felton2014", search: dict, from_dir=None,
              speeds=RUNUP_SPEEDS, plot: bool = False, progress=None,
              edit_constraints=None) -> dict:
    """Run one study; write OUT/study.json and OUT/bowler.toml (and figures with ``plot``),
    all or nothing. ``search``: ``minimize`` keyword arguments (method, seed, max_evaluations
    -- "auto" or a number --, workers, scheduler, checkpoint, resume; ``ceiling``: another
    ceiling for "auto"). ``edit_constraints``: a function of the matched ``Constraints``
    returning those to use (the ablations of bench/ablation.py: a cap removed is an infinite
    bound or an empty wrist-cap dict)."""
    from fastbowl.io import atomic_output_dir, write_json
    from fastbowl.studies.write_bowler import write_bowler

    if study not in STUDIES:
        raise InputError(None, "STUDY", f"unknown study {study!r} (choose from {', '.join(STUDIES)})")
    if study in ("strength", "runup") and from_dir is None:
        raise InputError(None, "--from", f"the {study} study starts from the configuration "
                                         "study's optimum: give its folder with --from")
    if study in ("technique", "configuration") and from_dir is not None:
        raise InputError(None, "--from", f"the {study} study starts from the matched bowler "
                                         "(--bowler), not from another study")
    t_start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="fastbowl-optimise-") as work:
        work = Path(work)
        if from_dir is None:
            src = bowler_file_of(bowler)
            matched = Simulator(str(src), "torque")
            matched_run = matched.run(observe="full")
            cons = matched_constraints(matched, matched_run)
            if edit_constraints is not None:
                cons = edit_constraints(cons)
            base_file = work / "base.toml"
            with_landing_rule(src, cons.landing_distance_m, ground_height=cons.ground_height_m,
                              dest=base_file,
                              how=f"fastbowl optimise {study}: 9.1 release rule, the matched "
                                  f"run's landing distance {cons.landing_distance_m:.4f} m")
            matched_summary = {k: matched_run.summary[k] for k in
                               ("ball_release_speed_mps", "landing_distance_m", "release_time_s")}
        else:
            src, prev = read_from(from_dir)
            c = prev["constraints"]
            cons = Constraints(**c)
            base_file = work / "base.toml"
            base_file.write_text(Path(src).read_text())
            matched_summary = prev.get("matched")
        if study == "strength":
            tab = strength_table()
            base_file = _write_fixed(base_file, work / "strength.toml", tab,
                                     np.full(len(tab), STRENGTH_SCALE),
                                     f"fastbowl optimise strength: x{STRENGTH_SCALE} (9.3)")
        sim = Simulator(str(base_file), "torque")
        table = study_table(study, cons)
        score = BallSpeedScore(sim, table, cons)
        if study == "strength":
            # the baseline is the configuration optimum at its own strength
            base_sim = Simulator(str(src), "torque")
            base_score = BallSpeedScore(base_sim, table, cons)
        else:
            base_score = score
        x_base = table.start(base_score.sim)
        b_obj, b_per, b_run = base_score.evaluate(x_base, observe="full")
        baseline = {"ball_speed_mps": float(b_run.summary["ball_release_speed_mps"]),
                    "objective_mps": b_obj, "penalties": {k: v for k, v in b_per.items() if v}}

        def settle(v, s_v, sc_v, res, conv) -> dict:
            """One run's optimum: the search's best or, where that is not better, its start
            (CMA-ES does not score its mean: on a short budget the search may find nothing
            better than where it began)."""
            x = np.asarray(res.x, float)
            obj, per, r = sc_v.evaluate(x, observe="full")
            x_s = table.start(s_v)
            obj_s, per_s, r_s = sc_v.evaluate(x_s, observe="full")
            kept = obj_s > obj
            if kept:
                x, obj, per, r = x_s, obj_s, per_s, r_s
            return dict(v=v, sim=s_v, score=sc_v, res=res, x=x, obj=obj, per=per, run=r,
                        start_kept=bool(kept), conv=conv)

        if study != "runup":
            res, conv = search_study(score, table, search, progress, search.get("checkpoint"),
                                     study)
            per_run = [settle(None, sim, score, res, conv)]
        else:
            per_run = []
            vx0 = float(sim.bowler["initial"]["com_velocity"][0])
            # continuation: the speeds nearest the starting bowler's own first, each searched
            # from the optimum of the nearest speed already done (the starting bowler itself
            # at its own speed), not from the starting bowler's activations at every speed
            starts = {vx0: base_file}
            started_from = {}
            for v in sorted(speeds, key=lambda s: (abs(s - vx0), s)):
                tag = f"vx{v:.2f}"
                near = min(starts, key=lambda s: (abs(s - v), s))
                started_from[v] = near
                f = _write_fixed(starts[near], work / f"{tag}.toml", com_vx_table(), [v - near],
                                 f"fastbowl optimise runup: COM vx at FFC {v} m/s (9.4), "
                                 f"activations of the {near:.2f} m/s optimum")
                s_v = Simulator(str(f), "torque")
                sc_v = BallSpeedScore(s_v, table, cons)
                ck = checkpoint_for(search.get("checkpoint"), tag)
                s_search = search
                if per_run and search.get("resume") and ck is not None:
                    first = ck if search.get("max_evaluations") not in (None, AUTO) \
                        else checkpoint_for(ck, "r1")
                    if not Path(first).exists():
                        s_search = dict(search, resume=False)   # a speed not reached before
                res, conv = search_study(sc_v, table, s_search, progress, ck, study)
                d = settle(v, s_v, sc_v, res, conv)
                per_run.append(d)
                # this speed's optimum is where the next speeds out start
                starts[v] = write_bowler(s_v.bowler, table, d["x"], s_v,
                                         work / f"{tag}-optimum.toml",
                                         f"fastbowl optimise runup: the {v} m/s optimum")
            per_run.sort(key=lambda d: d["v"])
        best = max(per_run, key=lambda d: d["obj"])
        nfev = int(sum(r["evaluations"] for d in per_run for r in d["conv"]["restarts"]))
        convergence = dict(best["conv"])
        if study == "runup":
            # the answer is the whole curve: converged when every speed converged
            convergence["converged"] = all(d["conv"]["converged"] for d in per_run)
            convergence["speeds"] = [{"com_vx_mps": d["v"],
                                      "started_from_com_vx_mps": started_from[d["v"]],
                                      "converged": d["conv"]["converged"],
                                      "spread_mps": d["conv"]["spread_mps"],
                                      "restarts": d["conv"]["restarts"]} for d in per_run]
        method = search["method"]
        seed = int(search["seed"])
        how = (f"fastbowl optimise {study}, {method} seed {seed}, {nfev} evaluations "
               f"({'converged' if convergence['converged'] else 'not converged'}), ball "
               f"{float(best['run'].summary['ball_release_speed_mps']):.3f} m/s")
        # the optimum as written (bowler.toml): what `fastbowl simulate` gives is what is reported
        written = work / "optimum.toml"
        write_bowler(best["sim"].bowler, table, best["x"], best["sim"], written, how)
        w_sim = Simulator(str(written), "torque")
        o_obj, o_per, o_run = BallSpeedScore(w_sim, table, cons).evaluate(table.start(w_sim),
                                                                          observe="full")
        opt_speed = float(o_run.summary["ball_release_speed_mps"])
        b_speed = baseline["ball_speed_mps"]
        viol = {k: v for k, v in o_per.items() if v}
        wall = time.perf_counter() - t_start
        b_feat = technique_features(b_run)
        o_feat = technique_features(o_run)
        th = dict(THESIS[study])
        data = {
            "study": study,
            "bowler": str(bowler) if from_dir is None else str(Path(from_dir) / "bowler.toml"),
            "from": None if from_dir is None else str(from_dir),
            "baseline_ball_speed_mps": b_speed,
            "optimised_ball_speed_mps": opt_speed,
            "improvement_percent": 100.0 * (opt_speed - b_speed) / b_speed,
            "objective_mps": o_obj,
            "search_objective_mps": best["obj"],
            "penalties_incurred": bool(viol),
            "constraint_violations": viol,
            "evaluations": nfev,
            "seed": seed,
            "method": method,
            "wall_time_s": wall,
            "convergence": convergence,
            "parameters": len(table),
            "thesis": th,
            "technique": {"baseline": b_feat, "optimum": o_feat,
                          "thesis_claims": compare_claims(study, b_feat, o_feat)},
            "initial_configuration_deg": {"baseline": initial_configuration(b_run),
                                          "optimum": initial_configuration(o_run)},
            "constraints": cons.as_dict(),
            "matched": matched_summary,
            "baseline": baseline,
            "search": {"method": method, "seed": seed,
                       "options": {**METHOD_OPTIONS.get(method, {}),
                                   **(search.get("method_options") or {})},
                       "max_evaluations": search.get("max_evaluations"),
                       "messages": [d["res"].message for d in per_run],
                       "history": [list(map(float, d["res"].history)) for d in per_run],
                       "history_nfev": [list(map(int, d["res"].history_nfev)) for d in per_run]},
            "start_kept": [d["start_kept"] for d in per_run],
            "x": table.as_dict(best["x"]),
            "bounds": table.bounds_dict(),
        }
        if study == "runup":
            data["speeds"] = [{"com_vx_mps": d["v"],
                               "ball_speed_mps": float(d["run"].summary["ball_release_speed_mps"]),
                               "objective_mps": d["obj"],
                               "penalties_incurred": any(d["per"].values()),
                               "front_knee_min_deg": technique_features(d["run"])["front_knee_min_deg"],
                               "trunk_flexion_ffc_to_release_deg":
                                   technique_features(d["run"])["trunk_flexion_ffc_to_release_deg"],
                               "evaluations": int(sum(r["evaluations"]
                                                      for r in d["conv"]["restarts"])),
                               "converged": d["conv"]["converged"]} for d in per_run]
            data["optimum_com_vx_mps"] = best["v"]
            data["baseline_com_vx_mps"] = float(sim.bowler["initial"]["com_velocity"][0])
        from fastbowl.provenance import provenance

        data["provenance"] = provenance({"bowler": None if from_dir else bowler, "from": from_dir},
                                        seed=search.get("seed"))
        with atomic_output_dir(out) as tmp:
            (tmp / "bowler.toml").write_text(written.read_text())
            write_json(tmp / "study.json", data)
            if plot:
                from fastbowl.report.study_figures import write_study_figures

                speed_runs = ({d["v"]: d["run"] for d in per_run} if study == "runup" else None)
                write_study_figures(tmp, study, b_run, o_run, data, speed_runs)
    return data
