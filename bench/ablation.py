"""What separates fastbowl's chapter-9 answer from the thesis's: the technique and configuration
studies with one assumption changed at a time (issue 19 item 4).

    .venv/bin/python bench/ablation.py [--studies technique,configuration] [--rows a,b,c,d,e]
        [--evaluations auto|N] [--seed 1] [--workers 2] [--work DIR] [--rematched BOWLER]
        [--out F.json] [--markdown F.md]

Rows (each a `fastbowl optimise` study, fastbowl.studies.optimisation.run_study):

a   the thesis's constraints (9.2.1 caps, Table 8.2 ranges, 6.2.2 wrist activation caps)
b   the 9.2.1 angular-velocity caps removed (bowling shoulder and wrist; infinite bounds)
c   the 6.2.2 wrist activation caps removed (Table 8.1's upper bounds instead)
d   the stand-ins varied within their documented uncertainty, one bowler each: the six trunk
    functions' vertical translations at +- half the ranges the matching allowed (8.2.5:
    +-7.5 deg pelvis, +-5 deg shoulder orientation, +-2 cm lengths; `d:trunk+`, `d:trunk-`);
    the back-knee angle history +-5 deg (`d:knee+`, `d:knee-`; the stand-in has no printed
    values -- its reasoning only keeps the trailing foot off the ground, 3.7 cm at FFC -- so
    +-5 deg is fastbowl's choice). A varied bowler is a different matched bowler: its own run
    sets its baseline, landing distance and caps.
e   the built-in bowler re-matched with another seed (`--rematched BOWLER`: the bowler.toml of
    `fastbowl match --seed S`; default bench/data/felton2014-rematched-seed2.toml, whose header
    gives the command that made it).

Each row records the baseline and optimum ball speed, the gain, penalties, whether the search
converged and the `technique.thesis_claims` (feature, change, agrees). Results are kept per row
in ``--work`` (``ROW-STUDY.json`` and the study's checkpoint), so an interrupted table resumes
where it stopped. The table in docs/optimise-studies.md is this command's ``--markdown``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import tempfile
import time
from pathlib import Path

import numpy as np

#: row e's bowler: the built-in bowler re-matched with seed 2 (its header gives the command)
REMATCHED = Path(__file__).resolve().parent / "data" / "felton2014-rematched-seed2.toml"
ROWS = ("a", "b", "c", "d:trunk+", "d:trunk-", "d:knee+", "d:knee-", "e")
LABELS = {
    "a": "(a) the thesis's constraints",
    "b": "(b) angular-velocity caps removed",
    "c": "(c) wrist activation caps removed",
    "d:trunk+": "(d) trunk functions, vertical translations + half the 8.2.5 ranges",
    "d:trunk-": "(d) trunk functions, vertical translations − half the 8.2.5 ranges",
    "d:knee+": "(d) back-knee history +5 deg",
    "d:knee-": "(d) back-knee history -5 deg",
    "e": "(e) re-matched with another seed",
}
KNEE_OFFSET_DEG = 5.0
#: the fraction of the 8.2.5 ranges the trunk variants use
TRUNK_FRACTION = 0.5


def _no_caps(cons):
    from dataclasses import replace

    return replace(cons, shoulder_peak_deg_s=math.inf, wrist_peak_deg_s=math.inf)


def _no_wrist_caps(cons):
    from dataclasses import replace

    return replace(cons, wrist_activation_caps={})


def trunk_variant(src: Path, dest: Path, sign: float) -> Path:
    """The bowler with each trunk function's vertical translation at ``sign`` x TRUNK_FRACTION x
    its 8.2.5 range."""
    from fastbowl.simulate.simulator import Simulator
    from fastbowl.studies import optimisation as O
    from fastbowl.studies.parameters import ParameterTable
    from fastbowl.studies.write_bowler import write_bowler

    params = [p for p in O.configuration_parameters()
              if p.name.startswith("trunk_shift.") and p.name.endswith(".vertical")]
    table = ParameterTable(params)
    x = np.array([sign * TRUNK_FRACTION * p.high for p in params])
    sim = Simulator(str(src), "torque")
    write_bowler(sim.bowler, table, x, sim, dest,
                 f"bench/ablation.py: trunk functions' vertical translations "
                 f"{sign * TRUNK_FRACTION:+g} x the 8.2.5 ranges")
    return dest


def knee_variant(src: Path, dest: Path, sign: float) -> Path:
    """The bowler with its back-knee angle history offset by ``sign`` x KNEE_OFFSET_DEG."""
    import tomlkit

    doc = tomlkit.parse(Path(src).read_text())
    t = doc["drivers"]["back_knee"]
    t["angle"] = [float(a) + sign * math.radians(KNEE_OFFSET_DEG) for a in t["angle"]]
    t["source"] = (f"bench/ablation.py: {sign * KNEE_OFFSET_DEG:+g} deg; before: "
                   f"{t.get('source', '')}")
    dest.write_text(tomlkit.dumps(doc))
    return dest


def row_setup(row: str, work: Path, rematched: str | None):
    """(bowler file, edit_constraints) of a row, or None when the row cannot run."""
    from fastbowl.studies import optimisation as O

    src = O.bowler_file_of("felton2014")
    if row == "a":
        return src, None
    if row == "b":
        return src, _no_caps
    if row == "c":
        return src, _no_wrist_caps
    if row.startswith("d:trunk"):
        return trunk_variant(src, work / f"bowler-{row[2:]}.toml", 1.0 if row.endswith("+") else -1.0), None
    if row.startswith("d:knee"):
        return knee_variant(src, work / f"bowler-{row[2:]}.toml", 1.0 if row.endswith("+") else -1.0), None
    if row == "e":
        return (O.bowler_file_of(rematched), None) if rematched else None
    raise SystemExit(f"unknown row {row!r} (choose from {', '.join(ROWS)})")


def run_row(row, study, work: Path, search: dict, rematched) -> dict:
    from fastbowl.studies import optimisation as O

    tag = row.replace(":", "-").replace("+", "plus").replace("-", "_") + f"-{study}"
    cache = work / f"{tag}.json"
    if cache.exists():
        return json.loads(cache.read_text())
    setup = row_setup(row, work, rematched)
    if setup is None:
        return {"row": row, "study": study, "run": False,
                "why": "not run: give --rematched BOWLER (the bowler.toml of `fastbowl match --seed S`)"}
    bowler, edit = setup
    from fastbowl.optimise.restarts import checkpoint_for

    ck = work / f"{tag}.sqlite"
    first = ck if search["max_evaluations"] != "auto" else Path(checkpoint_for(ck, "r1"))
    # an interrupted row continues (finished restarts are read back)
    s = dict(search, checkpoint=str(ck), resume=first.exists())
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        d = O.run_study(study, Path(tmp) / "out", bowler=str(bowler), search=s, progress=False,
                        edit_constraints=edit)
    out = {"row": row, "study": study, "run": True, "bowler": str(bowler),
           "baseline_ball_speed_mps": d["baseline_ball_speed_mps"],
           "optimised_ball_speed_mps": d["optimised_ball_speed_mps"],
           "improvement_percent": d["improvement_percent"],
           "penalties_incurred": d["penalties_incurred"],
           "evaluations": d["evaluations"], "converged": d["convergence"]["converged"],
           "spread_mps": d["convergence"]["spread_mps"],
           "thesis_claims": d["technique"]["thesis_claims"],
           "wall_s": time.perf_counter() - t0, "load_average": os.getloadavg()}
    cache.write_text(json.dumps(out, indent=1))
    return out


def markdown(rows, budget) -> str:
    head = ("| row | study | baseline → optimum (m/s) | gain | penalties | evaluations | converged | "
            "the thesis's technique claims (`thesis_claims`) |")
    lines = [head, "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if not r.get("run"):
            lines.append(f"| {LABELS[r['row']]} | {r['study']} | – | – | – | – | – | {r['why']} |")
            continue
        claims = r["thesis_claims"]
        agree = sum(c["agrees"] for c in claims)
        against = "; ".join(f"{c['feature']} {c['change']:+.1f}" for c in claims if not c["agrees"])
        lines.append(
            f"| {LABELS[r['row']]} | {r['study']} | {r['baseline_ball_speed_mps']:.2f} → "
            f"{r['optimised_ball_speed_mps']:.2f} | {r['improvement_percent']:+.2f} % | "
            f"{'yes' if r['penalties_incurred'] else 'none'} | {r['evaluations']} | "
            f"{'yes' if r['converged'] else 'no'} | {agree}/{len(claims)} agree"
            + (f"; not: {against}" if against else "") + " |")
    note = ("" if budget == "auto" else
            f"\n\nReduced budget: every row is one search of {budget} evaluations (not converged; "
            f"`--evaluations auto` runs each to convergence).")
    return "\n".join(lines) + note + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--studies", default="technique,configuration")
    ap.add_argument("--rows", default=",".join(ROWS))
    ap.add_argument("--evaluations", default="auto", help="auto or a fixed budget per row")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--work", default=None, help="folder keeping each row's result (resume)")
    ap.add_argument("--rematched", default=str(REMATCHED),
                    help="row e: a bowler re-matched with another seed")
    ap.add_argument("--out", default=None)
    ap.add_argument("--markdown", default=None)
    a = ap.parse_args(argv)
    budget = a.evaluations if a.evaluations == "auto" else int(a.evaluations)
    search = dict(method="cmaes", seed=a.seed, max_evaluations=budget, workers=a.workers,
                  scheduler=None)
    work = Path(a.work or tempfile.mkdtemp(prefix="fastbowl-ablation-"))
    work.mkdir(parents=True, exist_ok=True)
    rows = []
    for row in a.rows.split(","):
        for study in a.studies.split(","):
            r = run_row(row, study, work, search, a.rematched)
            rows.append(r)
            print(json.dumps({k: v for k, v in r.items() if k != "thesis_claims"}), flush=True)
    md = markdown(rows, budget)
    print(md)
    if a.markdown:
        Path(a.markdown).write_text(md)
    if a.out:
        Path(a.out).write_text(json.dumps({"evaluations": budget, "seed": a.seed, "rows": rows},
                                          indent=1))
    return rows


if __name__ == "__main__":
    main()
