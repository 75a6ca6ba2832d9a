"""``fastbowl sec-stiffness``: series elastic stiffness from muscle architecture (eqs 6.6-6.9)."""

from __future__ import annotations

import argparse


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "sec-stiffness",
        help="SEC stiffness per joint action from muscle architecture (thesis eqs 6.6-6.9, Appendix 6)",
        description="k_SEC = sum_i T_iso share_i / (0.05 L_SEC,i / d_i), the share by d PCSA cos(a); "
                    "L_SEC = L_t + L_m - L_f cos(a) scaled to the bowler's height. Default muscle "
                    "table: the thesis's Appendix 6 (shipped). T_iso (peak isometric torque, Nm) per "
                    "action from --t-iso, from a fit-strength JSON (T0 * a(0)), or, with "
                    "--thesis-t-iso, from the thesis's Tables 6.3/6.5 fits.")
    p.add_argument("--muscles", metavar="FILE.toml",
                   help="muscle-architecture table (format of fastbowl/subject/data/felton2014_muscles.toml)")
    p.add_argument("--height", type=float, required=True, metavar="M", help="bowler's standing height (m)")
    p.add_argument("--t-iso", action="append", default=[], metavar="ACTION=NM",
                   help="peak isometric torque of an action, e.g. knee_extension=384 (repeatable)")
    p.add_argument("--fit", action="append", default=[], metavar="ACTION=FIT.json",
                   help="take T_iso = T0 * a(0) from a fit-strength result (repeatable)")
    p.add_argument("--thesis-t-iso", action="store_true",
                   help="fill missing T_iso from the thesis's fits (T0 * a(0), Tables 6.3/6.5)")
    p.add_argument("--actions", metavar="A,B,...", help="only these actions (default: all in the table)")
    p.add_argument("--out", required=True, metavar="FILE.json")
    p.set_defaults(func=run)


def _pairs(items, flag):
    from fastbowl.errors import InputError

    out = {}
    for item in items:
        if "=" not in item:
            raise InputError(flag, None, f"expected ACTION=VALUE, got {item!r}")
        k, v = item.split("=", 1)
        out[k.strip()] = v.strip()
    return out


def thesis_t_iso() -> dict[str, tuple[float, str]]:
    """T_iso = T0 * a(0) of the thesis's generator fits, per measured action."""
    from fastbowl.bowler import load_bowler
    from fastbowl.subject.actions import GENERATORS_OF
    from fastbowl.subject.torque_surface import isometric_peak

    gens = load_bowler("felton2014")["torque"]["generators"]
    out = {}
    for action, names in GENERATORS_OF.items():
        g = gens[names[0]]
        out[action] = (isometric_peak(g["T0"], g["a_min"], g["m"], g["omega_1"]),
                       f"thesis fit T0*a(0) ({names[0]}, Tables 6.3/6.5)")
    return out


def run(args: argparse.Namespace) -> int:
    import json
    import math

    from fastbowl.errors import InputError
    from fastbowl.io import atomic_write_text
    from fastbowl.subject.sec import action_stiffness, load_architecture
    from fastbowl.subject.torque_surface import isometric_peak

    if not (math.isfinite(args.height) and 0.5 <= args.height <= 2.6):
        raise InputError("--height", None, f"{args.height} m is implausible (expected 0.5-2.6 m)")
    arch = load_architecture(args.muscles)
    known = arch.actions()
    actions = [a.strip() for a in args.actions.split(",")] if args.actions else known
    for a in actions:
        if a not in known:
            raise InputError(args.muscles or "--actions", a, f"no muscles for this action; the table has {', '.join(known)}")
    t_iso: dict[str, tuple[float, str]] = {}
    for action, text in _pairs(args.t_iso, "--t-iso").items():
        try:
            t_iso[action] = (float(text), "given (--t-iso)")
        except ValueError:
            raise InputError("--t-iso", action, f"{text!r} is not a number") from None
    for action, path in _pairs(args.fit, "--fit").items():
        try:
            f = json.loads(open(path).read())
            t_iso[action] = (isometric_peak(f["T0"], f["a_min"], f["m"], f["omega_1"]),
                             f"T0*a(0) of the fit {path}")
        except FileNotFoundError:
            raise InputError(path, None, "file not found") from None
        except (ValueError, KeyError, TypeError) as exc:
            raise InputError(path, None, f"not a fit-strength JSON ({exc})") from None
    if args.thesis_t_iso:
        for action, value in thesis_t_iso().items():
            t_iso.setdefault(action, value)
    for action in t_iso:
        if action not in known:
            raise InputError("--t-iso/--fit", action, f"unknown action; the table has {', '.join(known)}")
    result = {"height_m": args.height, "muscles": args.muscles or "fastbowl built-in: Felton (2014) Appendix 6",
              "sec_strain": 0.05, "actions": {}}
    for action in actions:
        if action not in t_iso:
            raise InputError("--t-iso", action, "no peak isometric torque given (use --t-iso, --fit "
                             "or --thesis-t-iso)")
        value, source = t_iso[action]
        if not (math.isfinite(value) and value > 0):
            raise InputError("--t-iso", action, f"must be a positive number of Nm, got {value}")
        s = action_stiffness(arch, action, value, args.height)
        result["actions"][action] = {
            "k_sec_nm_rad": s.k_sec_nm_rad, "t_iso_nm": value, "t_iso_source": source,
            "muscles": [{"name": m.name, "lsec_m": m.lsec_m, "moment_arm_m": m.moment_arm_m,
                         "share": m.share, "dtheta_rad": m.dtheta_rad, "k_nm_rad": m.k_nm_rad}
                        for m in s.muscles]}
    atomic_write_text(args.out, json.dumps(result, indent=2) + "\n")
    for action, r in result["actions"].items():
        print(f"{action:20s} k_SEC {r['k_sec_nm_rad']:8.1f} Nm/rad  (T_iso {r['t_iso_nm']:.1f} Nm, {r['t_iso_source']})")
    print(f"wrote {args.out}")
    return 0
