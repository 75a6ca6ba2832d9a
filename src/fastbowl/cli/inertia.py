"""``fastbowl inertia``: segment inertia from Yeadon measurements -> bowler-file fragment (TOML)."""

from __future__ import annotations

import argparse


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "inertia",
        help="segment inertia (Yeadon 1990) + rigid/wobbling split -> bowler-file [segments]/[wobbling]",
        description="Compute the 14 planar segments and 5 wobbling masses of the bowler model from a "
                    "Yeadon (1990) measurement file (the yeadon package's format), scaled to the "
                    "measured mass, split into rigid and wobbling elements from the body fat "
                    "percentage (thesis section 6.1, Appendices 3-5). Writes a TOML fragment in "
                    "the layout of docs/bowler-format.md.")
    p.add_argument("measurements", metavar="MEASUREMENTS", help="yeadon measurement file (.txt)")
    p.add_argument("--mass", type=float, metavar="KG",
                   help="measured body mass (kg); overrides the file's totalmass; "
                        "default: the file's totalmass, else the Yeadon model's own mass")
    fat = p.add_mutually_exclusive_group(required=True)
    fat.add_argument("--body-fat", type=float, metavar="PCT", help="body fat percentage")
    fat.add_argument("--skinfolds", metavar="FILE",
                     help="TOML with the six Yuhasz skinfolds in mm (triceps, subscapular, "
                          "supraspinale, abdominal, thigh, calf) and optional sex = 'male'|'female'")
    p.add_argument("--height", type=float, metavar="M",
                   help="standing height (m), used to reject lengths longer than it")
    p.add_argument("--bowling-arm", choices=("right", "left"), default="right")
    p.add_argument("--front-leg", choices=("left", "right"), default="left")
    p.add_argument("--out", required=True, metavar="FILE", help="output TOML fragment")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import math
    import sys
    import warnings
    from pathlib import Path

    import tomli_w

    from fastbowl.errors import InputError
    from fastbowl.io import atomic_write_text
    from fastbowl.subject.body_fat import read_skinfolds, yuhasz_body_fat
    from fastbowl.subject.measurements import MeasurementWarning, read_measurements
    from fastbowl.subject.segments import InertiaOptions, inertia_fragment

    if args.mass is not None and not (math.isfinite(args.mass) and 20.0 <= args.mass <= 250.0):
        raise InputError("--mass", None, f"{args.mass} kg is implausible (expected 20-250 kg)")
    if args.height is not None and not (math.isfinite(args.height) and 0.5 <= args.height <= 2.6):
        raise InputError("--height", None, f"{args.height} m is implausible (expected 0.5-2.6 m)")
    if args.skinfolds:
        folds, sex = read_skinfolds(args.skinfolds)
        fat = yuhasz_body_fat(folds, sex)
        fat_source = (f"Yuhasz (1967) {sex} equation, skinfolds sum {sum(folds.values()):.1f} mm "
                      f"from {Path(args.skinfolds).name}")
    else:
        fat = args.body_fat
        fat_source = "given"
    if not (math.isfinite(fat) and 2.0 <= fat < 34.6):
        raise InputError(args.skinfolds or "--body-fat", None,
                         f"body fat {fat:.2f}% is outside the method's range 2-34.6% "
                         "(the split redistributes fat relative to 34.6% cadavers)")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", MeasurementWarning)
        meas = read_measurements(args.measurements, height_m=args.height)
    for w in caught:
        if issubclass(w.category, MeasurementWarning):
            print(f"fastbowl: warning: {w.message}", file=sys.stderr)
    mass = args.mass if args.mass is not None else meas.total_mass_kg
    options = InertiaOptions(fat, fat_source, mass, args.bowling_arm, args.front_leg)
    fragment = inertia_fragment(meas.values, options, Path(args.measurements).name)
    header = ("# fastbowl inertia: bowler-file fragment ([meta], [segments], [wobbling]); "
              "see docs/bowler-format.md\n")
    atomic_write_text(args.out, header + tomli_w.dumps(fragment))
    total = sum(s["mass"] for s in fragment["segments"].values()) + \
        sum(w["mass"] for w in fragment["wobbling"].values())
    print(f"wrote {args.out}: 14 segments + 5 wobbling masses, {total:.2f} kg, body fat {fat:.2f}%")
    return 0
