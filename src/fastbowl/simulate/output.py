"""Write a simulation to a run folder: summary.json and time series as CSV and OpenSim .sto."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fastbowl.bowler import JOINTS
from fastbowl.io import write_csv, write_json, write_sto
from fastbowl.model import layout as L


def _both(folder: Path, stem: str, columns: list[str], data: np.ndarray, title: str) -> None:
    write_csv(folder / f"{stem}.csv", columns, data)
    write_sto(folder / f"{stem}.sto", title, columns, data)


def write_run(result, folder: Path) -> None:
    """All files of one run into ``folder`` (which must exist)."""
    t = result.time[:, None]
    write_json(folder / "summary.json", result.summary)
    cols = ["time"] + [f"q_{c}" for c in L.COORDS] + [f"u_{c}" for c in L.COORDS]
    _both(folder, "coordinates", cols, np.hstack([t, result.q, result.u]), "fastbowl coordinates (m, rad)")
    names = list(JOINTS) + ["trunk"]
    _both(folder, "joint_angles", ["time"] + names,
          np.hstack([t] + [result.joint_angles[n][:, None] for n in names]),
          "fastbowl anatomical joint angles (rad, Felton 2014 convention)")
    _both(folder, "joint_torques", ["time"] + list(JOINTS),
          np.hstack([t] + [result.joint_torques[n][:, None] for n in JOINTS]),
          "fastbowl joint torques (Nm, generalised, q-positive)")
    gnames = [f"{foot}_{pt}" for _, foot, pt in L.CONTACTS] + ["front_total", "back_total"]
    gcols = ["time"] + [f"{g}_{ax}" for g in gnames for ax in ("x", "y")]
    _both(folder, "grf", gcols, np.hstack([t] + [result.grf[g] for g in gnames]),
          "fastbowl ground reaction forces (N)")
    pnames = list(result.points)
    pcols = ["time"] + [f"{p}_{ax}" for p in pnames for ax in ("x", "y")] + \
        [f"{p}_v{ax}" for p in pnames for ax in ("x", "y")]
    data = np.hstack([t] + [result.points[p] for p in pnames] + [result.velocities[p] for p in pnames])
    _both(folder, "points", pcols, data, "fastbowl point positions (m) and velocities (m/s)")
    enames = list(result.energy)
    _both(folder, "energy", ["time"] + enames + ["angular_momentum"],
          np.hstack([t] + [result.energy[e][:, None] for e in enames] + [result.angular_momentum[:, None]]),
          "fastbowl energies (J) and angular momentum about the COM (kg m2/s)")
