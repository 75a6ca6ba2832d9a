"""Write a study's values into a copy of the bowler file, comments and sources kept.

The bowler file is edited as a TOML document (tomlkit round-trips comments, order and layout):
each parameter of the table is written to the key it came from, and the ``source`` of each
table that changed says how the new values were found. The result is validated by loading it
before it replaces anything (written to a temporary file in the target folder, then renamed).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import tomlkit

from fastbowl.bowler import Bowler, builtin_path, load_bowler
from fastbowl.errors import InputError
from fastbowl.io import mkstemp_beside
from fastbowl.model import layout as L
from fastbowl.muscles.layout import ACTIONS
from fastbowl.muscles.pack import PASSIVE_BLOCKS, PASSIVE_SCALARS
from fastbowl.simulate.simulator import ACT_COLUMNS, CONTACT_COLUMNS, IC_NAMES

_PASSIVE_KEYS = {idx: (name,) for name, idx in PASSIVE_SCALARS.items()}
for _blk, (_start, _keys) in PASSIVE_BLOCKS.items():
    for _j, _c in enumerate(_keys):
        _PASSIVE_KEYS[_start + _j] = (_blk, _c)


def bowler_file(bowler) -> Path:
    """The TOML file a bowler (name, path or Bowler) was read from."""
    if isinstance(bowler, Bowler):
        path = str(bowler.path).split(" + ")[0]
    else:
        path = str(bowler)
    p = Path(path)
    if p.suffix != ".toml" and not p.exists():
        p = builtin_path(path)
    if not p.exists():
        raise InputError(path, "bowler", "file not found")
    return p


def _table(doc, keys: tuple):
    t = doc
    for k in keys:
        t = t[k]
    return t


def _set(doc, keys: tuple, value, touched: dict):
    """Set doc[keys...] = value; remember which table changed."""
    *table, key = keys
    t = _table(doc, tuple(table))
    t[key] = value
    touched.setdefault(tuple(table), []).append(key)


def _trunk_function_values(doc, f: int, sh: np.ndarray):
    tf = doc["trunk_functions"][L.FUNC_SOURCES[f]]
    a = np.array([float(v) for v in tf["a"]])
    b = np.array([float(v) for v in tf["b"]])
    n = np.arange(1, a.size + 1)
    ph = n * float(tf["omega"]) * sh[0]
    c, s = np.cos(ph), np.sin(ph)
    return float(tf["a0"]) + sh[1], (a * c - b * s), (a * s + b * c)


def apply_values(doc, table, x, base_sim, trial=None) -> dict:
    """Write the values x of ``table`` (the common parameters, and ``trial``'s) into the TOML
    document ``doc`` of the simulator's bowler. Returns {table path: [keys]} of what changed."""
    touched: dict = {}
    kw = table.kwargs(x, base_sim, trial)
    ini = doc["initial"]
    rule = str(doc["release"].get("rule", "shoulder_angle"))
    sel = table.for_trial(trial)
    used = {table.parameters[i].argument for i in sel}
    for arg in used:
        v = kw[arg]
        if arg == "contact":
            for (r, c) in {idx for i in sel for idx in table.parameters[i].indices
                           if table.parameters[i].argument == arg}:
                _, foot, pt = L.CONTACTS[r]
                _set(doc, ("contact", foot, pt, CONTACT_COLUMNS[c]), float(v[r, c]), touched)
        elif arg == "wobbling":
            for (r, c) in {idx for i in sel for idx in table.parameters[i].indices
                           if table.parameters[i].argument == arg}:
                key = ("stiffness", "damping")[c]
                _set(doc, ("wobbling", L.SPRINGS[r][2], key), float(v[r, c]), touched)
        elif arg == "ball_distance":
            _set(doc, ("ball", "distance_from_wrist"), float(v), touched)
        elif arg == "release":
            key = "landing_distance" if rule == "landing_distance" else "shoulder_angle"
            _set(doc, ("release", key), float(v), touched)
        elif arg == "activations":
            for r in range(v.shape[0]):
                for c in range(v.shape[1]):
                    _set(doc, ("torque", "activations", ACTIONS[r], ACT_COLUMNS[c]),
                         float(v[r, c]), touched)
        elif arg == "strength":
            for r, s in enumerate(v):
                if s == 1.0:
                    continue
                if ACTIONS[r] == "bowling_shoulder_extension":
                    t = doc["torque"]["bowling_shoulder"]
                    _set(doc, ("torque", "bowling_shoulder", "max_torque"),
                         float(t["max_torque"]) * float(s), touched)
                    continue
                g = doc["torque"]["generators"][ACTIONS[r]]
                for k in ("T0", "Tmax"):
                    if k in g:
                        _set(doc, ("torque", "generators", ACTIONS[r], k), float(g[k]) * float(s),
                             touched)
        elif arg == "passive":
            for idx in {idx for i in sel for idx in table.parameters[i].indices
                        if table.parameters[i].argument == arg}:
                _set(doc, ("torque", "passive") + _PASSIVE_KEYS[idx[0]], float(v[idx]), touched)
        elif arg == "initial":
            off = v
            cv = [float(c) for c in ini["com_velocity"]]
            if off[0] or off[1]:
                _set(doc, ("initial", "com_velocity"), [cv[0] + float(off[0]), cv[1] + float(off[1])],
                     touched)
            for k, key in ((2, "trunk_angle"), (3, "trunk_angular_velocity")):
                if off[k]:
                    _set(doc, ("initial", key), float(ini[key]) + float(off[k]), touched)
            for k in range(4, len(IC_NAMES), 2):
                joint = IC_NAMES[k][: -len("_angle")]
                sign = L.ANATOMICAL_TO_Q[joint][0]
                for d, key in ((off[k], "angle"), (off[k + 1], "velocity")):
                    if d:
                        j = ini["joints"][joint]
                        _set(doc, ("initial", "joints", joint, key), float(j[key]) + sign * float(d),
                             touched)
        elif arg == "trunk_shift":
            for f in range(v.shape[0]):
                if not (v[f, 0] or v[f, 1]):
                    continue
                a0, a, b = _trunk_function_values(doc, f, v[f])
                name = L.FUNC_SOURCES[f]
                _set(doc, ("trunk_functions", name, "a0"), float(a0), touched)
                _set(doc, ("trunk_functions", name, "a"), [float(c) for c in a], touched)
                _set(doc, ("trunk_functions", name, "b"), [float(c) for c in b], touched)
    return touched


def write_bowler(bowler, table, x, base_sim, out_path, how: str, trial=None,
                 anchors: dict | None = None) -> Path:
    """Write the bowler with the values x of ``table`` to ``out_path``; ``how`` (e.g.
    "fastbowl determine, sa seed 1, 20000 evaluations, score 5.2 %") goes into each changed
    table's source. The written file is loaded and validated before it is moved into place."""
    src = bowler_file(bowler)
    doc = tomlkit.parse(src.read_text())
    touched = apply_values(doc, table, x, base_sim, trial)
    if anchors is not None:
        _write_anchors(doc, anchors, how)
    for path, keys in touched.items():
        t = _table(doc, path)
        if "source" in t:  # (inline tables of coefficients carry no source of their own)
            note = f"{how} ({', '.join(sorted(set(keys)))})"
            t["source"] = f"{note}; before: {t['source']}"
    out_path = Path(out_path)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = mkstemp_beside(out_path, suffix=".toml")
    with os.fdopen(fd, "w") as fh:
        fh.write(tomlkit.dumps(doc))
    try:
        load_bowler(tmp)
    except InputError:
        os.unlink(tmp)
        raise
    os.replace(tmp, out_path)
    return out_path



def _write_anchors(doc, anchors: dict, how: str) -> None:
    """Set the file's ``[anchors] values`` (matching's bounds, docs/match.md); a table the file
    already has keeps its source and reasoning."""
    old = doc.get("anchors")
    t = tomlkit.table()
    t["source"] = (str(old["source"]) if old is not None and "source" in old else
                   f"the bowler's values before its first match ({how.split(' (')[0]})")
    if old is not None and "reasoning" in old:
        t["reasoning"] = old["reasoning"]
    vals = tomlkit.table()
    for k in sorted(anchors):
        vals[k] = float(anchors[k])
    t["values"] = vals
    doc["anchors"] = t
