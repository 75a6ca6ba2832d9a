"""``fastbowl optimise STUDY``: the chapter-9 optimisations of the matched bowler for ball release
speed (technique, configuration, strength, runup); reference docs/optimise-studies.md."""

from __future__ import annotations

import argparse


def register(sub) -> None:
    from fastbowl.cli._search import add_search_arguments

    # (fastbowl.studies.optimisation imports the simulator: its defaults are repeated here as
    # numbers checked by tests/studies/test_optimise_cli.py, so `fastbowl --help` stays fast)
    p = sub.add_parser(
        "optimise", help="optimise the matched bowler for ball release speed (thesis chapter 9)",
        description="Maximise ball release speed under the 9.2.1 constraints and the 9.1 release "
                    "rule. STUDY: technique (91 activation parameters), configuration (115: "
                    "activations, FFC configuration, trunk-function translations), strength "
                    "(x1.05 maximal torques, from a configuration optimum), runup (activations "
                    "per COM speed at FFC, from a configuration optimum). Writes OUT/study.json "
                    "and OUT/bowler.toml. --evaluations auto (the default): independent "
                    "restarts of equal budgets (a sixth of the ceiling; strength a quarter, "
                    "runup a third) until "
                    "the best two agree within 0.05 m/s and the last doubling of the budget "
                    "gained less than 0.05 m/s, within a ceiling of evaluations (per speed for "
                    "runup): technique 60000, configuration 90000, strength 40000, runup 6000; "
                    "--evaluations N: one run of N. Reference docs/optimise-studies.md.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("study", metavar="STUDY", choices=("technique", "configuration", "strength", "runup"),
                   help="technique | configuration | strength | runup")
    p.add_argument("--bowler", default="felton2014", help="the matched bowler (name or TOML)")
    p.add_argument("--out", required=True, help="output folder (replaced only when the study succeeds)")
    p.add_argument("--from", dest="from_dir", default=None, metavar="OUT_OF_ANOTHER_STUDY",
                   help="the configuration study's output folder (strength, runup)")
    p.add_argument("--speeds", default="4.5,5.0,5.5,6.0,6.5,7.0",
                   help="runup: horizontal COM velocities at FFC (m/s)")
    add_search_arguments(p, default_method="cmaes", default_evaluations="auto",
                         evaluations_type=_evaluations,
                         evaluations_help="'auto' (restarts until converged, within the study's "
                                          "ceiling) or a fixed budget N >= 1")
    p.add_argument("--constraints", choices=("al", "penalties"), default="al",
                   help="cmaes: how the search ranks its samples -- al: the 9.2.1 rows as "
                        "constraints (augmented Lagrangian), penalties: by the penalised ball "
                        "speed; the reported objective is the penalised ball speed either way")
    p.add_argument("--covariance", choices=("diagonal", "full"), default="diagonal",
                   help="cmaes: the search's covariance -- diagonal: separable CMA-ES (pycma's "
                        "CMA_diagonal; learns each parameter's scale ~n times faster), full: "
                        "the full covariance matrix")
    p.add_argument("--ceiling", type=int, default=None, metavar="N",
                   help="--evaluations auto: the ceiling of evaluations in all (per speed for "
                        "runup; default: the study's, see above)")
    p.set_defaults(func=run)


def _evaluations(text):
    """'auto' or an integer (checked >= 1 in run, as an InputError)."""
    if str(text).strip().lower() == "auto":
        return "auto"
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be 'auto' or an integer, got {text!r}") from None


def run(args) -> int:
    import json

    from fastbowl.cli._search import search_kwargs
    from fastbowl.errors import InputError
    from fastbowl.studies import optimisation as O

    speeds = O.parse_speeds(args.speeds)
    if args.evaluations is None:
        args.evaluations = O.DEFAULT_EVALUATIONS[args.study]
    if args.evaluations != O.AUTO and args.evaluations < 1:
        raise InputError(None, "--evaluations", f"must be 'auto' or >= 1, got {args.evaluations}")
    if args.ceiling is not None:
        if args.evaluations != O.AUTO:
            raise InputError(None, "--ceiling", "only with --evaluations auto")
        if args.ceiling < 8:
            raise InputError(None, "--ceiling", f"must be >= 8, got {args.ceiling}")
    if args.seed < 0:
        raise InputError(None, "--seed", f"must be >= 0, got {args.seed}")
    search = search_kwargs(args)
    if args.ceiling is not None:
        search["ceiling"] = args.ceiling
    if args.constraints != "al":
        if args.method != "cmaes":
            raise InputError(None, "--constraints", "only with --method cmaes (the GA and SA "
                                                    "rank by the penalised ball speed)")
        search["method_options"] = {"constraints": None}
    if args.covariance != "diagonal":
        if args.method != "cmaes":
            raise InputError(None, "--covariance", "only with --method cmaes")
        search.setdefault("method_options", {})["cma_options"] = {"CMA_diagonal": False}
    data = O.run_study(args.study, args.out, bowler=args.bowler, search=search,
                       from_dir=args.from_dir, speeds=speeds, plot=args.plot)
    keys = ("study", "baseline_ball_speed_mps", "optimised_ball_speed_mps", "improvement_percent",
            "penalties_incurred", "evaluations", "method", "seed", "wall_time_s")
    out = {k: data[k] for k in keys}
    out["converged"] = data["convergence"]["converged"]
    print(json.dumps(out, indent=2))
    print(f"wrote {args.out}/study.json and {args.out}/bowler.toml")
    print(O.convergence_line(data["convergence"]))
    return 0
