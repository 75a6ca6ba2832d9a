"""Assemble a complete bowler file from this bowler's measurements and the thesis's values.

Inputs: the inertia fragment of ``fastbowl inertia`` ([segments], [wobbling], handedness), any
number of ``fastbowl fit-strength`` results (per joint action), a ``fastbowl sec-stiffness``
result, and a base bowler (default: the built-in thesis bowler) for everything a lab did not
measure: contact springs, ball, trunk functions, drivers, initial state, release, activations and
passive torques. Every table taken from the base keeps its data and gets a ``source`` saying it
was copied, not measured (docs/bowler-format.md).
"""

from __future__ import annotations

import copy
import math
from pathlib import Path

from fastbowl.errors import InputError
from fastbowl.schema import load_toml
from fastbowl.subject.actions import generators_for

FIT_KEYS = ("T0", "Tmax", "omega_max", "omega_c", "a_min", "m", "omega_1", "k2", "theta_opt")
COPIED_TABLES = ("gravity", "contact", "ball", "trunk_functions", "drivers", "initial", "release")


def load_base(name_or_path: str) -> tuple[dict, str]:
    """The base bowler's raw tables and a label; a built-in name or a path."""
    from fastbowl.bowler import builtin_path

    path = Path(name_or_path)
    if not path.suffix:
        path = builtin_path(name_or_path)
        if not path.exists():
            raise InputError("--base", None, f"no built-in bowler {name_or_path!r}")
    data = load_toml(path)
    label = f"built-in bowler {name_or_path}" if not Path(name_or_path).suffix else str(path)
    if "torque" not in data:
        # the thesis's [torque] section: the built-in bowler's own
        data["torque"] = load_toml(builtin_path("felton2014"))["torque"]
    from fastbowl.bowler import validate

    validate(data, str(path))   # the base is a whole bowler: the bowler file's own checks
    return data, label


def read_fit(path: str | Path) -> dict:
    """A fit-strength JSON, checked: the nine parameters as finite numbers."""
    src = str(path)
    from fastbowl.schema import load_json

    fit = load_json(path, kind="fit-strength JSON")
    for key in FIT_KEYS:
        v = fit.get(key) if isinstance(fit, dict) else None
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise InputError(src, key, f"missing or not a finite number ({v!r}); is this a fit-strength result?")
    return fit


def _mark_copied(table, note: str) -> None:
    """Prefix every ``source`` in a (nested) table with ``note``."""
    if isinstance(table, dict):
        if "source" in table:
            table["source"] = f"{note}: {table['source']}"
        for v in table.values():
            if isinstance(v, dict):
                _mark_copied(v, note)


def assemble_bowler(base: dict, base_label: str, name: str, inertia: dict | None = None,
                    inertia_label: str = "", fits: dict | None = None, sec: dict | None = None,
                    sec_label: str = "") -> dict:
    """The complete bowler (raw tables). ``fits``: {action or generator: (fit dict, label)};
    ``sec``: a sec-stiffness result (its ``actions`` map)."""
    out = copy.deepcopy(base)
    copied = f"copied from the {base_label} (not measured for this bowler)"
    for key in COPIED_TABLES:
        if key in out:
            _mark_copied(out[key], copied)
    measured = []
    if inertia is not None:
        out["segments"] = copy.deepcopy(inertia["segments"])
        out["wobbling"] = copy.deepcopy(inertia["wobbling"])
        measured.append(f"segments and wobbling masses from {inertia_label}")
    else:
        _mark_copied(out["segments"], copied)
        _mark_copied(out["wobbling"], copied)
    torque = out["torque"]
    gens = torque["generators"]
    fitted, stiff = set(), set()
    for action, (fit, label) in (fits or {}).items():
        try:
            targets = generators_for(action)
        except KeyError:
            raise InputError("--fit", action, "unknown joint action or generator") from None
        for g in targets:
            row = gens[g]
            for key in FIT_KEYS:
                row[key] = float(fit[key])
            sym = "" if g.endswith(action) and len(targets) == 1 else f" (bilateral symmetry: the measured {action})"
            row["source"] = (f"fitted by fastbowl fit-strength: {label}{sym}, seed {fit.get('seed')}, "
                             f"WRMS {fit.get('wrms_percent_of_tmax', float('nan')):.1f}% of Tmax; theta_opt in "
                             "the angle the dynamometer CSV used (must be the generator's own angle, "
                             "docs/torque-model.md section 2)")
            fitted.add(g)
    for action, res in ((sec or {}).get("actions") or {}).items():
        try:
            targets = generators_for(action)
        except KeyError:
            raise InputError(sec_label or "--sec", action, "unknown joint action") from None
        for g in targets:
            gens[g]["sec_stiffness"] = float(res["k_sec_nm_rad"])
            gens[g]["source"] = (gens[g]["source"] + f"; sec_stiffness from fastbowl sec-stiffness "
                                 f"{sec_label} (T_iso {res['t_iso_nm']:.1f} Nm, {res['t_iso_source']})")
            stiff.add(g)
    for g, row in gens.items():
        if g not in fitted and g not in stiff:
            row["source"] = f"{copied}: {row['source']}"
        elif g not in fitted:
            row["source"] = f"torque-surface parameters {copied}: {row['source']}"
        elif g not in stiff:
            row["source"] += f"; sec_stiffness {copied}"
    for key in ("bowling_shoulder", "activations", "passive"):
        if key in torque:
            _mark_copied(torque[key], copied)
    if "source" in torque:
        torque["source"] = f"assembled by fastbowl build-bowler; base: {torque['source']}"
    if fitted:
        measured.append(f"torque generators fitted: {', '.join(sorted(fitted))}")
    if stiff:
        measured.append(f"SEC stiffness from architecture: {', '.join(sorted(stiff))}")
    meta = out.setdefault("meta", {})
    meta["name"] = name
    if inertia is not None:
        meta["bowling_arm"] = inertia["meta"].get("bowling_arm", meta.get("bowling_arm", "right"))
        meta["front_leg"] = inertia["meta"].get("front_leg", meta.get("front_leg", "left"))
        meta["description"] = inertia["meta"].get("description", "")
    meta["format_version"] = 1
    meta["source"] = ("fastbowl build-bowler. Measured: " + ("; ".join(measured) or "nothing")
                      + f". Everything else {copied}.")
    return out


def check_bowler(data: dict, source: str) -> None:
    """Run the simulator's loader checks and the torque-model packer on the assembled tables."""
    from fastbowl.bowler import validate

    validate(data, source)
    try:
        from fastbowl.muscles.pack import pack_generators
    except ImportError:  # the torque model is optional for this check
        return
    pack_generators(data["torque"], source)
