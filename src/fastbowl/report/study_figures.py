"""PNG figures of an optimisation study (``fastbowl optimise --plot``), the thesis's chapter-9
comparisons: Figures 9.1-9.4 (joint angles, torques, activations, ground reaction force of the
torque-driven joints: baseline dashed, optimum solid), 9.5 (stick figures, baseline above,
optimum below), Table 9.1 (the configuration at FFC, baseline vs optimum), 9.14 (ball release
speed vs COM speed at FFC) and 9.15 (stick figures at three run-up speeds).

Everything drawn comes from simulation results and the study's JSON data; nothing here runs the
model.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from fastbowl.report.figures import _draw, _end_index, _plt, finish_grf

#: the torque-driven joints of Figures 9.1-9.3
JOINTS = ("front_ankle", "front_knee", "front_hip", "back_hip", "front_shoulder",
          "bowling_shoulder", "bowling_wrist", "bowling_elbow", "front_mtp")


def _pairs(path: Path, base, opt, series, title: str, unit: str, names) -> None:
    """One plot per name: baseline dashed, optimum solid, up to each run's release."""
    plt = _plt()
    nb, no = _end_index(base), _end_index(opt)
    tb, to = 1000 * base.time[:nb], 1000 * opt.time[:no]
    names = [n for n in names if n in series(base) and n in series(opt)]
    cols = 4
    rows = max(1, math.ceil(len(names) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.3 * rows), sharex=True)
    axes = np.atleast_1d(axes).ravel()
    for ax, n in zip(axes, names):
        ax.plot(tb, np.asarray(series(base)[n])[:nb], "k--", lw=1.1, label="baseline")
        ax.plot(to, np.asarray(series(opt)[n])[:no], "tab:blue", lw=1.5, label="optimum")
        ax.set_title(n.replace("_", " "), fontsize=9)
        ax.tick_params(labelsize=8)
    for ax in axes[len(names):]:
        ax.axis("off")
    for ax in axes[-cols:]:
        ax.set_xlabel("time (ms)", fontsize=8)
    if names:
        axes[0].legend(fontsize=7)
    fig.suptitle(f"{title} ({unit}): baseline dashed, optimum solid", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def angles(path, base, opt):
    _pairs(path, base, opt, lambda r: {k: np.degrees(v) for k, v in r.joint_angles.items()},
           "Figure 9.1 - joint angles", "deg", ("trunk",) + JOINTS)


def torques(path, base, opt):
    _pairs(path, base, opt, lambda r: r.joint_torques, "Figure 9.2 - joint torques", "Nm", JOINTS)


def activations(path, base, opt):
    names = list(base.activations or {})
    _pairs(path, base, opt, lambda r: r.activations or {}, "Figure 9.3 - activation levels", "-",
           names)


def ground_reaction(path, base, opt):
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.2), sharex=True)
    for r, style, label in ((base, "k--", "baseline"), (opt, "tab:blue", "optimum")):
        n = _end_index(r)
        for k, ax in enumerate(axes):
            ax.plot(1000 * r.time[:n], r.grf["front_total"][:n, k], style, lw=1.4, label=label)
    finish_grf(fig, axes, path, title="Figure 9.4 - front foot")


def _strip(axes_row, r, frames):
    pts = r.points
    n = _end_index(r)
    ally = np.concatenate([pts[k][:n, 1] for k in pts])
    for ax, i in zip(axes_row, np.linspace(0, n - 1, frames).round().astype(int)):
        _draw(ax, pts, i)
        cx = pts["hip_centre"][i, 0]
        ax.set_xlim(cx - 1.0, cx + 1.0)
        ax.set_ylim(min(-0.05, ally.min() - 0.05), ally.max() + 0.1)
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_title(f"{1000 * r.time[i]:.0f} ms", fontsize=8)


def stick_figures(path, runs: list, labels: list, title: str, frames: int = 7):
    plt = _plt()
    fig, axes = plt.subplots(len(runs), frames, figsize=(1.9 * frames, 3.3 * len(runs)),
                             sharey=True, squeeze=False)
    for row, r, lab in zip(axes, runs, labels):
        _strip(row, r, frames)
        row[0].set_ylabel(f"{lab}\n{r.summary['ball_release_speed_mps']:.1f} m/s", fontsize=9)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def configuration_table(path, data: dict):
    """Table 9.1 as a figure: the FFC angles of the baseline and the optimum (and the thesis's)."""
    plt = _plt()
    cfg = data["initial_configuration_deg"]
    thesis = dict(zip(("trunk", "front_ankle", "front_knee", "front_hip", "back_hip",
                       "front_shoulder", "bowling_shoulder"),
                      zip((93.6, 146.5, 170.5, 138.9, 205.7, 322.7, 71.8),
                          (93.5, 144.1, 172.3, 140.1, 202.6, 271.9, 53.9))))
    rows = [[n.replace("_", " "), f"{cfg['baseline'][n]:.1f}", f"{cfg['optimum'][n]:.1f}",
             f"{thesis[n][0]:.1f}", f"{thesis[n][1]:.1f}"] for n in cfg["baseline"]]
    fig, ax = plt.subplots(figsize=(7.5, 0.4 * len(rows) + 1.0))
    ax.axis("off")
    t = ax.table(cellText=rows, colLabels=["angle (deg)", "baseline", "optimum",
                                           "thesis matched", "thesis optimised"], loc="center")
    t.scale(1, 1.3)
    ax.set_title(f"Table 9.1 - configuration at FFC ({data['study']} study)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def runup_curve(path, data: dict):
    plt = _plt()
    sp = data["speeds"]
    v = [s["com_vx_mps"] for s in sp]
    b = [s["ball_speed_mps"] for s in sp]
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    ax.plot(v, b, "o-", color="tab:blue", label="fastbowl (optimised per speed)")
    pen = [(s["com_vx_mps"], s["ball_speed_mps"]) for s in sp if s["penalties_incurred"]]
    if pen:
        ax.plot(*zip(*pen), "o", mfc="white", mec="tab:red", ms=9,
                label="constraints broken (penalised)")
    ax.plot([data["baseline_com_vx_mps"]], [data["baseline_ball_speed_mps"]], "ks",
            label="baseline (configuration optimum)")
    ax.axvline(data["optimum_com_vx_mps"], color="tab:blue", lw=0.7, ls=":")
    ax.set_xlabel("horizontal COM velocity at FFC (m/s)")
    ax.set_ylabel("ball release speed (m/s)")
    ax.set_title("Figure 9.14 - ball release speed vs run-up speed", fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_study_figures(folder, study: str, base, opt, data: dict, speed_runs: dict | None = None):
    """Write the study's figures into ``folder``; ``speed_runs``: {COM vx: result} (runup)."""
    folder = Path(folder)
    out = []
    for name, fn in (("figure_9_1_angles.png", angles), ("figure_9_2_torques.png", torques),
                     ("figure_9_3_activations.png", activations),
                     ("figure_9_4_grf.png", ground_reaction)):
        fn(folder / name, base, opt)
        out.append(folder / name)
    stick_figures(folder / "figure_9_5_stick.png", [base, opt], ["baseline", "optimum"],
                  f"Figure 9.5 - baseline (upper) and {study} optimum (lower)")
    out.append(folder / "figure_9_5_stick.png")
    configuration_table(folder / "table_9_1.png", data)
    out.append(folder / "table_9_1.png")
    if study == "runup" and "speeds" in data:
        runup_curve(folder / "figure_9_14_runup.png", data)
        out.append(folder / "figure_9_14_runup.png")
        if speed_runs:
            vs = sorted(speed_runs)
            pick = sorted({vs[0], min(vs, key=lambda v: abs(v - data["optimum_com_vx_mps"])), vs[-1]})
            stick_figures(folder / "figure_9_15_runup_stick.png", [speed_runs[v] for v in pick],
                          [f"{v:g} m/s" for v in pick],
                          "Figure 9.15 - optimal technique at three run-up speeds")
            out.append(folder / "figure_9_15_runup_stick.png")
    return out
