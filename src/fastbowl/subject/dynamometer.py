"""Read and check isovelocity dynamometer data for the torque-surface fit (thesis section 6.2.1).

CSV columns: ``angle_rad`` (joint angle, thesis convention), ``velocity_rad_s`` (positive =
concentric for this action), ``torque_Nm`` (>= 0, passive and gravity torques already removed),
optional ``trial``. Optional crank-to-joint conversion (section 6.2.1.2): a linear fit to
goniometer pairs from the isometric trials, or a constant offset (the ankle).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fastbowl.errors import InputError

REQUIRED = ("angle_rad", "velocity_rad_s", "torque_Nm")
OPTIONAL = ("trial",)
#: |velocity| below this (rad/s) counts as isometric.
ISOMETRIC_TOLERANCE = 0.05
#: Beyond these the file is in the wrong units (degrees?) or not a human joint.
MAX_ANGLE_RAD = 2.0 * math.pi
MAX_SPEED_RAD_S = 60.0
MAX_TORQUE_NM = 5000.0
MIN_POINTS = 20


@dataclass
class DynamometerData:
    """Checked data: arrays of shape (n,) in rad, rad/s, Nm; trial labels; what was dropped."""

    angle: np.ndarray
    velocity: np.ndarray
    torque: np.ndarray
    trial: list[str]
    source: str
    dropped: list[str] = field(default_factory=list)

    @property
    def isometric(self) -> np.ndarray:
        return np.abs(self.velocity) < ISOMETRIC_TOLERANCE

    def peak_isometric(self) -> float:
        return float(self.torque[self.isometric].max())


def _float(cell: str) -> float | None:
    """A cell's value; None for an empty or NaN cell; raises ValueError for text."""
    cell = cell.strip()
    if cell == "" or cell.lower() in ("nan", "na", "n/a"):
        return None
    v = float(cell)
    return None if math.isnan(v) else v


def _lines(numbers: list[int]) -> str:
    shown = ", ".join(str(n) for n in numbers[:10])
    return shown + (f" and {len(numbers) - 10} more" if len(numbers) > 10 else "")


def read_dynamometer_csv(path: str | Path) -> DynamometerData:
    """Parse and check a dynamometer CSV (see the module docstring).

    Errors (InputError): missing file or column, a non-numeric cell, an infinite value, an
    implausible angle (> 2 pi: degrees?), speed (> 60 rad/s) or torque (> 5000 Nm), fewer than
    20 usable rows, or no isometric, concentric or eccentric data. Rows with an empty/NaN cell
    or a negative torque are dropped; ``dropped`` says which lines and why.
    """
    src = str(path)
    try:
        with open(path, newline="") as fh:
            rows = list(csv.reader(fh))
    except FileNotFoundError:
        raise InputError(src, None, "file not found") from None
    except UnicodeDecodeError:
        raise InputError(src, None, "not a text (CSV) file") from None
    if not rows:
        raise InputError(src, None, "empty file")
    header = [h.strip() for h in rows[0]]
    missing = [c for c in REQUIRED if c not in header]
    if missing:
        raise InputError(src, ", ".join(missing),
                         f"missing column(s); the header is {header!r}, expected "
                         f"{', '.join(REQUIRED)} (and optionally trial)")
    index = {c: header.index(c) for c in REQUIRED}
    t_index = header.index("trial") if "trial" in header else None
    dropped = []
    ignored = [h for h in header if h not in REQUIRED + OPTIONAL]
    if ignored:
        dropped.append(f"ignored column(s) {', '.join(ignored)}")
    data, trials, nan_lines, neg_lines = [], [], [], []
    for lineno, row in enumerate(rows[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue
        if len(row) < len(header):
            raise InputError(src, f"line {lineno}", f"{len(row)} values for {len(header)} columns "
                             "(a truncated or damaged row?)")
        values = []
        for col in REQUIRED:
            cell = row[index[col]]
            try:
                v = _float(cell)
            except ValueError:
                raise InputError(src, col, f"line {lineno}: {cell.strip()!r} is not a number") from None
            if v is not None and not math.isfinite(v):
                raise InputError(src, col, f"line {lineno}: {cell.strip()!r} is not finite")
            values.append(v)
        if any(v is None for v in values):
            nan_lines.append(lineno)
            continue
        angle, velocity, torque = values
        if not 0.0 <= angle <= MAX_ANGLE_RAD:
            raise InputError(src, "angle_rad", f"line {lineno}: {angle} is outside 0-2pi rad "
                             "(degrees given? joint angles use the thesis convention in rad)")
        if abs(velocity) > MAX_SPEED_RAD_S:
            raise InputError(src, "velocity_rad_s", f"line {lineno}: {velocity} rad/s is implausible "
                             f"(> {MAX_SPEED_RAD_S}; degrees/s given?)")
        if torque > MAX_TORQUE_NM:
            raise InputError(src, "torque_Nm", f"line {lineno}: {torque} Nm is implausible (> {MAX_TORQUE_NM})")
        if torque < 0:
            neg_lines.append(lineno)
            continue
        data.append(values)
        trials.append(row[t_index].strip() if t_index is not None else "")
    if nan_lines:
        dropped.append(f"{len(nan_lines)} row(s) with an empty or NaN cell (line {_lines(nan_lines)})")
    if neg_lines:
        dropped.append(f"{len(neg_lines)} row(s) with negative torque (line {_lines(neg_lines)})")
    if len(data) < MIN_POINTS:
        raise InputError(src, None, f"only {len(data)} usable rows; the nine-parameter fit needs at "
                         f"least {MIN_POINTS}" + (f" ({'; '.join(dropped)})" if dropped else ""))
    arr = np.array(data, dtype=float)
    out = DynamometerData(arr[:, 0], arr[:, 1], arr[:, 2], trials, src, dropped)
    check_coverage(out)
    return out


def check_coverage(d: DynamometerData) -> None:
    """The fit needs isometric, concentric and eccentric data (eqs 6.3-6.5 each need their range)."""
    iso = d.isometric
    for name, mask, rule in (("isometric", iso, f"|velocity_rad_s| < {ISOMETRIC_TOLERANCE}"),
                             ("concentric", (d.velocity > 0) & ~iso, "velocity_rad_s > 0"),
                             ("eccentric", (d.velocity < 0) & ~iso, "velocity_rad_s < 0")):
        if not mask.any():
            raise InputError(d.source, "velocity_rad_s",
                             f"no {name} data ({rule}); the fit needs isometric, concentric and "
                             "eccentric trials")
    if d.peak_isometric() <= 0:
        raise InputError(d.source, "torque_Nm", "the isometric torques are all zero")


@dataclass(frozen=True)
class CrankMap:
    """joint angle = slope * crank angle + offset (rad); joint speed = |slope| * crank speed."""

    slope: float
    offset: float
    source: str

    def apply(self, d: DynamometerData) -> DynamometerData:
        return DynamometerData(self.slope * d.angle + self.offset, abs(self.slope) * d.velocity,
                               d.torque, d.trial, d.source, d.dropped)


def crank_from_goniometer(path: str | Path) -> CrankMap:
    """Linear crank->joint map fitted to goniometer pairs (CSV: crank_angle_rad, joint_angle_rad)."""
    src = str(path)
    try:
        with open(path, newline="") as fh:
            rows = list(csv.reader(fh))
    except FileNotFoundError:
        raise InputError(src, None, "file not found") from None
    header = [h.strip() for h in rows[0]] if rows else []
    cols = ("crank_angle_rad", "joint_angle_rad")
    missing = [c for c in cols if c not in header]
    if missing:
        raise InputError(src, ", ".join(missing), f"missing column(s); the header is {header!r}")
    pairs = []
    for lineno, row in enumerate(rows[1:], start=2):
        if not any(c.strip() for c in row):
            continue
        try:
            pairs.append([float(row[header.index(c)]) for c in cols])
        except (ValueError, IndexError):
            raise InputError(src, None, f"line {lineno}: expected two numbers, got {row!r}") from None
    pairs = np.array(pairs, dtype=float)
    if len(pairs) < 2 or not np.isfinite(pairs).all() or np.ptp(pairs[:, 0]) == 0:
        raise InputError(src, None, "need at least two finite goniometer pairs at different crank angles")
    slope, offset = np.polyfit(pairs[:, 0], pairs[:, 1], 1)
    return CrankMap(float(slope), float(offset), f"linear goniometer fit to {len(pairs)} pairs from {Path(src).name}")


def crank_offset(offset_rad: float) -> CrankMap:
    """Crank angle = joint angle + offset (the thesis's ankle rule): joint = crank - offset."""
    return CrankMap(1.0, -offset_rad, f"crank angle = joint angle + {offset_rad} rad")
