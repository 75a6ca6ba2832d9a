"""``fastbowl synth --bowler B --out TRIAL.c3d``: simulate a delivery and write it as a C3D trial
(joint-centre and ball markers at 300 Hz, one type-2 force plate at 1500 Hz, seeded noise)."""

from __future__ import annotations

import argparse


def register(subparsers) -> None:
    p = subparsers.add_parser("synth", help="write a synthetic C3D trial from a fastbowl simulation",
                              description=__doc__ + " Lab axes and labels: docs/performance.md.")
    p.add_argument("--bowler", required=True, help="built-in bowler name or bowler TOML file")
    p.add_argument("--out", required=True, help="C3D file to write")
    p.add_argument("--mode", choices=("torque", "angle"), default="angle",
                   help="simulation mode (default angle: the built-in bowler's torque mode without a torque "
                   "history does not release the ball)")
    p.add_argument("--noise-mm", type=float, default=0.0, help="marker noise SD per coordinate (mm)")
    p.add_argument("--force-noise-N", dest="force_noise_n", type=float, default=0.0,
                   help="force noise SD per force channel (N)")
    p.add_argument("--seed", type=int, default=0, help="noise seed (default 0)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import os
    from pathlib import Path

    from fastbowl.bowler import load_bowler
    from fastbowl.errors import InputError
    from fastbowl.io import mkstemp_beside
    from fastbowl.performance.synth import write_synthetic_c3d
    from fastbowl.simulate import simulate

    if args.noise_mm < 0 or args.force_noise_n < 0:
        raise InputError(None, "--noise-mm/--force-noise-N", "noise must be >= 0")
    bowler = load_bowler(args.bowler)
    res = simulate(bowler, mode=args.mode, output_dt=1 / 1500, after_release_s=0.05)
    if res.release_time is None:
        raise InputError(bowler.path, "release", "the simulation did not release the ball; no trial written")
    meta = bowler.get("meta", {})
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = mkstemp_beside(out, suffix=".c3d")
    os.close(fd)
    try:
        info = write_synthetic_c3d(tmp, res, front_leg=meta.get("front_leg", "left"),
                                   bowling_arm=meta.get("bowling_arm", "right"), noise_mm=args.noise_mm,
                                   force_noise_n=args.force_noise_n, seed=args.seed,
                                   g=float(bowler.get("gravity", {}).get("g", -9.81)))
        os.replace(tmp, out)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    print(f"wrote {out}: {info['n_frames']} frames, ball release at {info['release_time_s']:.4f} s "
          "after front foot contact (+0.05 s of flight before contact)")
    return 0
