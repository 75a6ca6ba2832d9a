"""``fastbowl history RUN.sqlite``: summarise an optimisation run (table, PNG plot, best parameters)."""

from __future__ import annotations

import argparse


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "history",
        help="summarise an optimisation run file: best score over time, a plot, the best parameters",
        description="Read the SQLite run file written by fastbowl.optimise.minimize(checkpoint=...) "
                    "(it may still be running) and print the best score after each generation / "
                    "step as a table, write a PNG plot of it, and write the best parameters found "
                    "as JSON (printed too).")
    p.add_argument("run", metavar="RUN.sqlite", help="the run file (checkpoint)")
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
