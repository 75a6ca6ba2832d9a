"""``fastbowl study QUESTION``: the thesis's future-application questions (section 10.3)."""

from __future__ import annotations

import argparse
import hashlib
import sys
import time
from pathlib import Path

from fastbowl.cli._search import add_search_arguments

HELP = {
    "initial-conditions": "ball speed over the FFC state's measurement uncertainties",
    "activation-noise": "ball speed under noise in the activation timings and levels",
    "strength": "ball speed after re-optimising technique with each joint's strength scaled",
    "segments": "ball speed sensitivity to segment masses, lengths and inertias",
    "com-direction": "front-knee kinematics and ball speed over COM velocity directions at FFC",
}
#: per optimisation (strength: each re-optimised technique; activation-noise: the nominal and the
#: robust optimum, each candidate of the latter costing --robust-draws runs)
DEFAULT_EVALUATIONS = {"initial-conditions": 1, "activation-noise": 400, "strength": 400,
                       "segments": 1, "com-direction": 1}
DEFAULT_SAMPLES = {"initial-conditions": 256, "activation-noise": 200, "strength": 0,
                   "segments": 0, "com-direction": 9}


def register(sub) -> None:
    p = sub.add_parser("study", help="section 10.3 questions as studies",
                       description=__doc__ + "\n\n" + "\n".join(f"  {k}: {v}" for k, v in HELP.items()),
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("question", choices=tuple(HELP), metavar="QUESTION",
                   help="one of: " + ", ".join(HELP))
    p.add_argument("--bowler", default="felton2014", help="built-in name or bowler TOML")
    p.add_argument("--out", required=True, help="output folder (written all-or-nothing)")
    p.add_argument("--samples", type=int, default=None, metavar="N",
                   help="sample size (default per question: " +
                        ", ".join(f"{k} {v}" for k, v in DEFAULT_SAMPLES.items() if v) + ")")
    p.add_argument("--landing-distance", type=float, default=None, metavar="M",
                   help="release at this landing distance (default: the bowler's own run's)")
    p.add_argument("--timing-sd-ms", default="0,2.5,5,10", metavar="LIST",
                   help="activation-noise: timing SDs of the sweep, ms (default 0,2.5,5,10); "
                        "the distribution is reported at 5 ms or the largest below it")
    p.add_argument("--level-sd", type=float, default=0.02,
                   help="activation-noise: SD of the activation levels (default 0.02)")
    p.add_argument("--from", dest="from_", default=None, metavar="BOWLER_OR_OUT",
                   help="activation-noise: an optimised technique too (a bowler TOML, or an "
                        "output folder holding bowler.toml)")
    p.add_argument("--step", type=float, default=0.05,
                   help="segments: relative change (default 0.05)")
    p.add_argument("--directions-deg", default=None, metavar="LIST",
                   help="com-direction: COM velocity directions, deg from the horizontal "
                        "(default: the bowler's +-10 deg in 2.5 deg steps)")
    p.add_argument("--robust-draws", type=int, default=8, metavar="K",
                   help="activation-noise: noise draws in the robust objective (0: no robust "
                        "optimum; default 8)")
    p.add_argument("--robust-statistic", default="mean", metavar="STAT",
                   help="activation-noise: what the robust optimum maximises: mean or pNN "
                        "(a percentile, e.g. p10); default mean")
    p.add_argument("--scales", default="0.95,1.05", metavar="LIST",
                   help="strength: maximal-torque scales of each joint (default 0.95,1.05)")
    add_search_arguments(p, default_method="cmaes", default_evaluations=0)
    for a in p._actions:
        if a.dest == "evaluations":
            a.default = None
            a.help = ("evaluations per optimisation (default: " +
                      ", ".join(f"{k} {v}" for k, v in DEFAULT_EVALUATIONS.items() if v > 1) + ")")
    p.set_defaults(func=run)


def run(args) -> int:
    from fastbowl import __version__
    from fastbowl.errors import InputError
    from fastbowl.io import atomic_output_dir, write_json
    from fastbowl.studies import questions as Q
    from fastbowl.studies.write_bowler import bowler_file

    if args.samples is not None and args.samples < 1:
        raise InputError(None, "--samples", "must be >= 1")
    if args.resume and args.checkpoint is None:
        raise InputError(None, "--resume", "needs --checkpoint")
    t0 = time.perf_counter()
    ctx = Q.context(args.bowler, args.landing_distance)
    src = bowler_file(args.bowler)
    samples = args.samples if args.samples is not None else DEFAULT_SAMPLES[args.question]
    if args.evaluations is None:
        args.evaluations = DEFAULT_EVALUATIONS[args.question]
    if args.evaluations < 1:
        raise InputError(None, "--evaluations", "must be >= 1")
    if args.robust_draws < 0:
        raise InputError(None, "--robust-draws", "must be >= 0")
    common = dict(workers=args.workers, scheduler=args.scheduler, checkpoint=args.checkpoint,
                  resume=args.resume, progress=None)
    from fastbowl.studies import question_runs as R

    result = R.run_question(args.question, ctx, args, samples, common)
    doc = {
        "question": args.question,
        "bowler": str(src),
        "bowler_sha256": hashlib.sha256(src.read_bytes()).hexdigest(),
        "release_rule": "landing_distance (thesis 9.1; the bowler's own run unless --landing-distance)",
        "landing_distance_m": ctx.landing_distance_m,
        "seed": args.seed,
        "samples": samples,
        "method": args.method if args.question in ("strength", "activation-noise") else None,
        "evaluations_per_optimisation": (args.evaluations if args.question in
                                         ("strength", "activation-noise") else None),
        **result,
        "wall_time_s": time.perf_counter() - t0,
        "fastbowl_version": __version__,
        "command": " ".join(["fastbowl"] + sys.argv[1:]) if sys.argv else None,
    }
    from fastbowl.provenance import provenance

    doc["provenance"] = provenance({"bowler": args.bowler, "from": args.from_}, seed=args.seed)
    with atomic_output_dir(args.out) as out:
        write_json(out / "study.json", doc)
        if args.plot:
            from fastbowl.report import question_figures as F

            F.plot(args.question, doc, Path(out))
    sp = result.get("headline")
    print(f"{args.question}: {sp}" if sp else args.question)
    print(f"wrote {args.out}/study.json ({doc['runs']} runs, {doc['wall_time_s']:.0f} s)")
    return 0
