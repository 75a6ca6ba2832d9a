"""``fastbowl history RUN.sqlite``: summarise an optimisation run (table, PNG plot, best parameters).

A ``fastbowl optimise`` study folder (or its study.json), or the checkpoint of a study run with
``--evaluations auto`` (its restarts are ``RUN-r1.sqlite``, ``RUN-r2.sqlite``, ... and the
evidence so far ``RUN-convergence.json``), is summarised by its restarts and whether the answer
converged."""

from __future__ import annotations

import argparse


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "history",
        help="summarise an optimisation run file: best score over time, a plot, the best parameters",
        description="Read the SQLite run file written by fastbowl.optimise.minimize(checkpoint=...) "
                    "(it may still be running) and print the best score after each generation / "
                    "step as a table, write a PNG plot of it, and write the best parameters found "
                    "as JSON (printed too). Given a `fastbowl optimise` output folder (or its "
                    "study.json), or the --checkpoint of a study run with --evaluations auto, "
                    "print its restarts and whether the answer converged (last line).")
    p.add_argument("run", metavar="RUN.sqlite",
                   help="the run file (checkpoint), or a fastbowl optimise output folder")
    p.add_argument("--plot", metavar="PNG",
                   help="where to write the plot (default: RUN-history.png beside the run file)")
    p.add_argument("--no-plot", action="store_true", help="write no plot")
    p.add_argument("--json", metavar="FILE",
                   help="where to write the best parameters (default: RUN-best.json beside the run file)")
    p.add_argument("--rows", type=int, default=20, metavar="N",
                   help="at most N table rows, evenly spread over the run, last included (default 20; 0: all)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import json
    import math
    from pathlib import Path

    from fastbowl.errors import InputError
    from fastbowl.io import atomic_write_text
    from fastbowl.optimise.store import RunStore

    if args.rows < 0:
        raise InputError("--rows", None, f"must be >= 0, got {args.rows}")
    path = Path(args.run)
    if path.is_dir() or path.suffix == ".json":
        return _study(path / "study.json" if path.is_dir() else path, args.rows)
    from fastbowl.optimise.restarts import checkpoint_for

    conv_file = Path(str(checkpoint_for(path, "convergence"))).with_suffix(".json")
    if not path.exists() and (conv_file.exists() or Path(checkpoint_for(path, "r1")).exists()):
        return _restarts(path, conv_file)
    store = RunStore.open(path, readonly=True)
    try:
        problem, status = store.problem, store.status()
        steps = store.steps()
        best = store.best_evaluation()
        nfev = store.count()
    finally:
        store.close()

    print(f"run: {path}")
    print(f"method: {problem.get('method')}  seed: {problem.get('seed')}  parameters: {problem.get('n')}")
    print(f"evaluations committed: {nfev}  status: {status.get('message', 'running')}")
    rows = _thin(steps, args.rows)
    print(f"{'step':>7} {'nfev':>10} {'elapsed_s':>10}  best")
    for step, n, b, t, _ in rows:
        print(f"{step:>7d} {n:>10d} {t:>10.1f}  {b:.10g}")

    if best is None:
        print("no evaluations committed yet")
        return 0
    eval_id, x_json, score, comps = best
    out = {
        "x": json.loads(x_json),
        "fun": score if math.isfinite(score) else None,
        "evaluation": eval_id,
        "components": _finite(json.loads(comps)) if comps else None,
        "method": problem.get("method"),
        "seed": problem.get("seed"),
        "bounds": [list(b) for b in zip(problem.get("low", []), problem.get("high", []))],
        "nfev": nfev,
        "status": status.get("message", "running"),
    }
    text = json.dumps(out, indent=2, allow_nan=False)
    json_path = Path(args.json) if args.json else path.with_name(path.stem + "-best.json")
    atomic_write_text(json_path, text + "\n")
    print(f"best parameters ({json_path}):")
    print(text)
    if not args.no_plot and steps:
        png = Path(args.plot) if args.plot else path.with_name(path.stem + "-history.png")
        _plot(steps, png, f"{problem.get('method')} seed {problem.get('seed')}: {path.name}")
        print(f"plot: {png}")
    return 0


def _convergence_text(conv: dict) -> str:
    from fastbowl.studies.optimisation import convergence_line

    return convergence_line(conv)


def _print_convergence(conv: dict, rows: int) -> None:
    print(f"criterion: {conv.get('criterion')}")
    print(f"{'restart':>7} {'seed':>11} {'evaluations':>11}  optimum (m/s)")
    for i, r in enumerate(conv.get("restarts") or []):
        print(f"{i + 1:>7d} {r.get('seed'):>11d} {r.get('evaluations'):>11d}  {r.get('optimum_mps'):.4f}")
    curve = conv.get("budget_curve") or []
    if curve:
        print(f"{'evaluations':>11}  best (m/s), the restarts' evaluations one after another")
        for n, b in _thin(curve, rows):
            print(f"{n:>11d}  {b:.4f}")


def _study(js, rows: int) -> int:
    """A ``fastbowl optimise`` study.json: its result and convergence."""
    import json
    from pathlib import Path

    from fastbowl.errors import InputError

    js = Path(js)
    try:
        d = json.loads(js.read_text())
    except (OSError, ValueError) as exc:
        raise InputError(str(js), None, f"not a readable study.json ({exc})") from None
    if "convergence" not in d or "study" not in d:
        raise InputError(str(js), "convergence", "missing (not a fastbowl optimise study.json "
                                                 "of this version)")
    conv = d["convergence"]
    print(f"study: {d['study']}  seed: {d.get('seed')}  evaluations: {d.get('evaluations')}")
    print(f"ball speed: {d.get('baseline_ball_speed_mps'):.3f} -> "
          f"{d.get('optimised_ball_speed_mps'):.3f} m/s ({d.get('improvement_percent'):+.2f} %), "
          f"penalties incurred: {d.get('penalties_incurred')}")
    _print_convergence(conv, rows)
    for sp in conv.get("speeds") or []:
        print(f"speed {sp['com_vx_mps']} m/s: converged {str(sp['converged']).lower()}, "
              f"spread {sp['spread_mps'] if sp['spread_mps'] is None else round(sp['spread_mps'], 4)} m/s")
    print(_convergence_text(conv))
    return 0


def _restarts(path, conv_file) -> int:
    """The restart files of a study run with --evaluations auto (it may still be running)."""
    import json
    import math

    from fastbowl.optimise.restarts import checkpoint_for
    from fastbowl.optimise.store import RunStore

    print(f"run: {path} (restarts of --evaluations auto)")
    k = 1
    print(f"{'restart':>7} {'seed':>11} {'evaluations':>11}  best score  status")
    while True:
        f = checkpoint_for(path, f"r{k}")
        from pathlib import Path

        if not Path(f).exists():
            break
        st = RunStore.open(f, readonly=True)
        try:
            best, n, status = st.best_evaluation(), st.count(), st.status()
            seed = st.problem.get("seed")
        finally:
            st.close()
        b = best[2] if best is not None and math.isfinite(best[2]) else float("nan")
        print(f"{k:>7d} {seed:>11d} {n:>11d}  {b:.6g}  {status.get('message', 'running')}")
        k += 1
    if conv_file.exists():
        conv = json.loads(conv_file.read_text())
        _print_convergence(conv, 10)
        print(_convergence_text(conv))
    else:
        print("converged: not yet decided (no restart has finished)")
    return 0


def _finite(obj):
    """Non-finite numbers (a failed component) as null, so the JSON is strict."""
    import math

    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    return obj


def _thin(steps, limit):
    if limit == 0 or len(steps) <= limit:
        return steps
    idx = sorted({round(i * (len(steps) - 1) / (limit - 1)) for i in range(limit)}) if limit > 1 else [len(steps) - 1]
    return [steps[i] for i in idx]


def _plot(steps, png, title):
    import os

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from fastbowl.io import mkstemp_beside

    nfev = np.array([s[1] for s in steps], dtype=float)
    best = np.array([s[2] for s in steps], dtype=float)
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=100)
    finite = np.isfinite(best)
    ax.plot(nfev[finite], best[finite], drawstyle="steps-post")
    # A log axis shows convergence best, when every score is positive.
    if finite.any() and np.all(best[finite] > 0):
        ax.set_yscale("log")
    ax.set_xlabel("evaluations")
    ax.set_ylabel("best score")
    ax.set_title(title, fontsize=9)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    png.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = mkstemp_beside(png, suffix=".png")
    os.close(fd)
    try:
        fig.savefig(tmp)
        os.replace(tmp, png)
    finally:
        plt.close(fig)
        if os.path.exists(tmp):
            os.unlink(tmp)
