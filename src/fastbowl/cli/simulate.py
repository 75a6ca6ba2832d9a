"""``fastbowl simulate``: run the model on a bowler and write a run folder."""

from __future__ import annotations

import argparse


def register(sub) -> None:
    p = sub.add_parser(
        "simulate", help="simulate the front foot contact phase of a bowler",
        description="Simulate from front foot contact to ball release and write DIR/summary.json "
                    "plus time series (CSV and OpenSim .sto).",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--bowler", default="felton2014", help="built-in bowler name or bowler TOML file")
    p.add_argument("--mode", choices=("angle", "torque"), default="torque",
                   help="angle: every joint driven by its history; torque: the torque-driven joints free")
    p.add_argument("--out", required=True, help="output folder (replaced only when the run succeeds)")
    p.add_argument("--performance", metavar="DIR",
                   help="a `fastbowl process` folder: drive every joint with its recorded angles and "
                   "start from its initial conditions (--mode angle)")
    p.add_argument("--torques", help="CSV of joint torques (column time, then joint names; Nm, "
                   "generalised q-positive sense; linear in time) for --mode torque")
    p.add_argument("--activations", help="TOML of activation profiles for --mode torque: tables "
                   "[activations.<action>] (or [torque.activations.<action>]) with a0, a1, ts1, tr1, "
                   "a2, ts2, tr2; default: the bowler's own (felton2014: Appendix 11, the matched trial)")
    p.add_argument("--allow-out-of-bounds", action="store_true",
                   help="accept activation parameters outside the Table 8.1 bounds")
    p.add_argument("--method", default="auto", help="integrator: auto (kutta_merson, the thesis's "
                   "Merson 4th order; ark436, implicit in the CC angles, when torque generators "
                   "are on: both measured best, docs/simulator.md), kutta_merson, dopri5, bs3, "
                   "rk4, ark324, ark436, ark548")
    p.add_argument("--rtol", type=float, default=None, help="relative error tolerance (default "
                   "1e-5, fastbowl.simulate.api.RTOL, chosen from measured errors, docs/simulator.md; "
                   "the thesis's Kutta-Merson runs: 1e-7)")
    p.add_argument("--atol", type=float, default=None, help="absolute error tolerance (default 1e-6, "
                   "api.ATOL; thesis: 1e-8)")
    p.add_argument("--output-dt", type=float, default=1e-3, help="time between output samples (s)")
    p.add_argument("--after-release", type=float, default=0.0,
                   help="continue this long (s) after release with the ball in flight")
    p.add_argument("--plot", action="store_true", help="also write a stick-figure filmstrip and plots (PNG)")
    p.set_defaults(func=run)


def _read_torques(path: str):
    import numpy as np

    from fastbowl.bowler import JOINTS
    from fastbowl.errors import InputError

    from fastbowl.schema import read_csv

    cols = read_csv(path, required=("time",), increasing="time", min_rows=1)
    header = list(cols)
    if header[0] != "time":
        raise InputError(path, "time", "the first column must be 'time'")
    for h in header[1:]:
        if h not in JOINTS:
            raise InputError(path, h, f"unknown joint (expected some of: {', '.join(JOINTS)})")
    data = np.column_stack([cols[h] for h in header])
    table = np.zeros((data.shape[0], 14))
    table[:, 0] = data[:, 0]
    for i, h in enumerate(header[1:], start=1):
        table[:, 1 + JOINTS.index(h)] = data[:, i]
    return table


def _read_activations(path: str):
    from fastbowl.errors import InputError
    from fastbowl.schema import load_toml

    data = load_toml(path)
    acts = data.get("activations", data.get("torque", {}).get("activations"))
    if not isinstance(acts, dict):
        raise InputError(path, "activations", "missing table ([activations.<action>])")
    return acts


def run(args) -> int:
    import json

    from fastbowl.errors import InputError
    from fastbowl.io import atomic_output_dir
    from fastbowl.simulate import simulate
    from fastbowl.simulate.output import write_run

    torques = _read_torques(args.torques) if args.torques else None
    if torques is not None and args.mode != "torque":
        raise InputError(args.torques, None, "--torques applies to --mode torque only")
    acts = _read_activations(args.activations) if args.activations else None
    if acts is not None and args.mode != "torque":
        raise InputError(args.activations, None, "--activations applies to --mode torque only")
    if acts is not None:
        # validate against the bowler's generators before anything runs, naming the file
        from fastbowl.bowler import load_bowler
        from fastbowl.muscles.pack import pack_activations

        b = load_bowler(args.bowler)
        pack_activations({**b.get("torque", {}), "activations": acts}, args.activations,
                         allow_out_of_bounds=args.allow_out_of_bounds)
    bowler = args.bowler
    if args.performance:
        if args.mode != "angle":
            raise InputError(args.performance, None, "--performance drives the angle-driven model: use --mode angle")
        from fastbowl.bowler import load_bowler
        from fastbowl.simulate.performance_input import bowler_with_performance

        bowler = bowler_with_performance(load_bowler(args.bowler), args.performance)
    tol = {k: v for k, v in (("rtol", args.rtol), ("atol", args.atol)) if v is not None}
    result = simulate(bowler, args.mode, method=args.method, **tol,
                      output_dt=args.output_dt, after_release_s=args.after_release, torques=torques,
                      activations=acts, allow_out_of_bounds=args.allow_out_of_bounds)
    from fastbowl.provenance import provenance

    result.summary["provenance"] = provenance(
        {"bowler": args.bowler, "performance": args.performance, "torques": args.torques,
         "activations": args.activations})
    with atomic_output_dir(args.out) as tmp:
        write_run(result, tmp)
        if args.plot:
            from fastbowl.report.figures import write_figures
            write_figures(result, tmp)
    s = result.summary
    keys = ("bowler", "mode", "status", "status_reason", "release_time_s", "ball_release_speed_mps",
            "com_velocity_ffc_mps", "com_velocity_release_mps", "impulse_Ns", "net_impulse_Ns",
            "peak_grf_N", "rhs_evaluations", "wall_time_s")
    print(json.dumps({k: s[k] for k in keys}, indent=2))
    print(f"wrote {args.out}/summary.json and time series")
    return 0 if s["status"] == "ok" else 3
