"""Load and validate a bowler file (docs/bowler-format.md).

``load_bowler("felton2014")`` loads a built-in bowler; any other argument is a path. Every
problem is an :class:`~fastbowl.errors.InputError` naming the file, the key and the reason.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from fastbowl.errors import InputError

RIGID_SEGMENTS = (
    "front_toes", "front_foot", "front_shank", "front_thigh", "trunk_head", "front_upper_arm",
    "front_forearm_hand", "bowling_upper_arm", "bowling_forearm", "bowling_hand", "back_thigh",
    "back_shank", "back_foot", "back_toes",
)
FEET = ("front_foot", "back_foot")
WOBBLING = ("front_shank", "front_thigh", "trunk", "back_thigh", "back_shank")
CONTACT_POINTS = ("toe", "mtp", "heel")
TRUNK_FUNCTIONS = (
    "pelvis_orientation", "shoulder_orientation", "pelvis_length", "shoulder_length",
    "trunk_head_length", "hip_shoulder_length",
)
#: The 13 joints, in the order of the simulator's joint coordinates (q21..q29, then AXM, AML, ALK, AGF).
JOINTS = (
    "front_mtp", "front_ankle", "front_knee", "front_hip", "back_hip", "front_shoulder",
    "bowling_wrist", "bowling_elbow", "bowling_shoulder", "back_mtp", "back_ankle", "back_knee",
    "front_elbow",
)
TORQUE_JOINTS = JOINTS[:9]
DRIVEN_IN_TORQUE_MODE = JOINTS[9:]

_META = {"name", "description", "format_version", "bowling_arm", "front_leg", "source"}
_SEG = {"mass", "length", "com", "inertia", "source", "stand_in", "reasoning"}
_FOOT_NUMBERS = {"mass", "length", "inertia", "mtp_heel", "triangle_angle", "com_along_heel", "com_normal"}
_FOOT = _SEG | _FOOT_NUMBERS | {"thesis_value"}
_WOB = {"mass", "com", "inertia", "stiffness", "damping", "source", "length", "stand_in", "reasoning"}
_CONTACT = {"natural_length", "vertical_stiffness", "vertical_damping", "horizontal_stiffness",
            "horizontal_damping", "source", "stand_in", "reasoning", "thesis_value"}
_BALL = {"mass", "distance_from_wrist", "stiffness", "damping", "source", "stand_in", "reasoning"}
_TF = {"a0", "a", "b", "omega", "rmse", "r2", "source", "stand_in", "reasoning", "n_samples", "trials",
       "calibrated_release_value", "calibration"}
_DRV = {"time", "angle", "start_velocity", "start_acceleration", "used_in", "source", "stand_in",
        "reasoning"}
_INIT = {"front_toe", "com_velocity", "trunk_angle", "trunk_angular_velocity", "source", "joints"}
_INIT_J = {"angle", "velocity", "source"}
_REL = {"shoulder_angle", "max_time", "rule", "landing_distance", "ground_height", "source",
        "stand_in", "reasoning"}
RELEASE_RULES = ("shoulder_angle", "landing_distance")
_TOP = {"meta", "gravity", "segments", "wobbling", "contact", "ball", "trunk_functions", "drivers",
        "reference_trunk",
        "initial", "release", "torque"}


@dataclass
class Bowler:
    """A validated bowler file: ``data`` is the parsed TOML, ``path`` where it came from."""

    data: dict[str, Any]
    path: str
    name: str = field(default="")

    def __getitem__(self, key: str) -> Any:
        return self.data[key]

    def get(self, key: str, default: Any = None) -> Any:
        return self.data.get(key, default)


def builtin_path(name: str) -> Path:
    return Path(str(resources.files("fastbowl.bowlers").joinpath(f"{name}.toml")))


def load_bowler(name_or_path: str | Path) -> Bowler:
    """Load a built-in bowler by name (``felton2014``) or a bowler file by path, and validate it."""
    p = Path(name_or_path)
    if not p.suffix and not p.exists():
        p = builtin_path(str(name_or_path))
        if not p.exists():
            raise InputError(str(name_or_path), None, "no such bowler file or built-in bowler "
                             "(built-in: felton2014)")
    if not p.exists():
        raise InputError(str(p), None, "file not found")
    try:
        with open(p, "rb") as fh:
            data = tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(str(p), None, f"not valid TOML: {exc}") from None
    validate(data, str(p))
    return Bowler(data=data, path=str(p), name=data.get("meta", {}).get("name", p.stem))


def _unknown(tab: dict, allowed: set, src: str, where: str) -> None:
    for k in tab:
        if k not in allowed:
            raise InputError(src, f"{where}.{k}" if where else k, "unknown key")


def _num(tab: dict, key: str, src: str, where: str, *, positive=False, nonneg=False,
         required=True) -> float | None:
    if key not in tab:
        if required:
            raise InputError(src, f"{where}.{key}", "missing")
        return None
    v = tab[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise InputError(src, f"{where}.{key}", f"must be a number, got {v!r}")
    v = float(v)
    if not math.isfinite(v):
        raise InputError(src, f"{where}.{key}", "must be finite")
    if positive and v <= 0:
        raise InputError(src, f"{where}.{key}", f"must be positive, got {v}")
    if nonneg and v < 0:
        raise InputError(src, f"{where}.{key}", f"must not be negative, got {v}")
    return v


def _table(data: dict, key: str, src: str, where: str | None = None) -> dict:
    where = where or key
    if key not in data:
        raise InputError(src, where, "missing table")
    t = data[key]
    if not isinstance(t, dict):
        raise InputError(src, where, "must be a table")
    return t


def _named_tables(tab: dict, names: tuple, src: str, where: str, required=True) -> None:
    for k in tab:
        if k not in names:
            raise InputError(src, f"{where}.{k}", f"unknown name (expected one of: {', '.join(names)})")
    if required:
        for n in names:
            if n not in tab:
                raise InputError(src, f"{where}.{n}", "missing table")


def _vector(tab: dict, key: str, n: int, src: str, where: str) -> list[float]:
    v = tab.get(key)
    if not isinstance(v, list) or len(v) != n:
        raise InputError(src, f"{where}.{key}", f"must be a list of {n} numbers")
    for i, x in enumerate(v):
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(float(x)):
            raise InputError(src, f"{where}.{key}[{i}]", f"must be a finite number, got {x!r}")
    return [float(x) for x in v]


def validate(data: dict, src: str) -> None:
    """Check structure, names and values; raise InputError on the first problem."""
    _unknown(data, _TOP, src, "")
    _unknown(_table(data, "meta", src), _META, src, "meta")
    g = _table(data, "gravity", src)
    _unknown(g, {"g", "source"}, src, "gravity")
    _num(g, "g", src, "gravity")

    segs = _table(data, "segments", src)
    _named_tables(segs, RIGID_SEGMENTS, src, "segments")
    for name in RIGID_SEGMENTS:
        t = segs[name]
        w = f"segments.{name}"
        _unknown(t, _FOOT if name in FEET else _SEG, src, w)
        _num(t, "mass", src, w, positive=True)
        length = _num(t, "length", src, w, positive=True)
        _num(t, "inertia", src, w, positive=True)
        if name in FEET:
            for k in ("mtp_heel", "triangle_angle", "com_along_heel"):
                _num(t, k, src, w, positive=True)
            _num(t, "com_normal", src, w)
            # optional printed values of keys the file reads otherwise (with the table's reasoning)
            if "thesis_value" in t:
                tv = _table(t, "thesis_value", src, w)
                _unknown(tv, _FOOT_NUMBERS, src, f"{w}.thesis_value")
                for k in tv:
                    _num(tv, k, src, f"{w}.thesis_value")
        else:
            com = _num(t, "com", src, w, nonneg=True)
            if com > length:
                raise InputError(src, f"{w}.com", f"COM {com} m lies beyond the segment length {length} m")

    wob = _table(data, "wobbling", src)
    _named_tables(wob, WOBBLING, src, "wobbling")
    for name in WOBBLING:
        t = wob[name]
        w = f"wobbling.{name}"
        _unknown(t, _WOB, src, w)
        _num(t, "mass", src, w, positive=True)
        _num(t, "com", src, w, nonneg=True)
        _num(t, "inertia", src, w, positive=True)
        _num(t, "stiffness", src, w, nonneg=True)
        _num(t, "damping", src, w, nonneg=True)
        if name == "trunk":
            _num(t, "length", src, w, positive=True)

    con = _table(data, "contact", src)
    _named_tables(con, ("front", "back"), src, "contact")
    for foot in ("front", "back"):
        ft = con[foot]
        _named_tables(ft, CONTACT_POINTS, src, f"contact.{foot}")
        for pt in CONTACT_POINTS:
            t = ft[pt]
            w = f"contact.{foot}.{pt}"
            _unknown(t, _CONTACT, src, w)
            _num(t, "natural_length", src, w, nonneg=True)
            for k in ("vertical_stiffness", "vertical_damping", "horizontal_stiffness", "horizontal_damping"):
                _num(t, k, src, w, nonneg=True)

    ball = _table(data, "ball", src)
    _unknown(ball, _BALL, src, "ball")
    _num(ball, "mass", src, "ball", positive=True)
    d = _num(ball, "distance_from_wrist", src, "ball", nonneg=True)
    if d > segs["bowling_hand"]["length"]:
        raise InputError(src, "ball.distance_from_wrist", "lies beyond the end of the bowling hand")
    _num(ball, "stiffness", src, "ball", nonneg=True)
    _num(ball, "damping", src, "ball", nonneg=True)

    tf = _table(data, "trunk_functions", src)
    _named_tables(tf, TRUNK_FUNCTIONS, src, "trunk_functions")
    for name in TRUNK_FUNCTIONS:
        t = tf[name]
        w = f"trunk_functions.{name}"
        _unknown(t, _TF, src, w)
        _num(t, "a0", src, w)
        _num(t, "omega", src, w, positive=True)
        a, b = t.get("a"), t.get("b")
        if not isinstance(a, list) or not isinstance(b, list) or len(a) != len(b) or not a:
            raise InputError(src, w, "a and b must be non-empty lists of the same length")
        _vector(t, "a", len(a), src, w)
        _vector(t, "b", len(b), src, w)

    drv = data.get("drivers", {})
    _named_tables(drv, JOINTS, src, "drivers", required=False)
    for name in DRIVEN_IN_TORQUE_MODE:
        if name not in drv:
            raise InputError(src, f"drivers.{name}", "missing table (angle-driven in both modes)")
    tables = list(drv.items())
    if "reference_trunk" in data:
        tables.append(("reference_trunk", _table(data, "reference_trunk", src)))
    for name, t in tables:
        w = name if name == "reference_trunk" else f"drivers.{name}"
        _unknown(t, _DRV - {"used_in"} if name == "reference_trunk" else _DRV, src, w)
        tt = t.get("time")
        if not isinstance(tt, list) or len(tt) < 2:
            raise InputError(src, f"{w}.time", "must be a list of at least 2 times")
        times = _vector(t, "time", len(tt), src, w)
        _vector(t, "angle", len(tt), src, w)
        for k in ("start_velocity", "start_acceleration"):
            if k in t:
                _num(t, k, src, w)
        if ("start_acceleration" in t) != ("start_velocity" in t):
            raise InputError(src, w, "start_velocity and start_acceleration go together")
        if "start_velocity" in t and len(tt) < 6:
            raise InputError(src, f"{w}.time", "a start_velocity needs at least 6 knots (quintic)")
        if any(b <= a for a, b in zip(times, times[1:])):
            raise InputError(src, f"{w}.time", "must be strictly increasing")
        if t.get("used_in", "angle and torque") not in ("angle", "angle and torque"):
            raise InputError(src, f"{w}.used_in", 'must be "angle" or "angle and torque"')

    ini = _table(data, "initial", src)
    _unknown(ini, _INIT, src, "initial")
    _vector(ini, "front_toe", 2, src, "initial")
    _vector(ini, "com_velocity", 2, src, "initial")
    _num(ini, "trunk_angle", src, "initial")
    _num(ini, "trunk_angular_velocity", src, "initial")
    joints = ini.get("joints", {})
    _named_tables(joints, TORQUE_JOINTS, src, "initial.joints", required=False)
    for name, t in joints.items():
        w = f"initial.joints.{name}"
        _unknown(t, _INIT_J, src, w)
        _num(t, "angle", src, w)
        _num(t, "velocity", src, w)

    rel = _table(data, "release", src)
    _unknown(rel, _REL, src, "release")
    _num(rel, "shoulder_angle", src, "release")
    _num(rel, "max_time", src, "release", positive=True)
    rule = rel.get("rule", "shoulder_angle")
    if rule not in RELEASE_RULES:
        raise InputError(src, "release.rule", f"must be one of {', '.join(RELEASE_RULES)}, got {rule!r}")
    if rule == "landing_distance":
        _num(rel, "landing_distance", src, "release", positive=True)
    if "ground_height" in rel:
        _num(rel, "ground_height", src, "release")
