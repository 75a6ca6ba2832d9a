"""Load and validate a bowler file (docs/bowler-format.md).

``load_bowler("felton2014")`` loads a built-in bowler; any other argument is a path. Every
problem is an :class:`~fastbowl.errors.InputError` naming the file, the key and the reason.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fastbowl.bowlers import builtin_path
from fastbowl.errors import InputError
from fastbowl.model import layout as L
from fastbowl.schema import choice, load_toml, named_tables, number, table, unknown_keys, vector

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
#: The 13 joints (q21..q29, then AXM, AML, ALK, AGF): the order lives in fastbowl.model.layout.
JOINTS = L.JOINTS
TORQUE_JOINTS = L.TORQUE_JOINTS
DRIVEN_IN_TORQUE_MODE = L.DRIVEN_IN_TORQUE_MODE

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
_TORQUE = {"generators", "bowling_shoulder", "activations", "passive",
           "differential_activation_velocity"}
#: [torque] differential_activation_velocity: where the differential activation a(omega) of eq 6.5
#: is evaluated (default first: the CC velocity, the thesis's reading; or the joint's velocity)
DIFFERENTIAL_ACTIVATION_VELOCITIES = ("contractile", "joint")
#: [torque.passive] front_mtp_model: the thesis's stiff MTP spring (default) or the joint held at
#: its initial angle (the spring's limit)
FRONT_MTP_MODELS = ("spring", "locked")
_TOP = {"meta", "gravity", "segments", "wobbling", "contact", "ball", "trunk_functions", "drivers",
        "reference_trunk",
        "initial", "release", "torque", "anchors"}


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
    data = load_toml(p)
    validate(data, str(p))
    return Bowler(data=data, path=str(p), name=data.get("meta", {}).get("name", p.stem))


def validate(data: dict, src: str) -> None:
    """Check structure, names and values; raise InputError on the first problem."""
    unknown_keys(data, _TOP, src, "")
    meta = table(data, "meta", src)
    unknown_keys(meta, _META, src, "meta")
    if "format_version" in meta and (isinstance(meta["format_version"], bool)
                                     or meta["format_version"] != 1):
        raise InputError(src, "meta.format_version",
                         f"must be 1 (the format this fastbowl reads), got {meta['format_version']!r}")
    g = table(data, "gravity", src)
    unknown_keys(g, {"g", "source"}, src, "gravity")
    number(g, "g", src, "gravity")

    segs = table(data, "segments", src)
    named_tables(segs, RIGID_SEGMENTS, src, "segments")
    for name in RIGID_SEGMENTS:
        t = segs[name]
        w = f"segments.{name}"
        unknown_keys(t, _FOOT if name in FEET else _SEG, src, w)
        number(t, "mass", src, w, positive=True)
        length = number(t, "length", src, w, positive=True)
        number(t, "inertia", src, w, positive=True)
        if name in FEET:
            for k in ("mtp_heel", "triangle_angle", "com_along_heel"):
                number(t, k, src, w, positive=True)
            number(t, "com_normal", src, w)
            number(t, "com", src, w, nonneg=True, required=False)
            # optional printed values of keys the file reads otherwise (with the table's reasoning)
            if "thesis_value" in t:
                tv = table(t, "thesis_value", src, w)
                unknown_keys(tv, _FOOT_NUMBERS, src, f"{w}.thesis_value")
                for k in tv:
                    number(tv, k, src, f"{w}.thesis_value")
        else:
            com = number(t, "com", src, w, nonneg=True)
            if com > length:
                raise InputError(src, f"{w}.com", f"COM {com} m lies beyond the segment length {length} m")

    wob = table(data, "wobbling", src)
    named_tables(wob, WOBBLING, src, "wobbling")
    for name in WOBBLING:
        t = wob[name]
        w = f"wobbling.{name}"
        unknown_keys(t, _WOB, src, w)
        number(t, "mass", src, w, positive=True)
        number(t, "com", src, w, nonneg=True)
        number(t, "inertia", src, w, positive=True)
        number(t, "stiffness", src, w, nonneg=True)
        number(t, "damping", src, w, nonneg=True)
        if name == "trunk":
            number(t, "length", src, w, positive=True)

    con = table(data, "contact", src)
    named_tables(con, ("front", "back"), src, "contact")
    for foot in ("front", "back"):
        ft = con[foot]
        named_tables(ft, CONTACT_POINTS, src, f"contact.{foot}")
        for pt in CONTACT_POINTS:
            t = ft[pt]
            w = f"contact.{foot}.{pt}"
            unknown_keys(t, _CONTACT, src, w)
            number(t, "natural_length", src, w, nonneg=True)
            for k in ("vertical_stiffness", "vertical_damping", "horizontal_stiffness", "horizontal_damping"):
                number(t, k, src, w, nonneg=True)

    ball = table(data, "ball", src)
    unknown_keys(ball, _BALL, src, "ball")
    number(ball, "mass", src, "ball", positive=True)
    d = number(ball, "distance_from_wrist", src, "ball", nonneg=True)
    if d > segs["bowling_hand"]["length"]:
        raise InputError(src, "ball.distance_from_wrist", "lies beyond the end of the bowling hand")
    number(ball, "stiffness", src, "ball", nonneg=True)
    number(ball, "damping", src, "ball", nonneg=True)

    tf = table(data, "trunk_functions", src)
    named_tables(tf, TRUNK_FUNCTIONS, src, "trunk_functions")
    for name in TRUNK_FUNCTIONS:
        t = tf[name]
        w = f"trunk_functions.{name}"
        unknown_keys(t, _TF, src, w)
        number(t, "a0", src, w)
        number(t, "omega", src, w, positive=True)
        a, b = t.get("a"), t.get("b")
        if not isinstance(a, list) or not isinstance(b, list) or len(a) != len(b) or not a:
            raise InputError(src, w, "a and b must be non-empty lists of the same length")
        vector(t, "a", len(a), src, w)
        vector(t, "b", len(b), src, w)

    drv = data.get("drivers", {})
    named_tables(drv, JOINTS, src, "drivers", required=False)
    for name in DRIVEN_IN_TORQUE_MODE:
        if name not in drv:
            raise InputError(src, f"drivers.{name}", "missing table (angle-driven in both modes)")
    tables = list(drv.items())
    if "reference_trunk" in data:
        tables.append(("reference_trunk", table(data, "reference_trunk", src)))
    for name, t in tables:
        w = name if name == "reference_trunk" else f"drivers.{name}"
        unknown_keys(t, _DRV - {"used_in"} if name == "reference_trunk" else _DRV, src, w)
        tt = t.get("time")
        if not isinstance(tt, list) or len(tt) < 2:
            raise InputError(src, f"{w}.time", "must be a list of at least 2 times")
        times = vector(t, "time", len(tt), src, w)
        vector(t, "angle", len(tt), src, w)
        for k in ("start_velocity", "start_acceleration"):
            if k in t:
                number(t, k, src, w)
        if ("start_acceleration" in t) != ("start_velocity" in t):
            raise InputError(src, w, "start_velocity and start_acceleration go together")
        if "start_velocity" in t and len(tt) < 6:
            raise InputError(src, f"{w}.time", "a start_velocity needs at least 6 knots (quintic)")
        if any(b <= a for a, b in zip(times, times[1:])):
            raise InputError(src, f"{w}.time", "must be strictly increasing")
        if t.get("used_in", "angle and torque") not in ("angle", "angle and torque"):
            raise InputError(src, f"{w}.used_in", 'must be "angle" or "angle and torque"')

    ini = table(data, "initial", src)
    unknown_keys(ini, _INIT, src, "initial")
    vector(ini, "front_toe", 2, src, "initial")
    vector(ini, "com_velocity", 2, src, "initial")
    number(ini, "trunk_angle", src, "initial")
    number(ini, "trunk_angular_velocity", src, "initial")
    joints = ini.get("joints", {})
    named_tables(joints, TORQUE_JOINTS, src, "initial.joints", required=False)
    for name, t in joints.items():
        w = f"initial.joints.{name}"
        unknown_keys(t, _INIT_J, src, w)
        number(t, "angle", src, w)
        number(t, "velocity", src, w)

    rel = table(data, "release", src)
    unknown_keys(rel, _REL, src, "release")
    number(rel, "shoulder_angle", src, "release")
    number(rel, "max_time", src, "release", positive=True)
    rule = choice(rel, "rule", RELEASE_RULES, src, "release", default=RELEASE_RULES[0])
    if rule == "landing_distance":
        number(rel, "landing_distance", src, "release", positive=True)
    number(rel, "ground_height", src, "release", required=False)

    if "torque" in data:
        validate_torque(table(data, "torque", src), src)
    if "anchors" in data:
        validate_anchors(table(data, "anchors", src), src)


def validate_anchors(tab: dict, src: str) -> None:
    """[anchors]: the printed or determined values matching's bounds are anchored to
    (docs/match.md); ``values`` maps a matching parameter name to a finite number (the names are
    checked by fastbowl.studies.matching)."""
    unknown_keys(tab, {"source", "reasoning", "values"}, src, "anchors")
    vals = table(tab, "values", src, "anchors") if "values" in tab else {}
    for k in vals:
        number(vals, k, src, "anchors.values")


def validate_torque(tab: dict, src: str) -> None:
    """The ``[torque]`` table (docs/torque-model.md): its option names, and every generator,
    activation and passive parameter through the packers the simulator uses
    (fastbowl.muscles.pack). The activation bounds of Table 8.1 are checked when a run starts
    (a run may allow profiles outside them)."""
    from fastbowl.muscles.pack import pack_activations, pack_generators, pack_passive

    unknown_keys(tab, _TORQUE, src, "torque")
    choice(tab, "differential_activation_velocity", DIFFERENTIAL_ACTIVATION_VELOCITIES, src,
           "torque", default=DIFFERENTIAL_ACTIVATION_VELOCITIES[0])
    choice(table(tab, "passive", src, "torque"), "front_mtp_model", FRONT_MTP_MODELS, src,
           "torque.passive", default=FRONT_MTP_MODELS[0])
    pack_generators(tab, src)
    pack_activations(tab, src, allow_out_of_bounds=True)
    pack_passive(tab, src)
