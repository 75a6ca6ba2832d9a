"""``fastbowl fit-strength``: fit the nine-parameter torque surface to dynamometer data."""

from __future__ import annotations

import argparse


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "fit-strength",
        help="fit the 9-parameter maximal voluntary torque surface (eqs 6.1-6.5) to dynamometer data",
        description="Fit T_MVC(theta, omega) = T_theta * T_omega * a(omega) (thesis eqs 6.1-6.5) to "
                    "isometric and isovelocity dynamometer data by Corana simulated annealing, "
                    "minimising a weighted RMS that penalises over-estimation less than "
                    "under-estimation (Forrester et al. 2011), within the Table 6.1 bounds. "
                    "CSV columns: angle_rad, velocity_rad_s (positive = concentric), torque_Nm "
                    "(passive and gravity removed), optional trial.")
    p.add_argument("data", metavar="DATA.csv")
    p.add_argument("--action", required=True, metavar="NAME",
                   help="joint action, e.g. knee_extension (recorded in the messages; the bowler "
                        "file's generator names come from build-bowler)")
    p.add_argument("--out", required=True, metavar="FIT.json")
    p.add_argument("--plot", action="store_true",
                   help="also draw the surface over the data (like thesis Fig 6.6) to FIT.png")
    p.add_argument("--plot-out", metavar="PNG", help="where --plot writes (default: FIT.json with .png)")
    p.add_argument("--seed", type=int, default=0, help="random seed (same seed -> same fit)")
    p.add_argument("--evaluations", type=int, default=None, metavar="N",
                   help="annealing budget (default 40000) plus up to 4000 for the local polish")
    p.add_argument("--omega-max-min", type=float, metavar="RAD_S",
                   help="lower bound of omega_max: the peak unloaded joint velocity (thesis Table "
                        "6.2, e.g. knee_extension 27.0); default: the fastest concentric velocity "
                        "in the data")
    p.add_argument("--omega-max-max", type=float, default=50.0, metavar="RAD_S")
    p.add_argument("--theta-opt-bounds", type=float, nargs=2, metavar=("LO", "HI"),
                   help="bounds of theta_opt (rad); default: the measured angle range +-0.5 rad")
    p.add_argument("--over-weight", type=float, default=None, metavar="W",
                   help="weight of squared over-estimates relative to under-estimates (default 0.25)")
    crank = p.add_mutually_exclusive_group()
    crank.add_argument("--crank", metavar="GONIOMETER.csv",
                       help="the data's angles are CRANK angles: convert with a linear fit to "
                            "goniometer pairs (CSV columns crank_angle_rad, joint_angle_rad; "
                            "thesis 6.2.1.2)")
    crank.add_argument("--crank-offset", type=float, metavar="RAD",
                       help="the data's angles are crank angles = joint angle + RAD (the thesis's ankle rule)")
    p.add_argument("--workers", type=int, default=1, help="processes for the annealing (default 1)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import json
    import math
    import os
    import sys
    from pathlib import Path

    from fastbowl.errors import InputError
    from fastbowl.io import atomic_write_text, mkstemp_beside
    from fastbowl.subject.dynamometer import check_coverage, crank_from_goniometer, crank_offset, read_dynamometer_csv
    from fastbowl.subject.fit import DEFAULT_EVALUATIONS, OVER_WEIGHT, TABLE_6_2_OMEGA_MAX_MIN, FitSettings, fit_torque_surface

    if args.evaluations is not None and args.evaluations < 100:
        raise InputError("--evaluations", None, f"must be at least 100, got {args.evaluations}")
    over = OVER_WEIGHT if args.over_weight is None else args.over_weight
    if not 0.0 < over <= 1.0:
        raise InputError("--over-weight", None, f"must be in (0, 1], got {over}")
    data = read_dynamometer_csv(args.data)
    if args.crank:
        cmap = crank_from_goniometer(args.crank)
    elif args.crank_offset is not None:
        if not math.isfinite(args.crank_offset):
            raise InputError("--crank-offset", None, "must be finite")
        cmap = crank_offset(args.crank_offset)
    else:
        cmap = None
    if cmap is not None:
        data = cmap.apply(data)
        check_coverage(data)
        print(f"crank -> joint: joint = {cmap.slope:.4f} crank + {cmap.offset:.4f} rad ({cmap.source})")
    for note in data.dropped:
        print(f"fastbowl: warning: {args.data}: dropped {note}", file=sys.stderr)
    w_lo = args.omega_max_min
    if w_lo is not None and w_lo <= float(data.velocity.max()):
        raise InputError("--omega-max-min", None,
                         f"{w_lo} rad/s is not above the fastest measured concentric velocity "
                         f"{float(data.velocity.max()):.2f} rad/s")
    if w_lo is not None and w_lo >= args.omega_max_max:
        raise InputError("--omega-max-min", None, f"must be below --omega-max-max {args.omega_max_max}")
    if w_lo is None and args.omega_max_max <= float(data.velocity.max()):
        raise InputError("--omega-max-max", None, f"{args.omega_max_max} rad/s is not above the fastest "
                         f"measured concentric velocity {float(data.velocity.max()):.2f} rad/s")
    if args.theta_opt_bounds and not args.theta_opt_bounds[0] < args.theta_opt_bounds[1]:
        raise InputError("--theta-opt-bounds", None, f"LO must be below HI, got {args.theta_opt_bounds}")
    if w_lo is None and args.action in TABLE_6_2_OMEGA_MAX_MIN:
        print(f"note: omega_max lower bound = fastest measured velocity {float(data.velocity.max()):.2f} "
              f"rad/s; the thesis used the unloaded peak (Table 6.2: {TABLE_6_2_OMEGA_MAX_MIN[args.action]} "
              "rad/s, --omega-max-min)")
    settings = FitSettings(omega_max_lower=w_lo, omega_max_upper=args.omega_max_max,
                           theta_opt_bounds=tuple(args.theta_opt_bounds) if args.theta_opt_bounds else None,
                           over_weight=over, seed=args.seed,
                           max_evaluations=args.evaluations or DEFAULT_EVALUATIONS, workers=args.workers)
    fit = fit_torque_surface(data, settings)
    png = None
    if args.plot or args.plot_out:
        from fastbowl.subject.plot_fit import render_fit_png

        png_path = Path(args.plot_out) if args.plot_out else Path(args.out).with_suffix(".png")
        png = render_fit_png(data, fit, args.action)
    text = json.dumps(fit.to_json(), indent=2) + "\n"
    if png is not None:
        png_path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = mkstemp_beside(png_path)
        with os.fdopen(fd, "wb") as fh:
            fh.write(png)
        try:
            atomic_write_text(args.out, text)
        except BaseException:
            os.unlink(tmp)
            raise
        os.replace(tmp, png_path)
    else:
        atomic_write_text(args.out, text)
    prm = fit.params
    print(f"{args.action}: T0 {prm['T0']:.1f} Nm, omega_max {prm['omega_max']:.2f} rad/s, "
          f"WRMS {fit.wrms_nm:.2f} Nm ({fit.wrms_percent_of_tmax:.1f}% of Tmax), "
          f"{100 * fit.fraction_below:.0f}% of points on or below the surface, "
          f"{fit.evaluations} evaluations -> {args.out}" + (f", {png_path}" if png is not None else ""))
    for note in fit.on_bounds():
        print(f"note: fitted parameter on its bound: {note}")
    return 0
