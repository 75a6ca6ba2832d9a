"""PNG figures of a simulation: stick-figure filmstrip, joint angles, ground reaction forces,
and for torque-driven runs joint torques and activations, plus a GIF animation.

Like the thesis's Figures 7.5/8.5 (filmstrip), 8.7-8.9 (angles, torques, activations) and 8.11
(ground reaction force); comparisons of several runs as in Figures 9.1-9.4 (baseline dashed), and
ball speed against run-up speed as in Figure 9.14. Each function writes one PNG to ``path`` (a
file name or a binary file object).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

#: lines of the stick figure (point names of SimulationResult.points)
STICK = (
    ("front_toe", "front_mtp", "front_ankle", "front_knee", "front_hip"),
    ("front_mtp", "front_heel", "front_ankle"),
    ("front_hip", "back_hip"),
    ("hip_centre", "shoulder_centre", "head_top"),
    ("front_shoulder", "bowling_shoulder"),
    ("front_shoulder", "front_elbow", "front_hand"),
    ("bowling_shoulder", "bowling_elbow", "bowling_wrist", "bowling_hand_end"),
    ("back_hip", "back_knee", "back_ankle", "back_mtp", "back_toe"),
    ("back_mtp", "back_heel", "back_ankle"),
)
BOWLING = {("bowling_shoulder", "bowling_elbow", "bowling_wrist", "bowling_hand_end")}


def finish_grf(fig, axes, path, title: str = "front foot", suptitle: str | None = None) -> None:
    """Label a (horizontal, vertical) pair of front-foot force axes (time ms, N), legend on the
    second, and save the figure to ``path``."""
    for ax, comp in zip(axes, ("horizontal", "vertical")):
        ax.set_title(f"{title} {comp} force", fontsize=10)
        ax.set_xlabel("time (ms)")
        ax.set_ylabel("N")
    axes[1].legend(fontsize=8)
    if suptitle:
        fig.suptitle(suptitle, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    _plt().close(fig)


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _draw(ax, pts, i, alpha=1.0):
    for line in STICK:
        xy = np.array([pts[n][i] for n in line])
        colour = "tab:red" if line in BOWLING else "k"
        ax.plot(xy[:, 0], xy[:, 1], "-", color=colour, lw=1.6, alpha=alpha, solid_capstyle="round")
    b = pts["ball"][i]
    ax.plot(b[0], b[1], "o", color="tab:orange", ms=4, alpha=alpha)


def _end_index(result):
    t_end = result.release_time if result.release_time is not None else result.time[-1]
    return max(1, int(np.searchsorted(result.time, t_end + 1e-12)))


def filmstrip(result, path: Path, frames: int = 8) -> None:
    plt = _plt()
    n_end = _end_index(result)
    idx = np.linspace(0, n_end - 1, frames).round().astype(int)
    pts = result.points
    allx = np.concatenate([pts[n][:n_end, 0] for n in pts])
    ally = np.concatenate([pts[n][:n_end, 1] for n in pts])
    fig, axes = plt.subplots(1, frames, figsize=(2.0 * frames, 3.6), sharey=True)
    for ax, i in zip(axes, idx):
        _draw(ax, pts, i)
        cx = pts["hip_centre"][i, 0]
        ax.set_xlim(cx - 1.0, cx + 1.0)
        ax.set_ylim(min(-0.05, ally.min() - 0.05), ally.max() + 0.1)
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_aspect("equal")
        ax.set_title(f"{1000 * result.time[i]:.0f} ms", fontsize=9)
        ax.set_xticks([])
    axes[0].set_ylabel("height (m)")
    title = f"{result.model.name} - {result.mode}-driven"
    if result.release_time is not None:
        title += f"; release at {1000 * result.release_time:.0f} ms, ball {result.summary['ball_release_speed_mps']:.1f} m/s"
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _grid(result, path: Path, series: dict, title: str, colour: str, label, zero_line=False) -> None:
    """One small plot per joint (a grid of 4 columns) up to release."""
    plt = _plt()
    n_end = _end_index(result)
    t = 1000 * result.time[:n_end]
    names = list(series)
    cols = 4
    rows = math.ceil(len(names) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.2 * rows), sharex=True)
    axes = np.atleast_1d(axes).ravel()
    for ax, j in zip(axes, names):
        ax.plot(t, series[j][:n_end], color=colour)
        if zero_line:
            ax.axhline(0, color="0.7", lw=0.6)
        ax.set_title(label(j), fontsize=9)
        ax.tick_params(labelsize=8)
    for ax in axes[len(names):]:
        ax.axis("off")
    for ax in axes[-cols:]:
        ax.set_xlabel("time (ms)", fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def joint_angles(result, path: Path) -> None:
    names = ["trunk"] + [j for j in result.joint_angles if j != "trunk"]
    _grid(result, path, {j: np.degrees(result.joint_angles[j]) for j in names},
          "joint angles (deg, thesis anatomical convention)", "tab:blue",
          lambda j: j.replace("_", " ") + (" (driven)" if j in result.driven else ""))


def joint_torques(result, path: Path) -> None:
    _grid(result, path, result.joint_torques,
          "joint torques (Nm, generalised: positive increases the Autolev joint angle)", "tab:green",
          lambda j: j.replace("_", " ") + (" (driving)" if j in result.driven else ""), zero_line=True)


def ground_reaction(result, path: Path) -> None:
    plt = _plt()
    n_end = _end_index(result)
    t = 1000 * result.time[:n_end]
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.2), sharex=True)
    for k, (ax, comp) in enumerate(zip(axes, ("horizontal", "vertical"))):
        for name, style in (("front_toe", ":"), ("front_mtp", "--"), ("front_heel", "-.")):
            ax.plot(t, result.grf[name][:n_end, k], style, lw=1, label=name.replace("front_", ""))
        ax.plot(t, result.grf["front_total"][:n_end, k], "k-", lw=1.8, label="total")
    finish_grf(fig, axes, path)


def activations(result, path: Path) -> None:
    acts = getattr(result, "activations", None)
    if acts:
        _grid(result, path, acts, "activation levels", "tab:purple", lambda n: n.replace("_", " "))


def animation(result, path: Path, fps: int = 25) -> None:
    """Stick-figure GIF of the delivery (real time slowed 20x)."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    plt = _plt()
    n_end = _end_index(result)
    step = max(1, int(round(0.002 / max(result.time[1] - result.time[0], 1e-9))))
    idx = list(range(0, n_end, step))
    pts = result.points
    fig, ax = plt.subplots(figsize=(5, 4))
    xs = np.concatenate([pts[n][:n_end, 0] for n in pts])
    ys = np.concatenate([pts[n][:n_end, 1] for n in pts])

    def frame(k):
        ax.clear()
        i = idx[k]
        _draw(ax, pts, i)
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_xlim(xs.min() - 0.2, xs.max() + 0.2)
        ax.set_ylim(min(-0.05, ys.min() - 0.05), ys.max() + 0.1)
        ax.set_aspect("equal")
        ax.set_title(f"t = {1000 * result.time[i]:.0f} ms")

    anim = FuncAnimation(fig, frame, frames=len(idx))
    anim.save(path, writer=PillowWriter(fps=fps))
    plt.close(fig)


def write_figures(result, folder: Path) -> list[Path]:
    folder = Path(folder)
    out = []
    for name, fn in (("filmstrip.png", filmstrip), ("joint_angles.png", joint_angles),
                     ("joint_torques.png", joint_torques), ("ground_reaction.png", ground_reaction)):
        fn(result, folder / name)
        out.append(folder / name)
    if getattr(result, "activations", None):
        activations(result, folder / "activations.png")
        out.append(folder / "activations.png")
    if result.mode == "torque":
        animation(result, folder / "delivery.gif")
        out.append(folder / "delivery.gif")
    return out


# ---- comparisons of several runs (the thesis's Figures 9.1-9.4: baseline dashed, optimum solid) ----

def _styles(n):
    """Line style per run: the first (the baseline) dashed grey, the others solid in colour."""
    colours = ("0.35", "tab:blue", "tab:red", "tab:green", "tab:purple", "tab:brown")
    return [("--" if k == 0 else "-", colours[k % len(colours)]) for k in range(n)]


def compare_joint_angles(results, labels, path) -> None:
    """Joint angles of several runs, one small plot per joint, each run up to its release."""
    plt = _plt()
    names = ["trunk"] + [j for j in results[0].joint_angles if j != "trunk"]
    cols = 4
    rows = math.ceil(len(names) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.2 * rows), sharex=True)
    axes = np.atleast_1d(axes).ravel()
    for r, lab, (ls, c) in zip(results, labels, _styles(len(results))):
        n_end = _end_index(r)
        t = 1000 * r.time[:n_end]
        for ax, j in zip(axes, names):
            if j in r.joint_angles:
                ax.plot(t, np.degrees(r.joint_angles[j][:n_end]), ls, color=c, lw=1.2, label=lab)
    for ax, j in zip(axes, names):
        ax.set_title(j.replace("_", " "), fontsize=9)
        ax.tick_params(labelsize=8)
        ax.ticklabel_format(axis="y", useOffset=False)
    for ax in axes[len(names):]:
        ax.axis("off")
    for ax in axes[-cols:]:
        ax.set_xlabel("time (ms)", fontsize=8)
    axes[0].legend(fontsize=7)
    fig.suptitle("joint angles (deg, thesis anatomical convention)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def compare_ground_reaction(results, labels, path) -> None:
    """Front-foot total horizontal and vertical ground reaction force of several runs."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.2), sharex=True)
    for r, lab, (ls, c) in zip(results, labels, _styles(len(results))):
        n_end = _end_index(r)
        t = 1000 * r.time[:n_end]
        for k, ax in enumerate(axes):
            ax.plot(t, r.grf["front_total"][:n_end, k], ls, color=c, lw=1.4, label=lab)
    finish_grf(fig, axes, path)


def runup_curve(com_vx, ball_speed, path, optimum=None, thesis_optimum=None) -> None:
    """Ball release speed against horizontal COM velocity at FFC (the thesis's Figure 9.14)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.5, 3.4))
    order = np.argsort(com_vx)
    ax.plot(np.asarray(com_vx)[order], np.asarray(ball_speed)[order], "o-", color="tab:blue",
            label="fastbowl")
    if optimum is not None:
        ax.axvline(optimum, color="tab:blue", ls=":", lw=1, label=f"optimum {optimum:.2f} m/s")
    if thesis_optimum is not None:
        ax.axvline(thesis_optimum, color="0.4", ls="--", lw=1,
                   label=f"thesis optimum {thesis_optimum:.1f} m/s")
    ax.set_xlabel("horizontal COM velocity at FFC (m/s)")
    ax.set_ylabel("ball release speed (m/s)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def identifiability_figure(ident: dict, path: Path) -> None:
    """match.json's / determine.json's ``identifiability``: each parameter's interval (the score
    within 0.1 percentage point, profile) as a bar on its bound range (0 = low, 1 = high), the
    value a dot; identified parameters dark, the others light, inert ones grey."""
    plt = _plt()
    names = list(ident["parameters"])
    n = len(names)
    fig, ax = plt.subplots(figsize=(7.5, 1.2 + 0.16 * n))
    for k, name in enumerate(names):
        d = ident["parameters"][name]
        lo, hi = d["interval"]
        b = d.get("bounds")
        y = n - 1 - k
        if b is None or not b[1] > b[0]:
            continue
        s = lambda v: (v - b[0]) / (b[1] - b[0])
        colour = "0.6" if d.get("inert") else ("C0" if d["identified"] else "C1")
        ax.plot([s(lo), s(hi)], [y, y], color=colour, lw=4 if d["identified"] else 2, alpha=0.9)
        ax.plot([s(d["value"])], [y], "k.", ms=4)
    ax.set_yticks(range(n))
    ax.set_yticklabels(names[::-1], fontsize=6)
    ax.set_xlim(-0.02, 1.02)
    ax.set_xlabel("bound range (0 = low, 1 = high)")
    ax.set_title(f"identifiability: {ident['n_identified']} of {n} identified "
                 f"(interval < {ident['identified_fraction']:g} of the range; "
                 f"score within {ident['threshold_pp']:g} pp)", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
