"""``fastbowl export opensim``: a bowler and its delivery as OpenSim files (docs/opensim.md)."""

from __future__ import annotations

import argparse


def register(sub) -> None:
    p = sub.add_parser("export", help="export a bowler and its delivery to another tool (OpenSim)",
                       description="Export a delivery to another tool.")
    tools = p.add_subparsers(dest="tool", metavar="TOOL", required=True)
    o = tools.add_parser(
        "opensim", help="the bowler as an OpenSim model and its delivery as OpenSim files",
        description="Write DIR/model.osim, motion.mot, external_loads.xml, grf.mot, setup_id.xml, "
                    "markers.trc, setup_ik.xml and README.md for a run folder (RUN: fastbowl simulate; or a "
                    "match, optimise or determine folder, whose bowler.toml is simulated in "
                    "torque mode) or for --bowler B --mode M (simulated first). --check runs "
                    "OpenSim's inverse dynamics on the files against fastbowl's torques "
                    "(docs/opensim.md). Needs the opensim package: pip install 'fastbowl[opensim]'.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    o.add_argument("run", nargs="?", metavar="RUN", help="a run folder (or give --bowler and --mode)")
    o.add_argument("--bowler", help="with RUN: the bowler the run was made with (default: "
                   "RUN/bowler.toml, else the bowler its summary.json names); without RUN: the "
                   "bowler to simulate (built-in name or TOML file)")
    o.add_argument("--mode", choices=("angle", "torque"),
                   help="without RUN: the mode to simulate (default torque)")
    o.add_argument("--out", required=True, help="output folder (replaced only when the export succeeds)")
    o.add_argument("--check", action="store_true",
                   help="also run OpenSim's inverse dynamics on the files, print the table and "
                   "exit 1 when a row is past its tolerance (RMS difference > 0.5 %% of the peak)")
    o.set_defaults(func=run)


def run(args) -> int:
    import json

    from fastbowl.errors import InputError
    from fastbowl.export import opensim as X
    from fastbowl.export.delivery import delivery, delivery_from_run
    from fastbowl.io import atomic_output_dir

    X.require_opensim()
    if args.run is None:
        if args.bowler is None:
            raise InputError(None, "RUN", "give a run folder, or --bowler B --mode M")
        d = delivery(args.bowler, args.mode or "torque")
    else:
        if args.mode is not None:
            raise InputError(args.run, "--mode", "a run folder has its own mode; --mode goes with "
                             "--bowler and no RUN")
        d = delivery_from_run(args.run, args.bowler)
    result = None
    with atomic_output_dir(args.out) as tmp:
        X.write_files(d, tmp)
        if args.check:
            from fastbowl.export.check import compare, format_table

            result = compare(d, tmp)
    print(f"wrote {args.out}/model.osim, motion.mot, external_loads.xml, grf.mot, setup_id.xml, "
          "markers.trc, setup_ik.xml, README.md")
    if result is None:
        return 0
    from fastbowl.export.check import format_table

    print(format_table(result))
    keys = ("marker_max_diff_m", "com_max_diff_m", "root_force_max_N",
            "grip_on_joints_opensim_max_Nm", "samples", "passed")
    print(json.dumps({k: result[k] for k in keys}))
    return 0 if result["passed"] else 1
