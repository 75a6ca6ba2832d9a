"""Figures of ``fastbowl determine --plot``: the thesis's Figures 7.3/7.4 (recorded and simulated
front-foot ground reaction force, horizontal and vertical, one row per trial) and 7.5 (stick
figures: the recorded delivery above, the simulation below, at the same instants).

Inputs are plain data (no physics): per trial a label, its recorded GRF (time, [fx, fy]), its
recorded marker table (``markers.csv`` columns), and the simulation result (``time``, ``grf``
with ``front_total``, ``points``, ``release_time``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fastbowl.report.figures import STICK, _plt


def ground_reaction_forces(runs, path: Path) -> None:
    """Figures 7.3/7.4: one row per run, horizontal and vertical force, recorded vs simulated."""
    plt = _plt()
    fig, axes = plt.subplots(len(runs), 2, figsize=(9, 2.6 * len(runs)), squeeze=False)
    for row, run in zip(axes, runs):
        t_end = run["result"].release_time if run["result"].release_time is not None else run["result"].time[-1]
        gt, g = np.asarray(run["grf_time"]), np.asarray(run["grf"])
        keep = (gt >= 0) & (gt <= max(t_end, run["recorded_release"]) + 1e-9)
        st = np.asarray(run["result"].time)
        sg = np.asarray(run["result"].grf["front_total"])
        for c, (ax, name) in enumerate(zip(row, ("horizontal", "vertical"))):
            ax.plot(1000 * gt[keep], g[keep, c], color="k", lw=1.2, label="recorded")
            ax.plot(1000 * st, sg[:, c], color="tab:blue", lw=1.2, ls="--", label="simulated")
            ax.axvline(1000 * run["recorded_release"], color="0.6", lw=0.8)
            ax.set_title(f"{run['label']}: {name} GRF", fontsize=9)
            ax.set_xlabel("time from FFC (ms)")
            ax.set_ylabel("force (N)")
        row[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _draw(ax, pts: dict, i: int, colour: str):
    for line in STICK:
        if not all(n in pts for n in line):
            continue
        xy = np.array([pts[n][i] for n in line])
        ax.plot(xy[:, 0], xy[:, 1], "-", color=colour, lw=1.4, solid_capstyle="round")
    if "ball" in pts:
        ax.plot(pts["ball"][i, 0], pts["ball"][i, 1], "o", color="tab:orange", ms=3)


def _marker_points(markers: dict) -> dict:
    out = {}
    for k in markers:
        if k.endswith("_x") and k[:-2] + "_y" in markers:
            out[k[:-2]] = np.column_stack([markers[k], markers[k[:-2] + "_y"]])
    if "front_hip" in out and "back_hip" in out:
        out["hip_centre"] = 0.5 * (out["front_hip"] + out["back_hip"])
    if "front_shoulder" in out and "bowling_shoulder" in out:
        out["shoulder_centre"] = 0.5 * (out["front_shoulder"] + out["bowling_shoulder"])
    return out


def stick_figures(run, path: Path, frames: int = 6) -> None:
    """Figure 7.5: the recorded delivery (upper row) and the simulation (lower) at the same times."""
    plt = _plt()
    res = run["result"]
    t_end = res.release_time if res.release_time is not None else res.time[-1]
    times = np.linspace(0.0, t_end, frames)
    mt = np.asarray(run["markers"]["time"])
    rec = _marker_points(run["markers"])
    sim = res.points
    fig, axes = plt.subplots(2, frames, figsize=(2.0 * frames, 6.8), sharey=True)
    for k, t in enumerate(times):
        i_rec = int(np.argmin(np.abs(mt - t)))
        i_sim = int(np.argmin(np.abs(np.asarray(res.time) - t)))
        for ax, pts, i, colour in ((axes[0, k], rec, i_rec, "k"), (axes[1, k], sim, i_sim, "tab:blue")):
            _draw(ax, pts, i, colour)
            cx = pts["hip_centre"][i, 0] if "hip_centre" in pts else 0.0
            ax.set_xlim(cx - 1.0, cx + 1.0)
            ax.set_ylim(-0.1, 2.7)
            ax.axhline(0.0, color="0.6", lw=0.8)
            ax.set_aspect("equal")
            ax.set_xticks([])
        axes[0, k].set_title(f"{1000 * t:.0f} ms", fontsize=9)
    axes[0, 0].set_ylabel("recorded")
    axes[1, 0].set_ylabel("simulated")
    fig.suptitle(run["label"], fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_determine_figures(runs, folder: Path) -> list[Path]:
    """runs: dicts with label, grf_time, grf, recorded_release, markers, result. Writes
    grf_trials.png (Figures 7.3/7.4) and stick_<n>.png (Figure 7.5) per run."""
    folder = Path(folder)
    paths = [folder / "grf_trials.png"]
    ground_reaction_forces(runs, paths[0])
    for n, run in enumerate(runs, 1):
        p = folder / f"stick_{n}.png"
        stick_figures(run, p)
        paths.append(p)
    return paths
