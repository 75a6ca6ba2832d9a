"""Recognise and read the output folders a report is made of.

A folder is recognised by its files: ``summary.json`` (``fastbowl simulate``), ``determine.json``
(``fastbowl determine``), ``match.json`` (``fastbowl match``) and ``study.json``
(``fastbowl optimise``; with a ``question`` key, ``fastbowl study``). A simulate folder must also hold the time series the figures are drawn
from. Everything is checked here, before anything is drawn or written, and a bad folder is an
``InputError`` naming the folder and the missing or broken file.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fastbowl.bowler import DRIVEN_IN_TORQUE_MODE, JOINTS
from fastbowl.errors import InputError

#: the primary file of each kind of output folder
KIND_FILES = {"determine": "determine.json", "match": "match.json", "study": "study.json",
              "simulate": "summary.json"}
#: the time series a simulate folder must hold (written by fastbowl.simulate.output.write_run)
SERIES_FILES = ("points.csv", "joint_angles.csv", "joint_torques.csv", "grf.csv")
#: figures the producing command may have drawn (--plot), shown when present, by file name
KNOWN_PNGS = {
    "filmstrip.png": "stick figures (cf. Figures 7.5, 8.5)",
    "joint_angles.png": "joint angles (cf. Figure 8.7)",
    "activations.png": "activation levels (cf. Figure 8.8)",
    "joint_torques.png": "joint torques (cf. Figure 8.9)",
    "ground_reaction.png": "ground reaction forces (cf. Figure 8.11)",
}


@dataclass
class RunSeries:
    """The time series of a simulate folder, shaped as ``fastbowl.report.figures`` expects.

    time (n,) s; points name -> (n, 2) m; joint_angles name -> (n,) rad; joint_torques
    name -> (n,) Nm; grf name -> (n, 2) N; activations is None (a run folder holds only their PNG).
    """

    time: np.ndarray
    points: dict
    joint_angles: dict
    joint_torques: dict
    grf: dict
    summary: dict
    mode: str
    release_time: float | None
    driven: tuple
    model: object
    activations: dict | None = None


@dataclass
class _Model:
    name: str


@dataclass
class OutputFolder:
    """One recognised folder: its kind, its primary JSON, and what else it holds."""

    path: Path
    kind: str
    data: dict
    summary: dict | None = None          # summary.json (simulate folders, or alongside another kind)
    series: RunSeries | None = None
    pngs: dict = field(default_factory=dict)   # file name -> Path, figures drawn by the command
    gif: Path | None = None
    bowler_toml: Path | None = None      # OUT/bowler.toml written by determine/match/optimise

    @property
    def label(self) -> str:
        return self.path.name or str(self.path)


def _read_json(folder: Path, name: str) -> dict:
    from fastbowl.schema import load_json

    return load_json(folder / name)


def _read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    from fastbowl.schema import read_csv

    cols = read_csv(path, required=("time",), increasing="time", min_rows=2)
    header = list(cols)
    if header[0] != "time":
        raise InputError(str(path), "time", "the first column must be 'time'")
    return header, np.column_stack([cols[h] for h in header])


def _pairs(path: Path, header: list[str], data: np.ndarray, sx: str = "_x", sy: str = "_y") -> dict:
    out = {}
    for i, h in enumerate(header):
        if h.endswith(sx) and (h[: -len(sx)] + sy) in header:
            out[h[: -len(sx)]] = np.column_stack([data[:, i], data[:, header.index(h[: -len(sx)] + sy)]])
    if not out:
        raise InputError(str(path), None, f"no *{sx}/*{sy} column pairs")
    return out


def _read_series(folder: Path, summary: dict) -> RunSeries:
    cols = {}
    for name in SERIES_FILES:
        cols[name] = _read_csv(folder / name)
    t = cols["points.csv"][1][:, 0]
    for name, (_, data) in cols.items():
        if data.shape[0] != t.size or not np.allclose(data[:, 0], t):
            raise InputError(str(folder / name), "time", "differs from points.csv's time column")
    h, d = cols["points.csv"]
    points = _pairs(folder / "points.csv", h, d)
    for need in ("ball", "hip_centre"):
        if need not in points:
            raise InputError(str(folder / "points.csv"), f"{need}_x", "missing column")
    h, d = cols["joint_angles.csv"]
    angles = {n: d[:, i] for i, n in enumerate(h) if i}
    h, d = cols["joint_torques.csv"]
    torques = {n: d[:, i] for i, n in enumerate(h) if i}
    h, d = cols["grf.csv"]
    grf = _pairs(folder / "grf.csv", h, d)
    for need in ("front_toe", "front_mtp", "front_heel", "front_total"):
        if need not in grf:
            raise InputError(str(folder / "grf.csv"), f"{need}_x", "missing column")
    mode = str(summary.get("mode"))
    rt = summary.get("release_time_s")
    return RunSeries(time=t, points=points, joint_angles=angles, joint_torques=torques, grf=grf,
                     summary=summary, mode=mode, release_time=float(rt) if rt is not None else None,
                     driven=tuple(JOINTS) if mode == "angle" else DRIVEN_IN_TORQUE_MODE,
                     model=_Model(str(summary.get("bowler", "bowler"))))


def read_folder(path: str | Path) -> OutputFolder:
    """Recognise and read one output folder; InputError if it is not one or is incomplete."""
    folder = Path(path)
    if not folder.is_dir():
        raise InputError(str(folder), None, "not a folder" if folder.exists() else "no such folder")
    kind = next((k for k, f in KIND_FILES.items() if (folder / f).is_file()), None)
    if kind is None:
        raise InputError(str(folder), None, "not a fastbowl output folder: it holds none of "
                         + ", ".join(KIND_FILES.values()))
    out = OutputFolder(path=folder, kind=kind, data=_read_json(folder, KIND_FILES[kind]))
    if kind == "study" and "question" in out.data:
        out.kind = "question"   # fastbowl study (section 10.3) writes study.json too
    if (folder / "summary.json").is_file():
        summary = out.data if kind == "simulate" else _read_json(folder, "summary.json")
        if "mode" not in summary:
            raise InputError(str(folder / "summary.json"), "mode",
                             "missing: not the summary of a fastbowl simulate run")
        for name in SERIES_FILES:
            if not (folder / name).is_file():
                raise InputError(str(folder), name, "missing: a simulate run folder holds "
                                 + ", ".join(SERIES_FILES) + " beside summary.json")
        out.summary = summary
        out.series = _read_series(folder, summary)
    out.pngs = {p.name: p for p in sorted(folder.glob("*.png"))}
    gif = folder / "delivery.gif"
    out.gif = gif if gif.is_file() else None
    bt = folder / "bowler.toml"
    out.bowler_toml = bt if bt.is_file() else None
    return out


def sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()
