"""``fastbowl report``: one self-contained HTML page of one or more output folders."""

from __future__ import annotations

import argparse


def register(sub) -> None:
    p = sub.add_parser(
        "report", help="write a self-contained HTML report of output folders",
        description="Write one self-contained HTML file (figures embedded, no network access) "
                    "reporting output folders of simulate, determine, match and optimise, "
                    "recognised by summary.json / determine.json / match.json / study.json: "
                    "summary figures, score tables beside the thesis's, penalties, the stick-figure "
                    "animation and provenance. Several folders are compared side by side.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("folders", nargs="+", metavar="DIR", help="output folders, in the order shown "
                   "(the first is the baseline of comparisons)")
    p.add_argument("--out", required=True, help="the HTML file to write (replaced only when the "
                   "report is complete)")
    p.set_defaults(func=run)


def run(args) -> int:
    from fastbowl.report.html import write_report

    argv = ["fastbowl", "report", *args.folders, "--out", args.out]   # as parsed (also when called in-process)
    out = write_report(args.folders, args.out, argv=argv)
    print(f"wrote {out}")
    return 0
