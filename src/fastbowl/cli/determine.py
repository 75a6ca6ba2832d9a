"""``fastbowl determine --bowler B --trials P1 P2 P3 [--evaluate P4] --out OUT``: the
viscoelastic parameters of chapter 7, found by matching the angle-driven model to several
recorded deliveries at once (``fastbowl process`` folders), and optionally evaluated on another.

Writes OUT/determine.json (scores in the Table 7.2/7.4 layout, parameters, bounds, budget),
OUT/bowler.toml (the input bowler with the determined values written in place) and with --plot
Figures 7.3/7.4 (GRF per trial) and 7.5 (stick figures). Reference: docs/determine.md."""

from __future__ import annotations

import argparse

from fastbowl.cli._search import add_search_arguments, search_kwargs

#: default search (measured on the twin experiment, docs/determine.md)
DEFAULT_METHOD = "cmaes"
DEFAULT_EVALUATIONS = 3000
#: the evaluation trial's search (4 parameters): this share of the budget, at least the minimum
EVALUATION_SHARE = 0.1
EVALUATION_MIN = 40


def register(sub) -> None:
    p = sub.add_parser("determine", help="determine the viscoelastic parameters from recorded trials (chapter 7)",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--bowler", required=True, help="built-in bowler name or bowler TOML file")
    p.add_argument("--trials", nargs="+", required=True, metavar="DIR",
                   help="performance folders (fastbowl process) matched at once")
    p.add_argument("--evaluate", metavar="DIR", default=None,
                   help="a further performance folder simulated with the determined parameters (7.5)")
    p.add_argument("--out", required=True, help="output folder (replaced only when the run succeeds)")
    p.add_argument("--no-identifiability", dest="identifiability", action="store_false",
                   help="skip determine.json's identifiability (n + 1 more runs per trial; docs/determine.md)")
    p.add_argument("--noise-replicates", type=int, default=4, metavar="K",
                   help="identifiability's noise check: K re-noised replicates of the trials (synth + "
                        "process + one run each; 0: curvature only; docs/determine.md)")
    add_search_arguments(p, default_method=DEFAULT_METHOD, default_evaluations=DEFAULT_EVALUATIONS)
    p.set_defaults(func=run)


def evaluation_budget(evaluations: int) -> int:
    return max(EVALUATION_MIN, int(EVALUATION_SHARE * evaluations))


def determine(args, progress=None) -> dict:
    """Run the determination (and evaluation) of the parsed arguments; returns
    {"document": determine.json, "study", "x", "evaluation": (Evaluation, x) or None}."""
    import time

    from fastbowl.bowler import load_bowler
    from fastbowl.errors import InputError
    from fastbowl.optimise import minimize
    from fastbowl.studies.determination import Determination, Evaluation, read_trials

    if args.evaluations is None or args.evaluations < 1:
        raise InputError(None, "--evaluations", f"must be >= 1, got {args.evaluations}")
    if getattr(args, "noise_replicates", 4) < 0:
        raise InputError(None, "--noise-replicates", f"must be >= 0, got {args.noise_replicates}")
    bowler = load_bowler(args.bowler)
    folders = list(args.trials) + ([args.evaluate] if args.evaluate else [])
    trials = read_trials(folders)   # every folder valid and from one bowler before any search
    study = Determination(bowler, None, trials=trials[:len(args.trials)])
    x0 = study.start()
    start_score, _ = study(x0)
    t0 = time.perf_counter()
    kw = search_kwargs(args)
    res = minimize(study, study.table.bounds, x0=x0, progress=progress, **kw)
    x = res.x if res.fun <= start_score else x0   # never worse than the start
    best = min(float(res.fun), float(start_score))
    if not best < float("inf"):
        raise InputError(None, "--trials", "every simulation failed, the start included")
    doc = {
        "score_percent": best,
        "start_score_percent": float(start_score),
        "trials": study.report(x),
        "evaluation": None,
        "parameters": study.table.as_dict(x),
        "bounds": study.table.bounds_dict(),
        "units": {p.name: p.unit for p in study.table},
        "sources": {p.name: p.source for p in study.table},
        "penalties_incurred": False,
        "evaluations": int(res.nfev),
        "seed": int(args.seed),
        "method": args.method,
        "message": res.message,
    }
    ev = None
    if args.evaluate:
        ev = Evaluation(bowler, args.evaluate, study.table, x, number=len(args.trials) + 1)
        ekw = dict(kw)
        ekw["max_evaluations"] = evaluation_budget(args.evaluations)
        if kw.get("checkpoint"):
            from pathlib import Path

            ekw["checkpoint"] = f"{kw['checkpoint']}.evaluate"
            # killed before the evaluation began: it starts now
            ekw["resume"] = bool(kw.get("resume")) and Path(ekw["checkpoint"]).exists()
        ev_x0 = ev.start()
        ev_start, _ = ev(ev_x0)
        er = minimize(ev, ev.free.bounds, x0=ev_x0, progress=progress, **ekw)
        ex = er.x if er.fun <= ev_start else ev_x0
        e = ev.report(ex, len(args.trials) + 1)
        e.update({"start_score_percent": float(ev_start), "parameters": ev.free.as_dict(ex),
                  "bounds": ev.free.bounds_dict(), "evaluations": int(er.nfev)})
        doc["evaluation"] = e
        ev = (ev, ex)
    doc["penalties_incurred"] = any(t["penalties_incurred"] for t in doc["trials"]) or bool(
        doc["evaluation"] and doc["evaluation"]["penalties_incurred"])
    doc["identifiability"] = (study.identifiability(x, best, replicates=getattr(args, "noise_replicates", 4),
                                                    seed=args.seed)
                              if getattr(args, "identifiability", True) else None)
    doc["wall_s"] = time.perf_counter() - t0
    return {"document": doc, "study": study, "x": x, "evaluation": ev}


def run(args) -> int:
    from fastbowl.io import atomic_output_dir, write_json
    from fastbowl.studies.write_bowler import write_bowler

    out = determine(args)
    doc, study, x = out["document"], out["study"], out["x"]
    how = (f"fastbowl determine ({doc['method']}, seed {doc['seed']}, {doc['evaluations']} evaluations, "
           f"score {doc['score_percent']:.2f} %, trials {', '.join(t.folder for t in study.trials)})")
    from fastbowl.provenance import provenance

    doc["provenance"] = provenance({"bowler": args.bowler, "trials": args.trials,
                                    "evaluate": args.evaluate}, seed=args.seed)
    with atomic_output_dir(args.out) as tmp:
        write_json(tmp / "determine.json", doc)
        write_bowler(study.bowler, study.table, x, study.sims[0], tmp / "bowler.toml", how)
        if args.plot:
            from fastbowl.report.determine_figures import write_determine_figures

            def entry(label, trial, r):
                rec = trial.recording
                return {"label": label, "grf_time": rec.grf_time, "grf": rec.grf,
                        "recorded_release": rec.contact_time, "markers": trial.markers, "result": r}

            runs = [entry(f"trial {i + 1}", t, study.score_trial(x, i, observe="full")[1])
                    for i, t in enumerate(study.trials)]
            if out["evaluation"] is not None:
                ev, ex = out["evaluation"]
                runs.append(entry(f"evaluation (trial {len(study.trials) + 1})", ev.trial,
                                  ev.score_x(ex, observe="full")[1]))
            write_determine_figures(runs, tmp)
            if doc.get("identifiability") is not None:
                from fastbowl.report.figures import identifiability_figure

                identifiability_figure(doc["identifiability"], tmp / "identifiability.png")
    print(f"wrote {args.out}: score {doc['score_percent']:.2f} % over {len(study.trials)} trials"
          + (f", evaluation {doc['evaluation']['score_percent']:.2f} %" if doc["evaluation"] else "")
          + f", {doc['evaluations']} evaluations, penalties {'yes' if doc['penalties_incurred'] else 'none'}")
    return 0
