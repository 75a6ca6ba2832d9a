"""How well `fastbowl process` recovers what was simulated: the table of docs/performance.md.

Synthetic trials (`fastbowl synth`'s writer) of several deliveries, at several marker and force
noise levels and seeds, processed back and compared with the simulation's own summary:

- release instant (processed ``release_time_s`` from its FFC against the simulation's release
  from its start; target: within one marker frame);
- COM velocity at FFC and at release, per component (target 0.05 m/s);
- ball release velocity, per component (target 0.2 m/s);
- peak horizontal and vertical force, signed extremes (target 3 %);
- FFC: the processed contact instant against the simulation's start (s).

Then the scores that stand on processing: the twin of tools/twin_match.py scored with its own
(true) parameters against its own processed trial (eq 8.3, target <= 1 %), and the built-in
bowler's own parameters against four synthetic trials of its angle-driven delivery (1 mm, 4 N,
seeds 1-4; eq 7.2 per trial, the README's "from your own trials" set-up; target S4 <= 1 %).

    python tools/processing_table.py --out runs/processing [--optimum OPT/bowler.toml]
        [--seeds 3] [--quick]

``--optimum``: a study optimum's bowler (e.g. `fastbowl optimise configuration ... --evaluations 200`)
as one more, different delivery. Writes OUT/processing.json and prints the markdown tables.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

#: (marker noise mm, force noise N): the issue's range, 0-2 mm and 0-10 N
NOISE = ((0.0, 0.0), (1.0, 5.0), (2.0, 10.0))
#: FFC robustness (issue 21 item 6): force noise alone
FORCE_NOISE = (5.0, 10.0, 20.0)
TARGETS = {"release_ms": 1000.0 / 300.0, "com_mps": 0.05, "ball_mps": 0.2, "peak_percent": 3.0}


def _simulate(bowler, mode):
    from fastbowl.simulate import simulate

    return simulate(bowler, mode=mode, output_dt=1 / 1500, after_release_s=0.05)


def recover(res, bowler_data, path: Path, noise_mm: float, force_n: float, seed: int) -> dict:
    """Write one synthetic trial of ``res``, process it, return the differences from the truth."""
    from fastbowl.performance.folder import summary
    from fastbowl.performance.pipeline import process_trial
    from fastbowl.performance.synth import write_synthetic_c3d

    meta = bowler_data.get("meta", {})
    g = float(bowler_data.get("gravity", {}).get("g", -9.81))
    write_synthetic_c3d(str(path), res, front_leg=meta.get("front_leg", "left"),
                        bowling_arm=meta.get("bowling_arm", "right"), noise_mm=noise_mm,
                        force_noise_n=force_n, seed=seed, g=g)
    d = summary(process_trial(str(path), bowler_data), "synthetic")
    s = res.summary
    pre = 0.05  # synth's flight before contact (s)
    diff = lambda a, b: [float(x) for x in np.asarray(a, float) - np.asarray(b, float)]
    return {
        "noise_mm": noise_mm, "force_noise_N": force_n, "seed": seed,
        "ffc_ms": 1e3 * (d["instants"]["ffc_file_time_s"] - pre),
        "ffc_threshold_N": d["instants"]["ffc_threshold_N"],
        "release_ms": 1e3 * (d["release_time_s"] - s["release_time_s"]),
        # the instant itself, on the file's time base (release_ms also holds FFC's own offset)
        "release_instant_ms": 1e3 * (d["instants"]["ffc_file_time_s"] + d["release_time_s"]
                                     - pre - s["release_time_s"]),
        "release_detected_ms": 1e3 * (d["instants"]["release_detected_time_s"] - s["release_time_s"]),
        "com_ffc_mps": diff(d["com_velocity_ffc_mps"], s["com_velocity_ffc_mps"]),
        "com_release_mps": diff(d["com_velocity_release_mps"], s["com_velocity_release_mps"]),
        "com_release_markers_mps": diff(d["com_velocity_markers_mps"]["release"], s["com_velocity_release_mps"]),
        "ball_mps": diff(d["ball_release_velocity_mps"], s["ball_release_velocity_mps"]),
        "peak_percent": [float(100.0 * (a / b - 1.0)) for a, b in zip(d["peak_grf_N"], s["peak_grf_N"])],
    }


def worst(rows: list[dict]) -> dict:
    """The largest magnitude of each difference over rows (per component for vectors)."""
    out = {}
    for k in ("ffc_ms", "release_instant_ms", "release_ms", "release_detected_ms", "com_ffc_mps", "com_release_mps",
              "com_release_markers_mps", "ball_mps", "peak_percent"):
        v = np.abs(np.array([r[k] for r in rows], float))
        out[k] = v.max(axis=0).tolist()
    return out


def twin_truth(out: Path) -> dict:
    """tools/twin_match.py's twin (seed 1): its own parameters against its processed trial."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import twin_match

    from fastbowl.bowler import load_bowler
    from fastbowl.performance.folder import write_folder
    from fastbowl.performance.pipeline import process_trial
    from fastbowl.performance.synth import write_synthetic_c3d

    out.mkdir(parents=True, exist_ok=True)
    changed = twin_match.make_twin(out, 1, 4, 0.1, 0.02)
    res = _simulate(str(out / "twin.toml"), "torque")
    write_synthetic_c3d(str(out / "twin.c3d"), res)
    b = load_bowler("felton2014")
    write_folder(str(out / "performance"), process_trial(str(out / "twin.c3d"), b.data), b.name)
    return twin_match.truth_score(out, changed)


def own_trials(out: Path, noise_mm: float = 1.0, force_n: float = 4.0, seeds: int = 4) -> dict:
    """The built-in bowler's own parameters against synthetic trials of its angle-driven
    delivery (1 mm, 4 N, seeds 1-4: the README's four; ``seeds`` > 4 adds more, as a check that
    the figures are not the four seeds'): eq 7.2 per trial, release at the bowler's own release
    angle."""
    from fastbowl.bowler import load_bowler
    from fastbowl.performance.folder import write_folder
    from fastbowl.performance.pipeline import process_trial
    from fastbowl.performance.synth import write_synthetic_c3d
    from fastbowl.studies.determination import Determination

    out.mkdir(parents=True, exist_ok=True)
    b = load_bowler("felton2014")
    res = _simulate(b, "angle")
    folders = []
    for k in range(1, seeds + 1):
        c3d = out / f"t{k}.c3d"
        write_synthetic_c3d(str(c3d), res, noise_mm=noise_mm, force_noise_n=force_n, seed=k)
        write_folder(str(out / f"t{k}"), process_trial(str(c3d), b.data), b.name)
        folders.append(out / f"t{k}")
    study = Determination(b, folders)
    keys = ("S1_force_percent", "S2_com_percent", "S3_trunk_deg", "S4_ball_percent", "score_percent",
            "release_time_s")
    out_d = {"simulated_release_time_s": res.release_time, "noise_mm": noise_mm, "force_noise_N": force_n}
    # the true release: the bowler's own angle, or (the same release in the recording's frame)
    # the recorded shoulder angle at the recorded release instant (the search's start)
    for how in ("bowler_release_angle", "recorded_release_angle"):
        x = study.start()
        rel = float(b["release"]["shoulder_angle"])
        bounds = study.table.bounds
        inside = []
        for i, p in enumerate(study.table):
            if p.argument == "release" and how == "bowler_release_angle":
                inside.append(bool(bounds[i, 0] <= rel <= bounds[i, 1]))
                x[i] = min(max(rel, bounds[i, 0]), bounds[i, 1])
            elif p.argument == "initial":
                x[i] = 0.0
        total, _ = study(x)
        out_d[how] = {"score_percent": total, "release_angle_inside_window": inside,
                      "trials": [{k: r[k] for k in keys} for r in study.report(x)]}
    return out_d


def markdown(table: dict) -> str:
    lines = ["| delivery | markers (mm) | forces (N) | seeds | release instant (ms) | release from FFC (ms) | "
             "2 cm rule (ms) | COM at FFC (m/s) | COM at release (m/s) | ball at release (m/s) | "
             "peak Fx, Fy (%) |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    f2 = lambda v: ", ".join(f"{x:.3f}" for x in v)
    for name, d in table["deliveries"].items():
        for lvl in d["levels"]:
            w = lvl["worst"]
            lines.append(f"| {name} | {lvl['noise_mm']:g} | {lvl['force_noise_N']:g} | {lvl['seeds']} | "
                         f"{w['release_instant_ms']:.2f} | {w['release_ms']:.2f} | "
                         f"{w['release_detected_ms']:.2f} | {f2(w['com_ffc_mps'])} | "
                         f"{f2(w['com_release_mps'])} | {f2(w['ball_mps'])} | "
                         f"{', '.join(f'{x:.2f}' for x in w['peak_percent'])} |")
    lines += ["", "| force noise (N) | FFC threshold (N) | FFC - simulation start (ms), worst |", "|---|---|---|"]
    for r in table["ffc"]:
        lines.append(f"| {r['force_noise_N']:g} | {r['threshold_N']:.1f} | {r['worst_ms']:.3f} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--optimum", help="a study optimum's bowler.toml (one more delivery, torque mode)")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="recovery table only (no scores)")
    ap.add_argument("--scores-only", action="store_true", help="the scores only (no recovery table)")
    ap.add_argument("--own-seeds", type=int, default=8,
                    help="synthetic trials of the built-in bowler's own delivery scored (default 8: the "
                         "README's seeds 1-4 and 5-8 as a check)")
    a = ap.parse_args(argv)

    from fastbowl.bowler import load_bowler

    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    deliveries = [("matched (torque)", "felton2014", "torque"), ("matched (angle)", "felton2014", "angle")]
    if a.optimum:
        deliveries.append(("study optimum (torque)", a.optimum, "torque"))
    table = {"targets": TARGETS, "deliveries": {}, "ffc": []}
    for name, bowler, mode in ([] if a.scores_only else deliveries):
        b = load_bowler(bowler)
        res = _simulate(b, mode)
        levels = []
        for mm, fn in NOISE:
            rows = [recover(res, b.data, out / "trial.c3d", mm, fn, seed) for seed in range(1, a.seeds + 1)]
            levels.append({"noise_mm": mm, "force_noise_N": fn, "seeds": len(rows), "rows": rows,
                           "worst": worst(rows)})
        table["deliveries"][name] = {"bowler": str(bowler), "mode": mode,
                                     "release_time_s": res.release_time,
                                     "ball_release_speed_mps": res.summary["ball_release_speed_mps"],
                                     "levels": levels}
        if name == "matched (torque)":
            for fn in FORCE_NOISE:
                rows = [recover(res, b.data, out / "trial.c3d", 0.0, fn, seed) for seed in range(1, a.seeds + 1)]
                table["ffc"].append({"force_noise_N": fn, "threshold_N": max(r["ffc_threshold_N"] for r in rows),
                                     "worst_ms": float(max(abs(r["ffc_ms"]) for r in rows)), "rows": rows})
    if not a.quick:
        table["twin_truth"] = twin_truth(out / "twin")
        table["own_trials"] = own_trials(out / "own", seeds=a.own_seeds)
        table["own_trials_noise_free"] = own_trials(out / "own0", 0.0, 0.0)
    (out / "processing.json").write_text(json.dumps(table, indent=1) + "\n")
    if not a.scores_only:
        print(markdown(table))
    if not a.quick:
        print("twin truth:", json.dumps(table["twin_truth"]))
        print("own trials:", json.dumps(table["own_trials"]))
        print("own trials, no noise:", json.dumps(table["own_trials_noise_free"]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
