"""``fastbowl match --bowler B (--performance DIR | --targets TARGETS.toml) --out OUT``: match the
torque-driven model to a recorded delivery (chapter 8): the 119 parameters of section 8.2 varied
to minimise eq 8.3 plus the 8.3.2 penalties. Writes OUT/match.json, OUT/bowler.toml (the matched
bowler) and, with --plot, Figures 8.5-8.9 and 8.11. Reference: docs/match.md."""

from __future__ import annotations

import argparse

#: measured on the twin experiment and the re-match (docs/match.md): CMA-ES from the bowler's
#: values with a step of 0.1 of each parameter's range
DEFAULT_METHOD = "cmaes"
DEFAULT_EVALUATIONS = 3000
SIGMA0 = 0.1
COMPONENT_KEYS = ("S1_force_percent", "S2_com_percent", "S3_trunk_deg", "S4_ball_percent",
                  "S5_time_percent", "S6_joint_angles_deg")


def register(subparsers) -> None:
    from fastbowl.cli._search import add_search_arguments

    p = subparsers.add_parser("match", help="match the torque-driven model to a recorded delivery "
                              "(chapter 8)", description=__doc__)
    p.add_argument("--bowler", required=True, help="built-in bowler name or bowler TOML file")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--performance", metavar="DIR", help="a `fastbowl process` folder: all six "
                     "components of eq 8.3 are computed")
    src.add_argument("--targets", metavar="TARGETS.toml", help="published figures (docs/match.md): "
                     "only the components they define enter the score")
    p.add_argument("--out", required=True, help="output folder (replaced only when the run succeeds)")
    p.add_argument("--bounds", metavar="BOUNDS.toml", help="override parameter bounds: "
                   "'name = [low, high]' in SI units (names: docs/match.md)")
    p.add_argument("--no-identifiability", dest="identifiability", action="store_false",
                   help="skip match.json's identifiability (120 more runs; docs/match.md)")
    p.add_argument("--noise-replicates", type=int, default=4, metavar="K",
                   help="identifiability's noise check (with --performance): K re-noised replicates of "
                        "the matched run (synth + process each; 0: curvature only; docs/match.md)")
    add_search_arguments(p, default_method=DEFAULT_METHOD, default_evaluations=DEFAULT_EVALUATIONS)
    p.set_defaults(func=run)


def _read_bounds(path):
    from fastbowl.schema import load_toml

    data = load_toml(path)
    flat = {}

    def walk(d, prefix):
        for k, v in d.items():
            name = f"{prefix}{k}"
            if isinstance(v, dict):
                walk(v, name + ".")
            else:
                flat[name] = v
    walk(data, "")
    if not flat:
        from fastbowl.errors import InputError

        raise InputError(path, None, 'no bounds in the file (expected "name" = [low, high])')
    return flat


#: output step of the run that times the contact order and the force trace (s)
FINE_DT = 1e-4


def contact_order(result) -> list[dict]:
    """Front-foot contact points in the order they first carry a vertical force (> 1 N)."""
    import numpy as np

    out = []
    for pt in ("front_toe", "front_mtp", "front_heel"):
        fy = np.asarray(result.grf[pt])[:, 1]
        hit = np.nonzero(fy > 1.0)[0]
        if hit.size:
            out.append({"point": pt, "first_contact_s": float(result.time[hit[0]]),
                        "peak_vertical_N": float(fy.max())})
    return sorted(out, key=lambda d: d["first_contact_s"])


def force_trace(result) -> dict:
    """Front vertical force FFC -> release: first peak, its time, the minimum after it and the
    largest force after that minimum (the thesis's 'almost decays to zero', 10.1.1)."""
    import numpy as np

    t = np.asarray(result.time)
    fy = np.asarray(result.grf["front_total"])[:, 1]
    t_end = result.release_time if result.release_time is not None else t[-1]
    m = t <= t_end + 1e-12
    t, fy = t[m], fy[m]
    i = int(np.argmax(fy))
    j = i + int(np.argmin(fy[i:]))
    k = j + int(np.argmax(fy[j:]))
    return {"peak_N": float(fy[i]), "peak_time_s": float(t[i]),
            "min_after_peak_N": float(fy[j]), "min_time_s": float(t[j]),
            "max_after_min_N": float(fy[k]), "max_after_min_time_s": float(t[k]),
            "at_release_N": float(fy[-1])}


def run(args: argparse.Namespace) -> int:
    import math
    import time
    from pathlib import Path

    import numpy as np

    from fastbowl.bowler import load_bowler
    from fastbowl.cli._search import search_kwargs
    from fastbowl.errors import InputError
    from fastbowl.io import atomic_output_dir, write_json
    from fastbowl.optimise import minimize
    from fastbowl.scoring import read_recording, read_targets
    from fastbowl.simulate.simulator import Simulator
    from fastbowl.studies.matching import (MatchObjective, anchors_after, inert_parameters,
                                           matching_table)
    from fastbowl.studies.write_bowler import write_bowler

    if args.evaluations < 1:
        raise InputError(None, "--evaluations", f"must be >= 1, got {args.evaluations}")
    if getattr(args, "noise_replicates", 4) < 0:
        raise InputError(None, "--noise-replicates", f"must be >= 0, got {args.noise_replicates}")
    bowler = load_bowler(args.bowler)
    if args.performance:
        against = read_recording(args.performance)
        if against.bowler is not None and against.bowler != bowler.name:
            raise InputError(str(Path(args.performance) / "performance.json"), "source.bowler",
                             f"processed for bowler {against.bowler!r}, not {bowler.name!r}")
    else:
        against = read_targets(args.targets)
    # the model's inputs (initial conditions, angle-driven joints, trunk functions) are the
    # bowler file's, so that OUT/bowler.toml alone reproduces the match (docs/match.md)
    sim = Simulator(bowler, "torque")
    overrides = _read_bounds(args.bounds) if args.bounds else None
    table = matching_table(sim, overrides, source=args.bounds)
    fun = MatchObjective(sim, table, against)
    x0 = table.start(sim)
    start_score, _ = fun(x0)

    t0 = time.perf_counter()
    res = minimize(fun, table.bounds, **search_kwargs(args), progress=None,
                   **({"x0": x0, "sigma0": SIGMA0} if args.method == "cmaes" else {}))
    wall = time.perf_counter() - t0
    x = np.array(res.x, dtype=float)
    if not math.isfinite(res.fun) or (math.isfinite(start_score) and start_score < res.fun):
        # the search never did better than the bowler's own values: keep them
        x = x0.copy()
    base = table.base_values(sim)
    for i in inert_parameters(sim, table):
        x[i] = base[i]
    result, s = fun.evaluate(x, observe="full")
    if result.summary.get("status") != "ok":
        raise InputError(None, "match", f"the matched run failed ({result.summary.get('status')})")

    # the contact order and the force trace at a 0.1 ms output step
    fine_sim = Simulator(bowler, "torque", output_dt=FINE_DT)
    fine = fine_sim.run(**table.kwargs(x, fine_sim), observe="summary")
    against_opt = f"--performance {args.performance}" if args.performance else f"--targets {args.targets}"
    how = (f"matched by `fastbowl match --bowler {args.bowler} {against_opt} --method {args.method} "
           f"--evaluations {args.evaluations} --seed {args.seed}` ({res.nfev} evaluations, score "
           f"{s['score_percent']:.3f} %)")
    reproduce = "fastbowl simulate --bowler OUT/bowler.toml --mode torque"
    summary = result.summary
    out = {
        "score_percent": s["score_percent"],
        "fit_percent": s["fit_percent"],
        "penalty_percent": s["penalty_percent"],
        "components": {k: s[k] for k in COMPONENT_KEYS},
        "components_used": s["components_used"],
        "joint_rms_deg": s["joint_rms_deg"],
        "penalties": s["penalties"],
        "penalties_incurred": s["penalties_incurred"],
        "ball_release_speed_mps": s["ball_release_speed_mps"],
        "ball_release_velocity_mps": s["ball_release_velocity_mps"],
        # the simulation's own (exact release point); the score's S4 uses the output samples
        "landing_distance_m": summary.get("landing_distance_m"),
        "target_ball_velocity_mps": s.get("target_ball_velocity_mps"),
        "com_velocity_release_mps": s["com_velocity_release_mps"],
        "com_velocity_ffc_mps": summary.get("com_velocity_ffc_mps"),
        "release_time_s": s["release_time_s"],
        "trunk_angle_release_deg": s["trunk_angle_release_deg"],
        "force_trace": force_trace(fine),
        "contact_order": contact_order(fine),
        "start_score_percent": start_score,
        "parameters": table.as_dict(x),
        "bounds": table.bounds_dict(),
        "parameters_at_bounds": [p.name for p, v in zip(table, x)
                                 if min(v - p.low, p.high - v) <= 1e-9 * (p.high - p.low)],
        "inert_parameters": [table.parameters[i].name for i in inert_parameters(sim, table)],
        "evaluations": res.nfev,
        "seed": args.seed,
        "method": args.method,
        "message": res.message,
        "history": res.history,
        "wall_time_s": wall,
        "against": {"performance": args.performance} if args.performance else {"targets": args.targets},
        "bowler": bowler.name,
        "reproduce": reproduce,
        "identifiability": (fun.identifiability(x, s["score_percent"], skip=inert_parameters(sim, table),
                                                folder=args.performance, seed=args.seed,
                                                replicates=getattr(args, "noise_replicates", 4))
                            if args.identifiability else None),
    }
    from fastbowl.provenance import provenance

    out["provenance"] = provenance({"bowler": args.bowler, "performance": args.performance,
                                    "targets": args.targets, "bounds": args.bounds}, seed=args.seed)
    with atomic_output_dir(args.out) as tmp:
        write_bowler(bowler, table, x, sim, tmp / "bowler.toml", how,
                     anchors=anchors_after(sim, table, x))
        write_json(tmp / "match.json", out)
        if args.plot:
            from fastbowl.report.match_figures import write_match_figures

            from fastbowl.performance.folder import read_folder

            write_match_figures(tmp, result, read_folder(args.performance) if args.performance else None)
            if out["identifiability"] is not None:
                from fastbowl.report.figures import identifiability_figure

                identifiability_figure(out["identifiability"], tmp / "identifiability.png")
    comps = ", ".join(f"{k.split('_')[0]} {s[k]:.3g}" for k in s["components_used"])
    print(f"wrote {args.out}: score {s['score_percent']:.3f} % (start {start_score:.3f} %; {comps}; "
          f"penalties {s['penalty_percent']:.3g}) after {res.nfev} evaluations, {wall:.0f} s")
    return 0
