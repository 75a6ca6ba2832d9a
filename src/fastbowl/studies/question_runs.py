"""Run each section-10.3 question: draw its points from the seed, evaluate them (workers, Dask,
checkpoint) and analyse them (fastbowl.studies.questions). Returns the study.json body."""

from __future__ import annotations

import math

import numpy as np

from fastbowl.errors import InputError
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
    sds = sorted(set(Q_ms / 1000.0 for Q_ms in _floats(args.timing_sd_ms)))
    if any(s < 0 for s in sds):
        raise InputError(None, "--timing-sd-ms", "SDs must be >= 0")
    if args.level_sd < 0:
        raise InputError(None, "--level-sd", "must be >= 0")
    main = max([s for s in sds if s <= 0.005 + 1e-12] or sds[:1])
    return sds, main


def _floats(text):
    from fastbowl.cli.study import _floats as f

    return f(text, "--timing-sd-ms")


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
    inputs = [{"name": f"{a}.{c}", "unit": "s" if c in Q.TIMING_COLUMNS else "-",
               "distribution": f"nominal + N(0, {'timing SD' if c in Q.TIMING_COLUMNS else 'level SD'})"}
              for a in ("every generator",) for c in Q.TIMING_COLUMNS + ("a0", "a1", "a2")]
    return {"inputs": inputs, "timing_sd_ms": [s * 1000 for s in sds], "level_sd": args.level_sd,
            "results": results, "runs": runs, "headline": head,
            "robust_optimum": None,
            "robust_optimum_note": "not computed by this version: it needs the technique study's "
                                   "parameter table (fastbowl optimise technique)"}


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
        angles = _floats(args.directions_deg)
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


def _strength(ctx, args, common):
    raise InputError(None, "strength", "this question needs the technique optimisation of "
                     "`fastbowl optimise`; not available in this version")
