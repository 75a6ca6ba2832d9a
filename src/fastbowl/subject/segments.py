"""The inertia pipeline: measurements -> the 14 planar segments and 5 wobbling masses of a bowler file.

Steps (thesis section 6.1): Yeadon (1990) solids from the measurements (``yeadon_bridge``); sum them
into the model's segments (foot and toes apart, front forearm+hand together, trunk and head apart);
scale every mass and inertia by measured mass / model mass (uniform density ratio, so COMs stay);
split shanks, thighs and trunk into rigid and wobbling elements (``wobbling``); join the rigid trunk
and the head (``trunk_head``). The result is a dict in the layout of docs/bowler-format.md.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from fastbowl.subject.trunk_head import combine_trunk_head
from fastbowl.subject.wobbling import Body, split_segment
from fastbowl.subject.yeadon_bridge import YeadonBody, yeadon_body

SEGMENT_NAMES = ("front_toes", "front_foot", "front_shank", "front_thigh", "trunk_head",
                 "front_upper_arm", "front_forearm_hand", "bowling_upper_arm", "bowling_forearm",
                 "bowling_hand", "back_thigh", "back_shank", "back_foot", "back_toes")
WOBBLING_NAMES = ("front_shank", "front_thigh", "trunk", "back_thigh", "back_shank")

#: Foot triangle of the thesis (Appendix 12): MTP->heel / MTP->ankle and the angle between them.
#: yeadon does not locate the heel, so these shape the triangle around the measured MTP->ankle.
THESIS_FOOT = {"front": {"mtp_heel_over_mtp_ankle": 0.212 / 0.142, "triangle_angle": 0.628},
               "back": {"mtp_heel_over_mtp_ankle": 0.211 / 0.139, "triangle_angle": 0.628}}

#: Wobbling-mass spring constants of the thesis (Appendix 8, found by matching performances, not
#: measured): stiffness N/m^3 (cubic law), damping N s/m.
THESIS_WOBBLING_SPRINGS = {"shank": (1821.0, 1387.0), "thigh": (1645.0, 675.0), "trunk": (3227.0, 1000.0)}


@dataclass(frozen=True)
class InertiaOptions:
    """bowling_arm / front_leg: 'right' | 'left'. mass_kg: measured mass (None = Yeadon's own)."""

    body_fat_percent: float
    body_fat_source: str
    mass_kg: float | None = None
    bowling_arm: str = "right"
    front_leg: str = "left"


def _scaled(b: Body, ratio: float) -> Body:
    return replace(b, mass=b.mass * ratio, inertia=b.inertia * ratio)


def model_mass(body: YeadonBody) -> float:
    """Sum of the parts used (kg); differs from ``yeadon.Human.mass`` by its right-arm defect."""
    total = sum(b.mass for b in body.torso.values())
    for side in (body.left, body.right):
        total += sum(b.mass for b in side.leg.values())
        total += sum(side.arm[k].mass for k in ("upper_arm", "forearm", "hand"))
    return total


def _r(x: float) -> float:
    return float(f"{x:.6g}")


def _plain(b: Body, source: str) -> dict:
    return {"mass": _r(b.mass), "length": _r(b.length), "com": _r(b.com),
            "inertia": _r(b.inertia), "source": source}


def _foot(b: Body, which: str, source: str) -> dict:
    import math

    shape = THESIS_FOOT[which]
    angle = shape["triangle_angle"]
    s = b.length - b.com  # COM distance from the MTP along MTP->ankle (yeadon's foot axis)
    return {"mass": _r(b.mass), "length": _r(b.length), "com": _r(b.com),
            "mtp_heel": _r(shape["mtp_heel_over_mtp_ankle"] * b.length),
            "triangle_angle": angle,
            "com_along_heel": _r(s * math.cos(angle)), "com_normal": _r(s * math.sin(angle)),
            "inertia": _r(b.inertia),
            "source": source + "; com on the MTP->ankle line (yeadon's foot axis); mtp_heel and "
                      "triangle_angle are STAND-INS: the thesis foot triangle (Appendix 12) "
                      "scaled to the measured MTP->ankle length (yeadon does not locate the heel)"}


def inertia_fragment(values_m: dict[str, float], options: InertiaOptions, source: str) -> dict:
    """The ``[meta]``, ``[segments]`` and ``[wobbling]`` tables for measurements in metres."""
    body = yeadon_body(values_m)
    yeadon_mass = model_mass(body)
    mass = options.mass_kg if options.mass_kg is not None else yeadon_mass
    ratio = mass / yeadon_mass
    bowl = body.right if options.bowling_arm == "right" else body.left
    front_arm = body.left if options.bowling_arm == "right" else body.right
    front = body.left if options.front_leg == "left" else body.right
    back = body.right if options.front_leg == "left" else body.left
    fat = options.body_fat_percent
    if options.mass_kg is None:
        scaled = (f"Yeadon (1990) model of {source} (Dempster densities), NOT scaled: no measured "
                  f"mass given, model mass {yeadon_mass:.2f} kg")
    else:
        scaled = (f"Yeadon (1990) model of {source} (Dempster densities), scaled by measured/model "
                  f"mass {mass:.2f} / {yeadon_mass:.2f} kg")
    split_src = f"{scaled}; rigid element of Appendix 4 (body fat {fat:.2f}%, {options.body_fat_source})"
    wob_src = split_src.replace("rigid element", "wobbling element")
    segs: dict[str, dict] = {}
    wob: dict[str, dict] = {}
    for leg_name, leg in (("front", front), ("back", back)):
        parts = {k: _scaled(v, ratio) for k, v in leg.leg.items()}
        segs[f"{leg_name}_toes"] = _plain(parts["toes"], scaled + "; com from the MTP")
        segs[f"{leg_name}_foot"] = _foot(parts["foot"], leg_name, scaled)
        for part, kind in (("shank", "shank"), ("thigh", "thigh")):
            sp = split_segment(parts[part], kind, fat)
            segs[f"{leg_name}_{part}"] = _plain(sp.rigid, split_src + f"; cylinder radius {sp.rigid_radius:.4f} m")
            k, c = THESIS_WOBBLING_SPRINGS[kind]
            w = _plain(sp.wobbling, wob_src)
            del w["length"]  # the format gives limb wobbling masses no length of their own
            wob[f"{leg_name}_{part}"] = dict(w, stiffness=k, damping=c)
    trunk = _scaled(body.torso["trunk"], ratio)
    head = _scaled(body.torso["head"], ratio)
    sp = split_segment(trunk, "trunk", fat)
    th = combine_trunk_head(sp.rigid, head)
    segs["trunk_head"] = _plain(th, split_src + "; rigid trunk (hip centre -> acromion) + head-neck "
                                "(Appendix 5); length = hip centre -> top of head, com from the hip centre")
    k, c = THESIS_WOBBLING_SPRINGS["trunk"]
    w = _plain(sp.wobbling, wob_src + "; com from the hip centre; length = hip centre -> shoulder "
               "joint centre level (yeadon Ls4L)")
    w["length"] = _r(values_m["Ls4L"])
    wob["trunk"] = dict(w, stiffness=k, damping=c)
    segs["front_upper_arm"] = _plain(_scaled(front_arm.arm["upper_arm"], ratio), scaled)
    segs["front_forearm_hand"] = _plain(_scaled(front_arm.arm["forearm_hand"], ratio),
                                        scaled + "; forearm + hand, elbow -> fingertips")
    segs["bowling_upper_arm"] = _plain(_scaled(bowl.arm["upper_arm"], ratio), scaled)
    segs["bowling_forearm"] = _plain(_scaled(bowl.arm["forearm"], ratio), scaled)
    segs["bowling_hand"] = _plain(_scaled(bowl.arm["hand"], ratio), scaled + "; wrist -> fingertips")
    spring_note = ("stiffness and damping are the thesis's matched values (Appendix 8), not measured: "
                   "replace with your own parameter determination")
    for w in wob.values():
        w["source"] += "; " + spring_note
    meta = {"name": source, "description": f"inertia from {source}; body mass {mass:.2f} kg; "
            f"body fat {fat:.2f}% ({options.body_fat_source})", "format_version": 1,
            "bowling_arm": options.bowling_arm, "front_leg": options.front_leg}
    return {"meta": meta,
            "segments": {n: segs[n] for n in SEGMENT_NAMES},
            "wobbling": {n: wob[n] for n in WOBBLING_NAMES}}


def fragment_mass(fragment: dict) -> float:
    """Total mass of a fragment's segments and wobbling masses (kg)."""
    return sum(s["mass"] for s in fragment["segments"].values()) + \
        sum(w["mass"] for w in fragment["wobbling"].values())
