"""Run each section-10.3 question: draw its points from the seed, evaluate them (workers, Dask,
checkpoint) and analyse them (fastbowl.studies.questions). Returns the study.json body."""

from __future__ import annotations

import math

import numpy as np

from fastbowl.errors import InputError
from fastbowl.schema import number_list
from fastbowl.studies import questions as Q
from fastbowl.studies.sampling import evaluate_points


def _evaluate(kind, ctx, X, question, args, common):
    fun = Q.StudyRun(ctx.bowler, kind)
    study = {"question": question, "seed": int(args.seed), "bowler": str(ctx.bowler.path)}
    return evaluate_points(fun, X, study=study, **common)


def run_question(question, ctx, args, samples, common) -> dict:
    if question == "initial-conditions":
        return _initial_conditions(ctx, args, samples, common)
    if question == "activation-noise":
        return _activation_noise(ctx, args, samples, common)
    if question == "segments":
        return _segments(ctx, args, common)
    if question == "com-direction":
        return _com_direction(ctx, args, common)
    if question == "strength":
        return _strength(ctx, args, common)
    raise InputError(None, "question", f"unknown question {question!r}")


def _initial_conditions(ctx, args, samples, common):
    inputs = Q.initial_condition_inputs(ctx.sim)
    X, layout = Q.initial_condition_points(inputs, samples=samples, seed=args.seed)
    outs = _evaluate("initial", ctx, X, "initial-conditions", args, common)
    res = Q.analyse_initial_conditions(inputs, outs, layout)
    top = res["local_sensitivities"][:3]
    st = res["sample"]["ball_speed_mps"]
    head = (f"ball speed {st.get('mean', math.nan):.2f} +- {st.get('sd', math.nan):.2f} m/s over the "
            f"uncertainty box; most influential: " +
            ", ".join(f"{r['input']} ({r['effect_over_half_range_mps']:+.2f} m/s)" for r in top))
    return {
        "inputs": [{"name": i["name"], "unit": i["unit"], "nominal_offset": 0.0,
                    "half_range": Q._display(i["range"], i["unit"]),
                    "distribution": "uniform [-half_range, +half_range]"} for i in inputs],
        "results": res, "runs": len(X), "headline": head}


def _noise_levels(args):
    sds = sorted(set(Q_ms / 1000.0 for Q_ms in number_list(args.timing_sd_ms, "--timing-sd-ms")))
    if any(s < 0 for s in sds):
        raise InputError(None, "--timing-sd-ms", "SDs must be >= 0")
    if args.level_sd < 0:
        raise InputError(None, "--level-sd", "must be >= 0")
    main = max([s for s in sds if s <= 0.005 + 1e-12] or sds[:1])
    return sds, main


def _optimised_bowler(path):
    from pathlib import Path

    from fastbowl.bowler import load_bowler

    p = Path(path)
    if p.is_dir():
        p = p / "bowler.toml"
        if not p.exists():
            raise InputError(str(path), "bowler.toml", "missing: --from takes a bowler TOML or an "
                             "output folder holding one")
    return load_bowler(p)


def _activation_noise(ctx, args, samples, common):
    sds, main = _noise_levels(args)
    techniques = [("matched", ctx)]
    if args.from_:
        opt = Q.context(_optimised_bowler(args.from_), ctx.landing_distance_m)
        techniques.append(("optimised", opt))
    rng = np.random.default_rng(args.seed)
    results = {}
    runs = 0
    for label, c in techniques:
        act = c.sim.config.act.copy()
        blocks = []
        for sd in sds:
            n = samples if sd == main else max(20, samples // 4)
            blocks.append((sd, Q.noisy_activations(act, rng, sd, args.level_sd, n)))
        X = np.concatenate([act.reshape(1, -1)] + [b.reshape(b.shape[0], -1) for _, b in blocks])
        outs = _evaluate("activations", c, X, f"activation-noise/{label}", args, common)
        runs += len(X)
        k = 1
        sweep = []
        nominal = outs[0]["ball_speed_mps"]
        for sd, b in blocks:
            part = outs[k:k + b.shape[0]]
            k += b.shape[0]
            speeds = [o["ball_speed_mps"] for o in part]
            row = {"timing_sd_ms": sd * 1000.0, "level_sd": args.level_sd, "n": len(part),
                   "ball_speed_mps": Q._stats(speeds),
                   "released_fraction": float(np.mean([o["released"] for o in part])),
                   "penalised_fraction": float(np.mean([o["penalties_incurred"] for o in part]))}
            fin = np.array([v for v in speeds if math.isfinite(v)])
            row["loss_of_mean_mps"] = float(nominal - fin.mean()) if fin.size else None
            sweep.append(row)
        results[label] = {"nominal_ball_speed_mps": nominal, "sweep": sweep,
                          "distribution_at_timing_sd_ms": main * 1000.0}
    m = results["matched"]["sweep"][[r["timing_sd_ms"] for r in results["matched"]["sweep"]].index(main * 1000.0)]
    head = (f"matched technique {results['matched']['nominal_ball_speed_mps']:.2f} m/s noise-free; "
            f"under {main * 1000:g} ms / {args.level_sd:g} noise "
            f"{m['ball_speed_mps'].get('mean', math.nan):.2f} +- {m['ball_speed_mps'].get('sd', math.nan):.2f} m/s")
    inputs = [{"name": f"every generator.{c}", "unit": "s" if c in Q.TIMING_COLUMNS else "-",
               "distribution": f"nominal + N(0, {'timing SD' if c in Q.TIMING_COLUMNS else 'level SD'})"}
              for c in Q.TIMING_COLUMNS + ("a0", "a1", "a2")]
    robust = _robust(ctx, args, samples, common, main) if args.robust_draws > 0 else None
    if robust is not None:
        runs += robust["runs"]
        nom, rob = robust["nominal"], robust["robust"]
        head += (f"; ball speed noise-free / mean under noise: nominal optimum "
                 f"{nom['noise_free_ball_speed_mps']:.2f} / "
                 f"{nom['under_noise_ball_speed_mps'].get('mean', math.nan):.2f} m/s, robust optimum "
                 f"{rob['noise_free_ball_speed_mps']:.2f} / "
                 f"{rob['under_noise_ball_speed_mps'].get('mean', math.nan):.2f} m/s")
    return {"inputs": inputs, "timing_sd_ms": [s * 1000 for s in sds], "level_sd": args.level_sd,
            "results": results, "robust_optimum": robust, "runs": runs, "headline": head}


class ObjectiveRun:
    """A picklable ``activations (flattened) -> (-objective, outputs)`` of a chapter-9 score:
    the objective (ball speed + 9.2.1 penalties, m/s), the ball speed and the penalty."""

    def __init__(self, score):
        self.score = score

    def __call__(self, a):
        act = np.asarray(a, dtype=float).reshape(self.score.sim.config.act.shape)
        obj, per, r = self.score.evaluate_run({"activations": act})
        speed = r.summary["ball_release_speed_mps"] if r.summary["released"] else math.nan
        return -obj, {"objective_mps": float(obj), "ball_speed_mps": float(speed),
                      "penalty_mps": float(sum(per.values()))}


class RobustScore:
    """Ball speed under activation noise: the mean (or a percentile) over fixed noise draws
    (common random numbers) of the ball release speed of each noisy copy of the candidate's
    activations (a draw that does not release counts NOT_RELEASED_MPS), plus the 9.2.1 penalties
    of the candidate's own noise-free run — the technique must respect the constraints; a
    noisy repetition of it may exceed the matched peaks, as a bowler's repetitions vary.
    Picklable like the score it wraps."""

    def __init__(self, score, noise: dict, timing_sd: float, level_sd: float,
                 statistic: str = "mean"):
        from fastbowl.studies.optimisation import NOT_RELEASED_MPS

        self.score = score
        self.noise = noise
        self.timing_sd = timing_sd
        self.level_sd = level_sd
        self.statistic = statistic
        self.not_released = NOT_RELEASED_MPS
        self.sim = score.sim

    def _speeds(self, act) -> np.ndarray:
        acts = Q.apply_noise(act, self.noise, self.timing_sd, self.level_sd)
        out = []
        for a in acts:
            s = self.score.sim.run(**{**self.score.fixed, "activations": a}).summary
            v = s["ball_release_speed_mps"] if s["released"] and s["status"] == "ok" else None
            out.append(float(v) if v is not None and math.isfinite(v) else self.not_released)
        return np.array(out)

    def value(self, x) -> tuple[float, np.ndarray, float]:
        act = self.score.table.kwargs(x, self.score.sim)["activations"]
        obj, per, r = self.score.evaluate_run({"activations": act})
        speeds = self._speeds(act)
        stat = (float(speeds.mean()) if self.statistic == "mean"
                else float(np.percentile(speeds, float(self.statistic.lstrip("p")))))
        return stat + float(sum(per.values())), speeds, float(sum(per.values()))

    def __call__(self, x):
        v, speeds, pen = self.value(x)
        return -v, {"mean_mps": float(speeds.mean()), "sd_mps": float(speeds.std()),
                    "penalty_mps": pen}

    def evaluate(self, x):
        return self.value(x)[0], {}, None


def _robust(ctx, args, samples, common, timing_sd):
    """The nominal optimum (noise-free objective) and the robust optimum (the statistic of the
    objective under the noise), both from the bowler's technique with the same budget, then
    both under the same fresh noise draws."""
    from fastbowl.studies.optimisation import BallSpeedScore

    stat = args.robust_statistic
    if stat != "mean" and not (stat.startswith("p") and stat[1:].replace(".", "").isdigit()
                               and 0 < float(stat[1:]) < 100):
        raise InputError(None, "--robust-statistic", f"mean or pNN (a percentile), got {stat!r}")
    cons, table = _technique(ctx)
    score = BallSpeedScore(ctx.sim, table, cons)
    x_nom, obj_nom, sum_nom, n_nom = _optimised(score, table, args, common, "nominal")
    rng = np.random.default_rng([int(args.seed), 1])
    noise = Q.draw_noise(rng, args.robust_draws, len(ctx.sim.config.act))
    robust_score = RobustScore(score, noise, timing_sd, args.level_sd, stat)
    x_rob, stat_rob, _, n_rob = _optimised(robust_score, table, args, common, "robust")
    # both optima under the same fresh draws (independent of the optimisation's)
    fresh = Q.draw_noise(np.random.default_rng([int(args.seed), 2]), samples, len(ctx.sim.config.act))
    out = {}
    runs = n_nom + n_rob * args.robust_draws
    fun = ObjectiveRun(score)
    for label, x in (("nominal", x_nom), ("robust", x_rob)):
        act = table.kwargs(x, ctx.sim)["activations"]
        free = fun(act.ravel())[1]
        X = Q.apply_noise(act, fresh, timing_sd, args.level_sd).reshape(samples, -1)
        study = {"question": f"activation-noise/{label}-optimum", "seed": int(args.seed),
                 "bowler": str(ctx.bowler.path)}
        outs = evaluate_points(fun, X, study=study, **common)
        runs += len(X)
        out[label] = {"noise_free_ball_speed_mps": free["ball_speed_mps"],
                      "noise_free_penalty_mps": free["penalty_mps"],
                      "under_noise_ball_speed_mps": Q._stats([o["ball_speed_mps"] for o in outs]),
                      "released_fraction": float(np.mean([math.isfinite(o["ball_speed_mps"])
                                                          for o in outs])),
                      "beyond_constraints_fraction": float(np.mean([o["penalty_mps"] < 0
                                                                    for o in outs])),
                      "activations": act.tolist()}
    out.update({
        "statistic": stat, "draws_in_objective": int(args.robust_draws),
        "timing_sd_ms": timing_sd * 1000.0, "level_sd": args.level_sd,
        "evaluations": {"nominal": n_nom, "robust": n_rob},
        "top_speed_traded_mps": (out["nominal"]["noise_free_ball_speed_mps"]
                                 - out["robust"]["noise_free_ball_speed_mps"]),
        "mean_speed_change_under_noise_mps": (
            out["robust"]["under_noise_ball_speed_mps"].get("mean", math.nan)
            - out["nominal"]["under_noise_ball_speed_mps"].get("mean", math.nan)),
        "sd_change_under_noise_mps": (out["robust"]["under_noise_ball_speed_mps"].get("sd", math.nan)
                                      - out["nominal"]["under_noise_ball_speed_mps"].get("sd", math.nan)),
        "method": (f"both optimised from the bowler's technique over the technique study's 91 "
                   f"activations ({args.method}, {args.evaluations} evaluations each): the "
                   "nominal optimum the chapter-9 objective (ball speed + 9.2.1 penalties), the "
                   f"robust optimum the {stat} ball speed over {args.robust_draws} fixed noise "
                   "draws + the 9.2.1 penalties of its noise-free run; then both under the same "
                   f"{samples} fresh draws"),
        "runs": runs,
    })
    return out


def _segments(ctx, args, common):
    if not 0 < args.step < 0.5:
        raise InputError(None, "--step", "must be in (0, 0.5)")
    X = np.concatenate([np.array([[0, 0, 1.0]]), Q.segment_points(args.step)])
    outs = _evaluate("segments", ctx, X, "segments", args, common)
    nominal = outs[0]["ball_speed_mps"]
    rows = []
    k = 1
    for seg in Q.SEGMENTS:
        for prop in Q.PROPERTIES:
            up, dn = outs[k]["ball_speed_mps"], outs[k + 1]["ball_speed_mps"]
            k += 2
            rows.append({"segment": seg, "property": prop, "change_percent": 100 * args.step,
                         "ball_speed_plus_mps": up, "ball_speed_minus_mps": dn,
                         "sensitivity_mps_per_percent": (up - dn) / (2 * 100 * args.step),
                         "penalised": bool(outs[k - 2]["penalties_incurred"] or outs[k - 1]["penalties_incurred"])})
    rows.sort(key=lambda r: -abs(r["sensitivity_mps_per_percent"]) if math.isfinite(r["sensitivity_mps_per_percent"]) else 0)
    for rank, r in enumerate(rows, 1):
        r["rank"] = rank
    top = rows[:3]
    head = (f"nominal {nominal:.2f} m/s; largest: " +
            ", ".join(f"{r['segment']} {r['property']} ({r['sensitivity_mps_per_percent']:+.3f} m/s per %)" for r in top))
    return {"inputs": [{"name": f"{s}.{p}", "unit": "-", "change": f"x(1 +- {args.step:g})"}
                       for s in Q.SEGMENTS for p in Q.PROPERTIES],
            "results": {"nominal_ball_speed_mps": nominal, "sensitivities": rows,
                        "method": "central difference over the +-change; mass scales rigid and "
                                  "wobbling parts and their inertia, length scales lengths, COM "
                                  "positions and foot geometry and inertia by the square"},
            "runs": len(X), "headline": head}


def _com_direction(ctx, args, common):
    v0 = ctx.bowler["initial"]["com_velocity"]
    a0 = math.degrees(math.atan2(v0[1], v0[0]))
    if args.directions_deg:
        angles = number_list(args.directions_deg, "--directions-deg")
    else:
        angles = [a0 + d for d in np.arange(-10.0, 10.01, 2.5)]
    X = Q.com_direction_offsets(v0, angles)
    outs = _evaluate("initial", ctx, X, "com-direction", args, common)
    rows = [{"direction_deg": float(a), **o} for a, o in zip(angles, outs)]
    head = "; ".join(f"{r['direction_deg']:.1f} deg: knee min {r['front_knee_min_deg']:.1f} deg, "
                     f"{r['ball_speed_mps']:.2f} m/s" for r in rows[::max(1, len(rows) // 3)])
    return {"inputs": [{"name": "com_velocity_direction", "unit": "deg",
                        "values": [float(a) for a in angles],
                        "speed_mps": float(np.hypot(*v0)), "nominal_deg": a0}],
            "results": {"nominal_direction_deg": a0, "rows": rows,
                        "activations": "as the bowler's (not re-optimised)"},
            "runs": len(X), "headline": head}


def _search(args, checkpoint=None, resume=False):
    return dict(method=args.method, seed=int(args.seed), max_evaluations=int(args.evaluations),
                workers=args.workers, scheduler=args.scheduler, resume=resume)


def _technique(ctx):
    """The technique study (fastbowl optimise technique) on the question's bowler: the 9.2.1
    constraints from its own run, the 91 activation parameters of Table 8.1."""
    from fastbowl.studies.optimisation import matched_constraints, study_table

    cons = matched_constraints(ctx.sim)
    return cons, study_table("technique", cons)


def _optimised(score, table, args, common, tag):
    """Optimise ``score`` over ``table`` with the question's search options, the start point
    (the bowler's technique) always a candidate; returns (x, objective m/s, the run's summary,
    evaluations)."""
    from fastbowl.studies.optimisation import _checkpoint_for, _optimise

    ck = _checkpoint_for(common.get("checkpoint"), tag)
    res = _optimise(score, table, _search(args, resume=common.get("resume", False)),
                    common.get("progress"), ck)
    x0 = table.start(score.sim)
    obj, obj0 = score.evaluate(res.x)[0], score.evaluate(x0)[0]
    x, obj = (res.x, obj) if obj >= obj0 else (x0, obj0)
    run = getattr(score, "score", score).evaluate(x)[2]
    return x, obj, run.summary, int(res.nfev)


def joint_actions() -> dict[str, list[int]]:
    """Generator rows (ACTIONS order) of each joint: its flexor and extensor (the bowling
    shoulder: its extensor)."""
    from fastbowl.muscles.layout import ACTIONS

    out: dict[str, list[int]] = {}
    for i, a in enumerate(ACTIONS):
        out.setdefault(a.rsplit("_", 1)[0], []).append(i)
    return out


def _strength(ctx, args, common):
    from fastbowl.studies.optimisation import BallSpeedScore

    scales = number_list(args.scales, "--scales")
    if not scales or any(not 0.5 <= v <= 1.5 for v in scales):
        raise InputError(None, "--scales", "each scale must be in [0.5, 1.5]")
    cons, table = _technique(ctx)
    joints = joint_actions()
    n_act = len(ctx.sim.config.act)
    cases = [("baseline", None, 1.0)] + [(j, j, s) for j in joints for s in scales] + \
            [("all joints", "all", s) for s in scales]
    rows = []
    evaluations = 0
    for label, joint, scale in cases:
        strength = np.ones(n_act)
        if joint == "all":
            strength[:] = scale
        elif joint is not None:
            strength[joints[joint]] = scale
        score = BallSpeedScore(ctx.sim, table, cons, fixed={"strength": strength})
        tag = f"{label.replace(' ', '_')}-{scale:g}"
        x, obj, summ, nfev = _optimised(score, table, args, common, tag)
        evaluations += nfev
        speed = summ["ball_release_speed_mps"]
        rows.append({"joint": label, "scale": scale, "ball_speed_mps": speed,
                     "constraint_penalty_mps": obj - (speed or 0.0), "evaluations": nfev})
    base = rows[0]["ball_speed_mps"]
    for r in rows:
        r["gain_mps"] = (r["ball_speed_mps"] - base) if r["ball_speed_mps"] is not None else None
    ranking = []
    up, dn = max(scales), min(scales)
    for j in list(joints) + ["all joints"]:
        g_up = next((r["gain_mps"] for r in rows if r["joint"] == j and r["scale"] == up), None)
        g_dn = next((r["gain_mps"] for r in rows if r["joint"] == j and r["scale"] == dn), None)
        ranking.append({"joint": j, f"gain_at_x{up:g}_mps": g_up, f"gain_at_x{dn:g}_mps": g_dn,
                        "spread_mps": (g_up - g_dn) if g_up is not None and g_dn is not None else None})
    ranking[:-1] = sorted(ranking[:-1], key=lambda r: -(r["spread_mps"] or 0.0))
    for k, r in enumerate(ranking[:-1], 1):
        r["rank"] = k
    top = ranking[:3]
    head = f"re-optimised baseline {base:.2f} m/s; strength matters most at: " + ", ".join(
        f"{r['joint']} ({r['spread_mps']:+.2f} m/s from x{dn:g} to x{up:g})" for r in top)
    return {"inputs": [{"name": f"{j}.strength", "unit": "-", "values": scales,
                        "generators": [int(i) for i in rows_] } for j, rows_ in joints.items()],
            "results": {"cases": rows, "ranking": ranking,
                        "method": (f"each case: the technique study (91 activations, Table 8.1, "
                                   f"the 9.2.1 constraints) re-optimised with the joint's maximal "
                                   f"torques scaled ({args.method}, {args.evaluations} evaluations, "
                                   "from the bowler's activations); gains against the baseline "
                                   "re-optimised with the same budget")},
            "evaluations": evaluations, "runs": evaluations, "headline": head}


