"""The twin experiment of issue 12 (item 4): `fastbowl determine` on synthetic deliveries whose
true parameters are known.

1. A "true" bowler: the built-in bowler with each of the 18 viscoelastic parameters of section
   7.2 moved by 10-30 % (sign and size drawn with --seed) and kept inside its printed bounds.
2. Four deliveries from it (`fastbowl synth`, angle mode) with the initial conditions of Tables
   7.1 (trials 1-3) and 7.3 (trial 4): front toe position, trunk angle and angular velocity, COM
   velocity (read from the thesis data file, --thesis-data); marker and force noise.
   Signs: the tables print the vertical COM velocity positive and the trunk angular velocity as
   a magnitude; the bowler file's convention is downward (negative) COM velocity at FFC and
   forward flexion (negative q3'), as Table 5.4 and Appendix 11 (felton2014.toml notes).
3. `fastbowl process` each with the built-in bowler.
4. `fastbowl determine --bowler felton2014 --trials 1 2 3 --evaluate 4` (--method,
   --evaluations, --workers passed on).
5. Prints JSON: the scores in the Table 7.2 / 7.4 layout beside the thesis's, the score of the
   true parameters on the same trials (what noise, processing and the recording's definitions
   leave), the parameters found against the true ones, evaluations and wall time.

    python tools/twin_determine.py --out /tmp/twin [--evaluations N] [--method M] [--seed S]

Figures of a run: docs/determine.md.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import tomlkit

THESIS_DATA = "/work/shared/data/felton2014.toml"
#: draws of the true parameters tried before giving up
MAX_DRAWS = 20
#: Table 7.2 / 7.4 (thesis): S1 force %, S2 COM %, S3 trunk deg, S4 ball %, overall %
THESIS_KEYS = ("S1_force_percent", "S2_com_percent", "S3_trunk_deg", "S4_ball_percent", "score_percent")


def fastbowl(*args) -> None:
    exe = Path(sys.executable).with_name("fastbowl")
    cmd = [str(exe) if exe.exists() else "fastbowl", *map(str, args)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{r.stderr}")


def initial_conditions(data: dict) -> list[dict]:
    t1, t3 = data["table_7_1"], data["table_7_3"]
    rows = [{k: t1[k][i] for k in ("front_toe_x_m", "front_toe_y_m", "trunk_orientation_deg",
                                   "trunk_angular_velocity_deg_s", "com_vx_m_s", "com_vy_m_s")}
            for i in range(3)]
    rows.append({k: t3[k] for k in rows[0]})
    return [{"front_toe": [r["front_toe_x_m"], r["front_toe_y_m"]],
             "com_velocity": [r["com_vx_m_s"], -abs(r["com_vy_m_s"])],
             "trunk_angle": math.radians(r["trunk_orientation_deg"]),
             "trunk_angular_velocity": -math.radians(abs(r["trunk_angular_velocity_deg_s"]))} for r in rows]


def true_values(study, rng) -> np.ndarray:
    """The built-in values of the 18 viscoelastic parameters moved by 10-30 % inside their bounds."""
    x = study.table.base_values(study.sims[0])
    b = study.table.bounds
    out = x.copy()
    for i in range(18):
        f = rng.uniform(0.10, 0.30)
        up = x[i] * (1 + f)
        down = x[i] * (1 - f)
        out[i] = up if (rng.random() < 0.5 and up < b[i, 1]) or down <= b[i, 0] else down
    return out


def true_penalty(path: Path) -> float:
    """The 7.3.2 penalty (%) of the true bowler's own delivery (what synth writes)."""
    from fastbowl.scoring import apply_penalties, determination_table, penalty_quantities
    from fastbowl.simulate import simulate

    res = simulate(str(path), mode="angle", output_dt=1 / 1500, after_release_s=0.05)
    if res.release_time is None:
        return math.inf
    return apply_penalties(penalty_quantities(res), determination_table())[0]


def write_true_bowler(study, x_true, ic: dict, path: Path) -> None:
    from fastbowl.studies.determination import ParameterTable
    from fastbowl.studies.write_bowler import write_bowler

    visco = ParameterTable(study.table.parameters[:18])
    write_bowler("felton2014", visco, x_true[:18], study.sims[0], path, "twin experiment: true value")
    doc = tomlkit.parse(path.read_text())
    ini = doc["initial"]
    for k, v in ic.items():
        ini[k] = v
    ini["source"] = "twin experiment: Table 7.1 / 7.3 initial conditions"
    path.write_text(tomlkit.dumps(doc))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True, help="working folder (trials, folders, determine output)")
    ap.add_argument("--thesis-data", default=THESIS_DATA, help="felton2014.toml (Tables 7.1-7.4)")
    ap.add_argument("--seed", type=int, default=1, help="true parameters, noise and search seed")
    ap.add_argument("--method", default=None)
    ap.add_argument("--evaluations", type=int, default=None)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--noise-mm", type=float, default=1.0)
    ap.add_argument("--force-noise-N", dest="force_noise", type=float, default=5.0)
    a = ap.parse_args(argv)

    from fastbowl.studies.determination import Determination

    data = tomllib.loads(Path(a.thesis_data).read_text())
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    ics = initial_conditions(data)
    t_start = time.perf_counter()
    # the true parameters: base values of the built-in bowler's table (any folder gives them)
    # the true parameters: the built-in bowler's values (read through a determination table of
    # a first synthetic trial of it) moved 10-30 %; a draw whose true deliveries break the 7.3.2
    # limits (foot movement, bouncing, wobbling) is drawn again: a recorded bowler keeps them
    boot = out / "boot"
    if not (boot / "performance.json").exists():
        fastbowl("synth", "--bowler", "felton2014", "--out", out / "boot.c3d")
        fastbowl("process", out / "boot.c3d", "--bowler", "felton2014", "--out", boot)
    base_study = Determination("felton2014", [boot])
    rng = np.random.default_rng(a.seed)
    draws = []
    for _ in range(MAX_DRAWS):
        x_true = true_values(base_study, rng)
        pens = []
        for k, ic in enumerate(ics, 1):
            write_true_bowler(base_study, x_true, ic, out / f"true_bowler_{k}.toml")
            pens.append(true_penalty(out / f"true_bowler_{k}.toml"))
            if pens[-1] > 0:
                break
        draws.append(pens)
        if all(p == 0 for p in pens) and len(pens) == len(ics):
            break
    else:
        raise SystemExit(f"no draw of {MAX_DRAWS} kept the 7.3.2 limits: {draws}")
    folders = []
    for k in range(1, len(ics) + 1):
        c3d = out / f"trial{k}.c3d"
        fastbowl("synth", "--bowler", out / f"true_bowler_{k}.toml", "--out", c3d, "--noise-mm", a.noise_mm,
                 "--force-noise-N", a.force_noise, "--seed", a.seed * 100 + k)
        folder = out / f"trial{k}"
        fastbowl("process", c3d, "--bowler", "felton2014", "--out", folder)
        folders.append(folder)
    t_data = time.perf_counter() - t_start

    # the score of the true parameters on trials 1-3 (initial offsets 0; release at the true
    # bowler's release angle, inside each window)
    truth = Determination(out / "true_bowler_1.toml", folders[:3])
    x_t = truth.start()
    rel = float(truth.bowler["release"]["shoulder_angle"])
    b = truth.table.bounds
    for i, p in enumerate(truth.table):
        if p.argument == "release":
            x_t[i] = min(max(rel, b[i, 0]), b[i, 1])
    truth_score, truth_parts = truth(x_t)
    truth_trials = truth.report(x_t)

    cmd = ["determine", "--bowler", "felton2014", "--trials", *folders[:3], "--evaluate", folders[3],
           "--out", out / "determine", "--seed", a.seed]
    for opt, v in (("--method", a.method), ("--evaluations", a.evaluations), ("--workers", a.workers)):
        if v is not None:
            cmd += [opt, v]
    t0 = time.perf_counter()
    fastbowl(*cmd)
    wall = time.perf_counter() - t0
    doc = json.loads((out / "determine" / "determine.json").read_text())

    t72, t74 = data["table_7_2"], data["table_7_4"]
    comb = {k: float(np.mean([t[k] for t in doc["trials"]])) for k in THESIS_KEYS}
    found = doc["parameters"]
    true = {p.name: float(v) for p, v in zip(base_study.table.parameters[:18], x_true[:18])}
    for p in base_study.table.parameters[18:22]:
        true[p.name] = float(base_study.table.base_values(base_study.sims[0])[base_study.table.names.index(p.name)])
    ident = doc.get("identifiability") or {"parameters": {}, "correlated_pairs": []}
    checked, every = {}, {}
    for name, q in ident["parameters"].items():
        if name not in true:
            continue
        lo, hi = q["interval"]
        nlo, nhi = q.get("noise_interval", q["interval"])
        every[name] = {"true": true[name], "found": q["value"], "interval": [lo, hi],
                       "inside": bool(lo <= true[name] <= hi), "noise_interval": [nlo, nhi],
                       "inside_noise_interval": bool(nlo <= true[name] <= nhi),
                       "identified": q["identified"],
                       "determined_within_noise": bool(q.get("determined_within_noise", False))}
        if q["identified"]:
            checked[name] = every[name]
    report = {
        "identifiability_check": {
            "identified": [n for n, q in ident["parameters"].items() if q["identified"]],
            "checked": checked, "inside": sum(c["inside"] for c in checked.values()),
            "outside": [n for n, c in checked.items() if not c["inside"]],
            "common": every, "noise": ident.get("noise"),
            "within_noise": {n: c["inside_noise_interval"] for n, c in every.items()
                             if c["determined_within_noise"]},
            "correlated_pairs": ident["correlated_pairs"]},
        "table_7_2": {
            "layout": list(THESIS_KEYS),
            **{f"trial_{t['trial']}": [t[k] for k in THESIS_KEYS] for t in doc["trials"]},
            "combined": [comb[k] for k in THESIS_KEYS],
            "thesis_combined": t72["combined"],
        },
        "table_7_4": {
            "layout": list(THESIS_KEYS),
            "evaluation": [doc["evaluation"][k] for k in THESIS_KEYS] if doc["evaluation"] else None,
            "thesis": [t74["force_percent"], t74["com_velocity_percent"], t74["trunk_orientation_deg"],
                       t74["ball_velocity_percent"], t74["overall_percent"]],
        },
        "score_percent": doc["score_percent"],
        "start_score_percent": doc["start_score_percent"],
        "evaluation_score_percent": doc["evaluation"]["score_percent"] if doc["evaluation"] else None,
        "below_thesis": {"combined_6.5": doc["score_percent"] < 6.5,
                         "evaluation_6.7": bool(doc["evaluation"] and doc["evaluation"]["score_percent"] < 6.7)},
        "penalties_incurred": doc["penalties_incurred"],
        "true_parameters_score_percent": truth_score,
        "true_draws": draws,
        "true_parameters_trials": [{k: t[k] for k in THESIS_KEYS} for t in truth_trials],
        "parameters": {n: {"found": found[n], "true": true.get(n),
                           "error_percent": (100 * (found[n] - true[n]) / true[n]) if true.get(n) else None,
                           "bounds": doc["bounds"][n]} for n in found if n in true},
        "evaluations": doc["evaluations"],
        "evaluation_evaluations": doc["evaluation"]["evaluations"] if doc["evaluation"] else None,
        "method": doc["method"], "seed": doc["seed"],
        "wall_s_determine": wall, "wall_s_data": t_data,
        "noise": {"marker_mm": a.noise_mm, "force_N": a.force_noise},
    }
    print(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
