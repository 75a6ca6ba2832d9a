"""Figures of a match (``fastbowl match --plot``), after the thesis's chapter 8: 8.5 stick figures
(recorded above simulated), 8.6 centre of mass, 8.7 joint angles, 8.8 activation levels, 8.9 joint
torques and 8.11 ground reaction force, recorded and simulated together where the recording has
the series (a ``--targets`` match has none: simulated only).

``recorded`` is what ``fastbowl.performance.folder.read_folder`` returns (or None); ``result`` the
matched run's full ``SimulationResult``. No physics here: only plotting of given series.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fastbowl.report.figures import BOWLING, STICK, _end_index, _plt, finish_grf

SIM = dict(color="tab:blue", lw=1.5, label="simulated")
REC = dict(color="k", lw=1.2, ls="--", label="recorded")


def _rec_window(recorded, table: str, t_end: float):
    if recorded is None:
        return None
    d = recorded[table]
    t = np.asarray(d["time"], dtype=float)
    m = (t >= -1e-9) & (t <= t_end + 1e-9)
    return {k: np.asarray(v, dtype=float)[m] for k, v in d.items()}


def _rec_points(markers) -> dict:
    names = {k[:-2] for k in markers if k.endswith("_x")}
    return {n: np.column_stack([markers[f"{n}_x"], markers[f"{n}_y"]]) for n in names
            if f"{n}_y" in markers}


def _sticks(ax, pts, i, colour="k"):
    for line in STICK:
        if not all(n in pts for n in line):
            continue
        xy = np.array([pts[n][i] for n in line])
        ax.plot(xy[:, 0], xy[:, 1], "-", color="tab:red" if line in BOWLING else colour, lw=1.4)
    if "ball" in pts:
        ax.plot(*pts["ball"][i], "o", color="tab:orange", ms=3)


def stick_figures(result, recorded, path: Path, frames: int = 6) -> None:
    """Figure 8.5: recorded (top row) above simulated (bottom row) at the same instants."""
    plt = _plt()
    n_end = _end_index(result)
    t_end = float(result.time[n_end - 1])
    times = np.linspace(0.0, t_end, frames)
    rec = _rec_window(recorded, "markers", t_end) if recorded is not None else None
    rows = 2 if rec is not None and rec["time"].size else 1
    fig, axes = plt.subplots(rows, frames, figsize=(2.0 * frames, 3.4 * rows), squeeze=False,
                             sharex="col", sharey=True)
    sim_pts = {k: np.asarray(v)[:n_end] for k, v in result.points.items()}
    for c, tt in enumerate(times):
        i = int(np.argmin(np.abs(result.time[:n_end] - tt)))
        ax = axes[rows - 1, c]
        _sticks(ax, sim_pts, i)
        ax.set_title(f"sim {1000 * tt:.0f} ms", fontsize=8)
        if rows == 2:
            rp = _rec_points(rec)
            j = int(np.argmin(np.abs(rec["time"] - tt)))
            _sticks(axes[0, c], rp, j, colour="0.3")
            axes[0, c].set_title(f"recorded {1000 * rec['time'][j]:.0f} ms", fontsize=8)
    for ax in axes.ravel():
        ax.set_aspect("equal")
        ax.axis("off")
    fig.suptitle("Figure 8.5 layout: " + ("recorded (top) and simulated (bottom)" if rows == 2
                                          else "simulated (no recording: --targets)"), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def centre_of_mass(result, recorded, path: Path) -> None:
    """Figure 8.6: COM horizontal and vertical position against time."""
    plt = _plt()
    n_end = _end_index(result)
    t = 1000 * result.time[:n_end]
    com = np.asarray(result.points["com"])[:n_end]
    rec = _rec_window(recorded, "markers", float(result.time[n_end - 1]))
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.2))
    for k, (ax, name) in enumerate(zip(axes, ("horizontal", "vertical"))):
        ax.plot(t, com[:, k], **SIM)
        if rec is not None and "com_x" in rec:
            ax.plot(1000 * rec["time"], rec[("com_x", "com_y")[k]], **REC)
        ax.set_title(f"COM {name} position", fontsize=10)
        ax.set_xlabel("time (ms)")
        ax.set_ylabel("m")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _grid(series_sim, t_sim, series_rec, t_rec, path, title, unit, zero=False):
    plt = _plt()
    names = list(series_sim)
    ncol = 4
    nrow = -(-len(names) // ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.2 * ncol, 2.3 * nrow), squeeze=False)
    for ax, n in zip(axes.ravel(), names):
        ax.plot(1000 * t_sim, series_sim[n], **SIM)
        if series_rec is not None and n in series_rec:
            ax.plot(1000 * t_rec, series_rec[n], **REC)
        if zero:
            ax.axhline(0, color="0.7", lw=0.6)
        ax.set_title(n.replace("_", " "), fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in axes.ravel()[len(names):]:
        ax.axis("off")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(f"{title} ({unit}; time in ms from FFC)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def joint_angles(result, recorded, path: Path) -> None:
    """Figure 8.7: the nine torque-driven joints and the trunk, anatomical angles (deg)."""
    n_end = _end_index(result)
    rec = _rec_window(recorded, "angles", float(result.time[n_end - 1]))
    names = ["trunk"] + [j for j in result.joint_angles if j != "trunk" and j not in result.driven]
    sim = {j: np.degrees(np.unwrap(np.asarray(result.joint_angles[j])[:n_end])) for j in names}
    recd = None
    if rec is not None:
        recd = {}
        for j in names:
            if j in rec:
                r = np.degrees(np.unwrap(rec[j]))
                # hips and shoulders are reduced to [0, 360): put the record on the simulation's turn
                r += 360.0 * np.round((sim[j][0] - r[0]) / 360.0)
                recd[j] = r
    _grid(sim, result.time[:n_end], recd, None if rec is None else rec["time"], path,
          "Figure 8.7 layout: joint angles", "deg")


def activations(result, path: Path) -> None:
    """Figure 8.8: activation level of each torque generator (simulated only: the recording has
    none)."""
    n_end = _end_index(result)
    acts = {k: np.asarray(v)[:n_end] for k, v in (result.activations or {}).items()}
    if acts:
        _grid(acts, result.time[:n_end], None, None, path,
              "Figure 8.8 layout: activation levels (simulated)", "0-1")


def joint_torques(result, path: Path) -> None:
    """Figure 8.9: joint torques of the torque-driven joints (simulated only)."""
    n_end = _end_index(result)
    tq = {k: np.asarray(v)[:n_end] for k, v in result.joint_torques.items() if k not in result.driven}
    _grid(tq, result.time[:n_end], None, None, path,
          "Figure 8.9 layout: joint torques (simulated)", "Nm", zero=True)


def ground_reaction(result, recorded, path: Path) -> None:
    """Figure 8.11: front-foot horizontal and vertical force, recorded and simulated."""
    plt = _plt()
    n_end = _end_index(result)
    t = 1000 * result.time[:n_end]
    f = np.asarray(result.grf["front_total"])[:n_end]
    rec = _rec_window(recorded, "grf", float(result.time[n_end - 1]))
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.2), sharex=True)
    for k, (ax, name) in enumerate(zip(axes, ("horizontal", "vertical"))):
        ax.plot(t, f[:, k], **SIM)
        if rec is not None:
            ax.plot(1000 * rec["time"], rec[("fx", "fy")[k]], **REC)
    finish_grf(fig, axes, path, suptitle="Figure 8.11 layout")


def write_match_figures(folder: Path, result, recorded=None) -> list[Path]:
    folder = Path(folder)
    out = {"fig8_5_stick_figures.png": lambda p: stick_figures(result, recorded, p),
           "fig8_6_com.png": lambda p: centre_of_mass(result, recorded, p),
           "fig8_7_joint_angles.png": lambda p: joint_angles(result, recorded, p),
           "fig8_8_activations.png": lambda p: activations(result, p),
           "fig8_9_joint_torques.png": lambda p: joint_torques(result, p),
           "fig8_11_grf.png": lambda p: ground_reaction(result, recorded, p)}
    paths = []
    for name, draw in out.items():
        draw(folder / name)
        paths.append(folder / name)
    return paths
