"""``fastbowl c3d-info FILE``: print a JSON summary of a C3D file (rates, labels, force plates)."""

from __future__ import annotations

import argparse


def register(subparsers) -> None:
    p = subparsers.add_parser("c3d-info", help="print a JSON summary of a C3D file",
                              description=__doc__)
    p.add_argument("file", help="C3D file")
    p.add_argument("--threshold", type=float, default=25.0,
                   help="vertical force (N) that marks contact (default 25, thesis 5.5.1)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import json

    from fastbowl.io import _finite
    from fastbowl.performance.info import c3d_info

    import sys

    info = c3d_info(args.file, threshold=args.threshold)
    for w in info["warnings"]:
        print(f"fastbowl: warning: {args.file}: {w}", file=sys.stderr)
    print(json.dumps(_finite(info), indent=2, allow_nan=False))
    return 0
