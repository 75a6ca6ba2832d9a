"""``fastbowl process TRIAL.c3d --bowler B --out DIR``: a C3D trial → a performance folder."""

from __future__ import annotations

import argparse


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "process", help="C3D trial → performance folder (angles, splines, filtered forces, COM)",
        description=__doc__ + " The folder format is docs/performance-format.md; usage docs/performance.md.")
    p.add_argument("trial", help="C3D file of one delivery (front foot on a force plate)")
    p.add_argument("--bowler", required=True, help="built-in bowler name or bowler TOML file")
    p.add_argument("--out", required=True, help="output folder (replaced only if processing succeeds)")
    p.add_argument("--markers", help="label map TOML ([points] name = [labels...]); see docs/performance.md")
    p.add_argument("--up", help="lab axis pointing up, e.g. +z (default: the force plate's normal)")
    p.add_argument("--direction", help="lab axis of the run-up, e.g. +y (default: the hip centre's displacement)")
    p.add_argument("--plate", type=int, help="1-based force plate struck by the front foot "
                   "(default: the only loaded plate)")
    p.add_argument("--max-gap", type=int, default=5,
                   help="fill marker gaps up to this many frames by cubic interpolation (default 5; 0 = refuse gaps)")
    p.add_argument("--frames", help="analyse only marker frames FIRST:LAST (0-based, LAST excluded), "
                   "e.g. to drop frames after the ball has left the capture volume")
    p.add_argument("--pseudo", choices=("cubic4", "mean2"), default="cubic4",
                   help="spline error estimate: cubic4 (default, four adjacent frames) or mean2 (the "
                   "thesis's literal two-frame mean; over-smooths fast joints); docs/performance.md")
    p.add_argument("--force-sign", choices=("auto", "as-is", "flip"), default="auto",
                   help="force channel sign: auto makes the loaded vertical force positive (default)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import sys

    from fastbowl.bowler import load_bowler
    from fastbowl.performance.folder import write_folder
    from fastbowl.performance.pipeline import Options, process_trial

    from fastbowl.errors import InputError

    frames = None
    if args.frames:
        try:
            a, b = (int(v) for v in args.frames.split(":"))
        except ValueError:
            raise InputError(args.trial, "--frames", f"{args.frames!r} is not FIRST:LAST") from None
        frames = (a, b)
    bowler = load_bowler(args.bowler)
    opts = Options(markers=args.markers, up=args.up, direction=args.direction, plate=args.plate,
                   max_gap=args.max_gap, force_sign=args.force_sign, frames=frames,
                   pseudo=args.pseudo)
    r = process_trial(args.trial, bowler.data, opts)
    for w in r["trial"].warnings:
        print(f"fastbowl: warning: {args.trial}: {w}", file=sys.stderr)
    for f in r["fills"]:
        off = r["frame_offset"]
        print(f"fastbowl: note: {args.trial}: filled marker {f['label']} ({f['point']}) in frames "
              f"{f['first_frame'] + off}-{f['last_frame'] + off} by cubic interpolation", file=sys.stderr)
    if r["plate"].flipped:
        print(f"fastbowl: note: {args.trial}: force plate {r['plate'].index + 1} channel signs flipped "
              "so that the vertical ground reaction is positive", file=sys.stderr)
    from fastbowl.provenance import provenance

    prov = provenance({"c3d": args.trial, "bowler": args.bowler, "markers": args.markers})
    out = write_folder(args.out, r, bowler.name, provenance=prov)
    print(f"wrote {out}")
    return 0
