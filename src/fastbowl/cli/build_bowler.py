"""``fastbowl build-bowler``: a complete bowler file from measurements, fits and thesis values."""

from __future__ import annotations

import argparse


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "build-bowler",
        help="assemble a complete bowler file from inertia, strength fits and SEC stiffness",
        description="Combine the outputs of `fastbowl inertia`, `fastbowl fit-strength` (one per "
                    "joint action) and `fastbowl sec-stiffness` with a base bowler (default the "
                    "built-in thesis bowler felton2014) for everything not measured; every copied "
                    "table's source says so. Action names: dorsiflexion, plantarflexion, "
                    "knee_flexion, knee_extension, hip_flexion and hip_extension (set both hips), "
                    "shoulder_flexion, shoulder_extension (front shoulder), wrist_flexion, "
                    "wrist_extension, or a generator name such as back_hip_extension.")
    p.add_argument("--inertia", metavar="INERTIA.toml", help="fragment written by `fastbowl inertia`")
    p.add_argument("--fit", action="append", default=[], metavar="ACTION=FIT.json",
                   help="a fit-strength result for an action (repeatable)")
    p.add_argument("--sec", metavar="SEC.json", help="result of `fastbowl sec-stiffness`")
    p.add_argument("--base", default="felton2014", metavar="NAME|FILE",
                   help="bowler supplying what was not measured (default: felton2014)")
    p.add_argument("--name", default="bowler", help="meta.name of the new bowler")
    p.add_argument("--out", required=True, metavar="BOWLER.toml")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    import tomli_w

    from fastbowl.errors import InputError
    from fastbowl.io import atomic_write_text
    from fastbowl.schema import load_toml
    from fastbowl.subject.assemble import assemble_bowler, check_bowler, load_base, read_fit

    base, base_label = load_base(args.base)
    inertia = None
    if args.inertia:
        inertia = load_toml(args.inertia)
        for key in ("segments", "wobbling"):
            if key not in inertia:
                raise InputError(args.inertia, key, "missing: is this a `fastbowl inertia` fragment?")
    fits = {}
    for item in args.fit:
        if "=" not in item:
            raise InputError("--fit", None, f"expected ACTION=FIT.json, got {item!r}")
        action, path = (s.strip() for s in item.split("=", 1))
        if action in fits:
            raise InputError("--fit", action, "given more than once")
        fits[action] = (read_fit(path), Path(path).name)
    sec = None
    if args.sec:
        from fastbowl.schema import load_json

        sec = load_json(args.sec, kind="sec-stiffness JSON")
        if not isinstance(sec, dict) or not isinstance(sec.get("actions"), dict):
            raise InputError(args.sec, "actions", "missing: is this a `fastbowl sec-stiffness` result?")
    data = assemble_bowler(base, base_label, args.name, inertia, Path(args.inertia).name if args.inertia else "",
                           fits, sec, Path(args.sec).name if args.sec else "")
    check_bowler(data, args.out)
    header = ("# Bowler file assembled by `fastbowl build-bowler` (docs/bowler-format.md). Every table's\n"
              "# source says whether it was measured for this bowler or copied from the base bowler.\n")
    atomic_write_text(args.out, header + tomli_w.dumps(data))
    print(f"wrote {args.out}: {data['meta']['source']}")
    return 0
