"""The twin experiment of issue 13 item 3: `fastbowl match --performance` recovers a delivery the
model itself produced.

1. A twin bowler: the built-in bowler with several generators' activation levels and timings
   moved inside Table 8.1 (seeded: ``--generators`` profiles, each level moved by up to
   ``--level`` and each start time by up to ``--timing`` s, then clipped to the bounds).
2. ``fastbowl synth --bowler TWIN --mode torque`` writes its delivery as a C3D trial and
   ``fastbowl process`` turns it into a performance folder.
3. ``fastbowl match --bowler felton2014 --performance FOLDER`` matches the built-in bowler to it
   at the given budget; the tool prints Table 8.3/8.4 beside the thesis's, the evaluations and
   the wall time, and writes OUT/twin.json.

    python tools/twin_match.py --out runs/twin [--seed 1] [--evaluations N] [--workers 2]
        [--method cmaes] [--prepare-only]

The match's own outputs are in OUT/match (match.json, bowler.toml).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

THESIS_8_3 = {"S1_force_percent": 9.59, "S2_com_percent": 0.06, "S3_trunk_deg": 0.67,
              "S4_ball_percent": 0.03, "S5_time_percent": 0.19, "S6_joint_angles_deg": 1.81,
              "score_percent": 3.99}
THESIS_8_4 = {"front_mtp": 0.02, "front_ankle": 1.54, "front_knee": 2.31, "front_hip": 2.06,
              "back_hip": 1.79, "front_shoulder": 1.01, "bowling_shoulder": 1.14,
              "bowling_elbow": 2.67, "bowling_wrist": 2.20}


def fastbowl(*args):
    exe = Path(sys.executable).with_name("fastbowl")
    cmd = [str(exe), *map(str, args)]
    print("$ fastbowl " + " ".join(map(str, args)), flush=True)
    subprocess.run(cmd, check=True)


def make_twin(out: Path, seed: int, n_gen: int, level: float, timing: float) -> dict:
    """Write OUT/twin.toml; returns {parameter: (bowler value, twin value)}."""
    from fastbowl.simulate.simulator import Simulator
    from fastbowl.studies.matching import matching_table
    from fastbowl.studies.write_bowler import write_bowler

    sim = Simulator("felton2014", "torque")
    table = matching_table(sim)
    x = table.base_values(sim)
    rng = np.random.default_rng(seed)
    acts = sorted({p.name.split(".")[1] for p in table if p.argument == "activations"})
    chosen = rng.choice(acts, size=n_gen, replace=False)
    changed = {}
    b = table.bounds
    for i, p in enumerate(table):
        if p.argument != "activations" or p.name.split(".")[1] not in chosen:
            continue
        col = p.name.split(".")[2]
        if col in ("a1", "a2"):
            step = rng.uniform(-level, level)
        elif col in ("ts1", "ts2"):
            step = rng.uniform(-timing, timing)
        else:
            continue
        new = float(np.clip(x[i] + step, b[i, 0], b[i, 1]))
        changed[p.name] = (float(x[i]), new)
        x[i] = new
    write_bowler("felton2014", table, x, sim, out / "twin.toml",
                 f"twin experiment: tools/twin_match.py seed {seed}")
    return changed


def truth_score(out: Path, changed: dict) -> dict:
    """The score of the twin's own parameters against its processed folder: what processing
    alone leaves (the floor a match can reach)."""
    from fastbowl.scoring import read_recording
    from fastbowl.simulate.simulator import Simulator
    from fastbowl.studies.matching import MatchObjective, matching_table

    sim = Simulator("felton2014", "torque")
    table = matching_table(sim)
    x = table.base_values(sim)
    for k, (_, v) in changed.items():
        x[table.names.index(k)] = v
    _, s = MatchObjective(sim, table, read_recording(out / "performance")).evaluate(x)
    return {"score_percent": s["score_percent"],
            "components": {k: round(s[k], 4) for k in s["components_used"]},
            "release_time_s": s["release_time_s"],
            "com_velocity_release_mps": s["com_velocity_release_mps"]}


def identifiability_check(m: dict, changed: dict) -> dict:
    """Every parameter match.json marks identified: is the twin's true value (the built-in
    bowler's value, or the twin's where it changed) inside its interval?"""
    from fastbowl.simulate.simulator import Simulator
    from fastbowl.studies.matching import matching_table

    ident = m.get("identifiability")
    if not ident:
        return {"identified": 0, "inside": 0, "outside": []}
    sim = Simulator("felton2014", "torque")
    table = matching_table(sim)
    true = dict(zip(table.names, table.base_values(sim)))
    true.update({k: v for k, (_, v) in changed.items()})
    rows = {}
    narrow = []  # narrow at 0.1 pp (identified before the noise check)
    within = {}  # determined within the noise (the noise interval narrow)
    for name, d in ident["parameters"].items():
        lo, hi = d["interval"]
        row = {"true": float(true[name]), "found": d["value"], "interval": [lo, hi],
               "inside": bool(lo <= true[name] <= hi)}
        if "noise_interval" in d:
            nlo, nhi = d["noise_interval"]
            row.update(noise_interval=[nlo, nhi], inside_noise_interval=bool(nlo <= true[name] <= nhi))
        if d["interval_fraction_of_range"] < ident["identified_fraction"] and not d.get("inert"):
            narrow.append({"name": name, **row})
        if d["identified"]:
            rows[name] = row
        if d.get("determined_within_noise"):
            within[name] = row
    return {"identified": len(rows), "inside": sum(r["inside"] for r in rows.values()),
            "outside": [k for k, r in rows.items() if not r["inside"]], "parameters": rows,
            "narrow_at_0.1pp": narrow, "noise": ident.get("noise"), "determined_within_noise": within,
            "correlated_pairs": len(ident["correlated_pairs"])}


def table_rows(m: dict) -> str:
    lines = ["Table 8.3 layout          thesis   twin match"]
    for k, v in THESIS_8_3.items():
        got = m["score_percent"] if k == "score_percent" else m["components"][k]
        lines.append(f"  {k:24s} {v:6.2f}   {got:8.3f}")
    lines.append("Table 8.4 layout (deg)    thesis   twin match")
    for k, v in THESIS_8_4.items():
        lines.append(f"  {k:24s} {v:6.2f}   {m['joint_rms_deg'][k]:8.3f}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--seed", type=int, default=1, help="twin generator seed and match seed")
    ap.add_argument("--generators", type=int, default=4, help="profiles changed (default 4)")
    ap.add_argument("--level", type=float, default=0.1, help="max level change (default 0.1)")
    ap.add_argument("--timing", type=float, default=0.02, help="max start-time change, s (default 0.02)")
    ap.add_argument("--evaluations", type=int, default=None, help="match budget (default: the command's)")
    ap.add_argument("--method", default=None)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--prepare-only", action="store_true", help="write the twin and its performance folder only")
    args = ap.parse_args(argv)

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    changed = make_twin(out, args.seed, args.generators, args.level, args.timing)
    fastbowl("synth", "--bowler", out / "twin.toml", "--mode", "torque", "--out", out / "twin.c3d")
    fastbowl("process", out / "twin.c3d", "--bowler", "felton2014", "--out", out / "performance")
    info = {"seed": args.seed, "changed": changed, "truth": truth_score(out, changed)}
    print(f"the twin's own parameters score {info['truth']['score_percent']:.3f} % against the "
          f"processed folder: {info['truth']['components']}")
    if not args.prepare_only:
        extra = []
        if args.evaluations is not None:
            extra += ["--evaluations", args.evaluations]
        if args.method:
            extra += ["--method", args.method]
        if args.workers:
            extra += ["--workers", args.workers]
        t0 = time.perf_counter()
        fastbowl("match", "--bowler", "felton2014", "--performance", out / "performance",
                 "--out", out / "match", "--seed", args.seed, *extra)
        wall = time.perf_counter() - t0
        m = json.loads((out / "match" / "match.json").read_text())
        info.update(wall_s=wall, evaluations=m["evaluations"], method=m["method"],
                    score_percent=m["score_percent"], start_score_percent=m["start_score_percent"],
                    components=m["components"], joint_rms_deg=m["joint_rms_deg"],
                    penalties_incurred=m["penalties_incurred"])
        info["identifiability_check"] = identifiability_check(m, changed)
        print(table_rows(m))
        print("identified parameters with the true value inside their interval: "
              f"{info['identifiability_check']['inside']} of {info['identifiability_check']['identified']}")
        print(f"start {m['start_score_percent']:.3f} % -> {m['score_percent']:.3f} %, "
              f"{m['evaluations']} evaluations ({m['method']}), {wall:.0f} s wall, penalties "
              f"{'incurred' if m['penalties_incurred'] else 'none'}")
    (out / "twin.json").write_text(json.dumps(info, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
