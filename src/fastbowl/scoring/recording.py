"""What a simulation is scored against: a recorded delivery, or published target figures.

:class:`Recording` is read from a ``fastbowl process`` folder (docs/performance-format.md) and
keeps only the front foot contact phase, FFC -> recorded release, on the recording's own samples.
:class:`Targets` is read from a TOML file of published figures; each key feeds one component
(:data:`TARGET_KEYS`), and only those components enter the score.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fastbowl.bowler import TORQUE_JOINTS
from fastbowl.errors import InputError
from fastbowl.performance.folder import read_folder
from fastbowl.scoring.timebase import in_window


@dataclass(frozen=True)
class Recording:
    """A recorded delivery, FFC -> release, in SI units (times s from FFC, angles rad, N, m/s).

    grf_time (m,) and grf (m, 2) [horizontal, vertical]: the filtered front-foot force at the
    analog samples; angle_time (k,), trunk (k,) (q3) and joint_angles (the nine torque-driven
    joints, anatomical) at the marker frames; com_velocity_release, ball_velocity_release (2,);
    contact_time (FFC -> release, S5); peak_vertical_force (FFC -> release, S1's divisor);
    performance: the whole performance.json.
    """

    source: str
    bowler: str | None
    grf_time: np.ndarray
    grf: np.ndarray
    angle_time: np.ndarray
    trunk: np.ndarray
    joint_angles: dict[str, np.ndarray]
    com_velocity_release: np.ndarray
    ball_velocity_release: np.ndarray
    contact_time: float
    peak_vertical_force: float
    performance: dict[str, Any] = field(repr=False)

    @classmethod
    def from_folder(cls, path: str | Path) -> "Recording":
        return read_recording(path)


def _perf_key(perf: dict, src: str, key: str, n: int | None = None, positive: bool = False):
    if key not in perf or perf[key] is None:
        raise InputError(src, key, "missing")
    try:
        v = np.asarray(perf[key], dtype=float)
    except (TypeError, ValueError):
        raise InputError(src, key, f"not a number: {perf[key]!r}") from None
    if (v.shape != ((n,) if n else ())) or not np.all(np.isfinite(v)):
        raise InputError(src, key, f"expected {'a finite number' if not n else f'{n} finite numbers'}, got {perf[key]!r}")
    if positive and np.any(v <= 0):
        raise InputError(src, key, f"must be positive, got {perf[key]!r}")
    return v if n else float(v)


def read_recording(path: str | Path) -> Recording:
    """The :class:`Recording` of a performance folder (InputError naming the file and key)."""
    d = read_folder(path)
    perf = d["performance"]
    src = str(Path(path) / "performance.json")
    t_rel = _perf_key(perf, src, "contact_time_s", positive=True)
    peak = _perf_key(perf, src, "peak_grf_N", 2)[1]
    if peak <= 0:
        raise InputError(src, "peak_grf_N", f"peak vertical force {peak} N: no contact FFC -> release")
    v_com = _perf_key(perf, src, "com_velocity_release_mps", 2)
    v_ball = _perf_key(perf, src, "ball_release_velocity_mps", 2)
    g = d["grf"]
    a = d["angles"]
    for table, cols, name in ((g, ("time", "fx", "fy"), "grf.csv"),
                              (a, ("time", "trunk") + TORQUE_JOINTS, "angles.csv")):
        for c in cols:
            if c not in table:
                raise InputError(str(Path(path) / name), c, "missing column")
    gm = in_window(g["time"], t_rel)
    am = in_window(a["time"], t_rel)
    for mask, name in ((gm, "grf.csv"), (am, "angles.csv")):
        if mask.sum() < 2:
            raise InputError(str(Path(path) / name), "time", f"fewer than 2 samples between FFC and "
                             f"release ({t_rel:.4f} s)")
    return Recording(
        source=str(path), bowler=(perf.get("source") or {}).get("bowler"),
        grf_time=g["time"][gm], grf=np.column_stack([g["fx"][gm], g["fy"][gm]]),
        angle_time=a["time"][am], trunk=a["trunk"][am],
        joint_angles={j: a[j][am] for j in TORQUE_JOINTS},
        com_velocity_release=v_com, ball_velocity_release=v_ball, contact_time=t_rel,
        peak_vertical_force=float(peak), performance=perf)


#: target key -> (kind of value, the component it feeds). Vectors are [vx, vy] in model axes.
TARGET_KEYS = {
    "ball_release_velocity_mps": ("vector", "S4_ball_percent"),
    "ball_release_speed_mps": ("positive", "S4_ball_percent"),
    "landing_distance_m": ("positive", "S4_ball_percent"),
    "com_velocity_release_mps": ("vector", "S2_com_percent"),
    "contact_time_s": ("positive", "S5_time_percent"),
    "trunk_angle_release_deg": ("number", "S3_trunk_deg"),
}
#: keys describing the file, not targets
TARGET_META = ("name", "description", "source")
_UNITS = {"mps": "m/s", "m": "m", "s": "s", "deg": "deg"}
#: what a ball speed also given with the velocity may differ from the velocity's magnitude (rounding)
SPEED_CONSISTENCY = 0.01


@dataclass(frozen=True)
class Targets:
    """Published figures of a delivery (SI, trunk angle in deg as the key says); None = not given.

    ball_velocity (2,) or ball_speed (+ optional landing_distance: the release direction is then
    the flatter trajectory from the simulated release point that lands there,
    :func:`fastbowl.scoring.ballistics.velocity_for_landing`); com_velocity (2,); contact_time;
    trunk_angle_deg (q3 at release). sources: key -> where the figure comes from, if the file says.
    """

    source: str
    ball_velocity: np.ndarray | None = None
    ball_speed: float | None = None
    landing_distance: float | None = None
    com_velocity: np.ndarray | None = None
    contact_time: float | None = None
    trunk_angle_deg: float | None = None
    name: str | None = None
    sources: dict[str, str] = field(default_factory=dict)

    @property
    def components(self) -> tuple[str, ...]:
        """The component keys these targets define (S1 and S6 never: they need time series)."""
        out = []
        if self.com_velocity is not None:
            out.append("S2_com_percent")
        if self.trunk_angle_deg is not None:
            out.append("S3_trunk_deg")
        if self.ball_velocity is not None or self.ball_speed is not None:
            out.append("S4_ball_percent")
        if self.contact_time is not None:
            out.append("S5_time_percent")
        return tuple(out)

    @classmethod
    def from_file(cls, path: str | Path) -> "Targets":
        return read_targets(path)


def _unit_hint(key: str) -> str | None:
    """For a key that is a known quantity with another unit suffix: the reason to give."""
    for known in TARGET_KEYS:
        stem, unit = known.rsplit("_", 1)
        if key.startswith(stem + "_") and key != known:
            return (f"unit {key[len(stem) + 1:]!r} not accepted: give {known} "
                    f"(in {_UNITS[unit]})")
    return None


def _target_value(src: str, key: str, raw, kind: str):
    if isinstance(raw, dict):
        extra = set(raw) - {"value", "source"}
        if "value" not in raw or extra:
            raise InputError(src, key, "a table needs 'value' (and optionally 'source'), "
                             f"got keys {sorted(raw)}")
        raw = raw["value"]
    if kind == "vector":
        ok = (isinstance(raw, list) and len(raw) == 2
              and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in raw))
        if not ok or not all(math.isfinite(x) for x in raw):
            raise InputError(src, key, f"expected [vx, vy] (two numbers), got {raw!r}")
        if math.hypot(*raw) == 0:
            raise InputError(src, key, "a zero velocity cannot be a reference (S2/S4 divide by its speed)")
        return np.array(raw, dtype=float)
    if not isinstance(raw, (int, float)) or isinstance(raw, bool) or not math.isfinite(raw):
        raise InputError(src, key, f"expected a number, got {raw!r}")
    if kind == "positive" and raw <= 0:
        raise InputError(src, key, f"must be positive, got {raw!r}")
    return float(raw)


def read_targets(path: str | Path) -> Targets:
    """A :class:`Targets` from a TOML file; unknown keys, other units, bad values -> InputError."""
    src = str(path)
    from fastbowl.schema import load_toml

    data = load_toml(path)
    vals: dict[str, Any] = {}
    sources = {}
    for key, raw in data.items():
        if key in TARGET_META:
            if not isinstance(raw, str):
                raise InputError(src, key, f"expected a string, got {raw!r}")
            continue
        if key not in TARGET_KEYS:
            raise InputError(src, key, _unit_hint(key) or "unknown key (known: "
                             + ", ".join(TARGET_KEYS) + "; and " + ", ".join(TARGET_META) + ")")
        vals[key] = _target_value(src, key, raw, TARGET_KEYS[key][0])
        if isinstance(raw, dict) and "source" in raw:
            sources[key] = str(raw["source"])
    if not vals:
        raise InputError(src, None, "no targets (give at least one of " + ", ".join(TARGET_KEYS) + ")")
    vel, speed, land = (vals.get(k) for k in ("ball_release_velocity_mps", "ball_release_speed_mps",
                                              "landing_distance_m"))
    if land is not None and vel is not None:
        raise InputError(src, "landing_distance_m", "give the landing distance with "
                         "ball_release_speed_mps, not with ball_release_velocity_mps (the velocity "
                         "already fixes the direction)")
    if land is not None and speed is None:
        raise InputError(src, "landing_distance_m", "needs ball_release_speed_mps (the distance "
                         "fixes the release direction of a given speed)")
    if vel is not None and speed is not None:
        if abs(math.hypot(*vel) - speed) > SPEED_CONSISTENCY * speed:
            raise InputError(src, "ball_release_speed_mps", f"{speed} m/s disagrees with "
                             f"|ball_release_velocity_mps| = {math.hypot(*vel):.3f} m/s")
        speed = None  # the velocity is the target; the speed only confirmed it
    return Targets(source=src, ball_velocity=vel, ball_speed=speed, landing_distance=land,
                   com_velocity=vals.get("com_velocity_release_mps"),
                   contact_time=vals.get("contact_time_s"),
                   trunk_angle_deg=vals.get("trunk_angle_release_deg"),
                   name=data.get("name"), sources=sources)
