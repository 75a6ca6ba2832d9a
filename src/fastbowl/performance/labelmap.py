"""Model points from C3D labels: a documented, user-overridable label map.

A label map is TOML with one ``[points]`` table. Each model point names a list of
alternatives, tried in order; an alternative is either one label (a joint centre as exported by
BodyBuilder/Nexus, or a single marker) or a list of labels whose mean is the joint centre (the
midpoint of a medial/lateral marker pair, thesis section 5.5.2)::

    [points]
    front_knee = ["LKJC", ["LKNE", "LKNM"]]

Placeholders are filled from the bowler's sides: ``{F}`` front leg, ``{B}`` back leg, ``{W}``
bowling arm, ``{N}`` non-bowling (front) arm, each "L" or "R". A user map replaces the default
entry by entry (points it does not name keep the default). Labels match exactly, or after a
``Subject:`` prefix (Vicon Nexus) is removed, case-insensitively.
"""

from __future__ import annotations

import numpy as np

from fastbowl.errors import InputError
from fastbowl.schema import load_toml, table, unknown_keys

#: The points fastbowl needs, in model order (conventions.md §1, §3).
POINTS = (
    "front_toe", "front_mtp", "front_heel", "front_ankle", "front_knee", "front_hip",
    "back_hip", "back_knee", "back_ankle", "back_heel", "back_mtp", "back_toe",
    "front_shoulder", "front_elbow", "front_hand",
    "bowling_shoulder", "bowling_elbow", "bowling_wrist", "bowling_hand_end",
    "head_top", "ball",
)

#: The default map: joint-centre labels first (fastbowl synth and BodyBuilder-style exports),
#: then marker pairs whose midpoint is the joint centre.
DEFAULT_MAP: dict[str, list] = {
    "front_toe": ["{F}TOE", "{F}TOETIP"],
    "front_mtp": ["{F}MTP", ["{F}MT1", "{F}MT5"], ["{F}FM1", "{F}FM5"]],
    "front_heel": ["{F}HEE", "{F}HEEL", "{F}FCC"],
    "front_ankle": ["{F}AJC", ["{F}ANK", "{F}MMA"], ["{F}FAL", "{F}TAM"]],
    "front_knee": ["{F}KJC", ["{F}KNE", "{F}KNM"], ["{F}FLE", "{F}FME"]],
    "front_hip": ["{F}HJC"],
    "back_hip": ["{B}HJC"],
    "back_knee": ["{B}KJC", ["{B}KNE", "{B}KNM"], ["{B}FLE", "{B}FME"]],
    "back_ankle": ["{B}AJC", ["{B}ANK", "{B}MMA"], ["{B}FAL", "{B}TAM"]],
    "back_heel": ["{B}HEE", "{B}HEEL", "{B}FCC"],
    "back_mtp": ["{B}MTP", ["{B}MT1", "{B}MT5"], ["{B}FM1", "{B}FM5"]],
    "back_toe": ["{B}TOE", "{B}TOETIP"],
    "front_shoulder": ["{N}SJC", ["{N}SHOA", "{N}SHOP"]],
    "front_elbow": ["{N}EJC", ["{N}ELB", "{N}ELBM"], ["{N}HLE", "{N}HME"]],
    "front_hand": ["{N}HND", "{N}FIN"],
    "bowling_shoulder": ["{W}SJC", ["{W}SHOA", "{W}SHOP"]],
    "bowling_elbow": ["{W}EJC", ["{W}ELB", "{W}ELBM"], ["{W}HLE", "{W}HME"]],
    "bowling_wrist": ["{W}WJC", ["{W}WRA", "{W}WRB"], ["{W}RSP", "{W}USP"]],
    "bowling_hand_end": ["{W}HND", "{W}FIN"],
    "head_top": ["HEADTOP", "VERTEX", "HEAD_TOP"],
    "ball": ["BALL", "Ball"],
}


def sides(front_leg: str = "left", bowling_arm: str = "right") -> dict[str, str]:
    """Placeholder values for a bowler: {F}, {B}, {W}, {N} → "L" or "R"."""
    f = "L" if front_leg == "left" else "R"
    w = "R" if bowling_arm == "right" else "L"
    return {"F": f, "B": "R" if f == "L" else "L", "W": w, "N": "L" if w == "R" else "R"}


def load_map(path: str | None) -> dict[str, list]:
    """The default map, with the entries of the TOML file at ``path`` (if any) replacing it."""
    out = {k: list(v) for k, v in DEFAULT_MAP.items()}
    if path is None:
        return out
    doc = load_toml(path)
    unknown_keys(doc, {"points"}, str(path), "", "table")
    pts = table(doc, "points", str(path))   # a map given must map something
    unknown_keys(pts, POINTS, str(path), "points", "point")
    for name, alts in pts.items():
        if isinstance(alts, str):
            alts = [alts]
        if not isinstance(alts, list) or not alts or not all(
                isinstance(a, str) or (isinstance(a, list) and a and all(isinstance(b, str) for b in a))
                for a in alts):
            raise InputError(str(path), f"points.{name}",
                             "must be a label or a list of labels / lists of labels")
        out[name] = alts
    return out


def _norm(label: str) -> str:
    return label.split(":")[-1].strip().upper()


def resolve_points(labels: list[str], points: np.ndarray, label_map: dict[str, list],
                   side: dict[str, str], src: str, needed=POINTS) -> tuple[dict[str, np.ndarray], dict[str, str]]:
    """Joint-centre trajectories for the ``needed`` model points.

    Args:
        labels: marker labels of the file.
        points: (n_frames, n_markers, 3) positions (m).
        label_map: point name → alternatives (see module docstring).
        side: placeholder values from :func:`sides`.
        src: file name for error messages.

    Returns:
        (positions, used): positions[name] is (n_frames, 3) in m (NaN where a marker is missing);
        used[name] is the label or "mean(A, B)" that supplied it.

    Raises InputError naming the point and the labels tried when no alternative is complete.
    """
    index = {}
    for i, lab in enumerate(labels):
        index.setdefault(_norm(lab), i)
    pos, used = {}, {}
    for name in needed:
        tried = []
        for alt in label_map[name]:
            group = [alt] if isinstance(alt, str) else list(alt)
            group = [g.format(**side) for g in group]
            tried.append(group[0] if len(group) == 1 else "+".join(group))
            idx = [index.get(_norm(g)) for g in group]
            if all(i is not None for i in idx):
                pos[name] = np.mean(points[:, idx, :], axis=1)
                used[name] = group[0] if len(group) == 1 else f"mean({', '.join(group)})"
                break
        else:
            raise InputError(src, f"marker for {name}",
                             f"none of the labels {tried} is in the file (use --markers MAP.toml to map it)")
    return pos, used
