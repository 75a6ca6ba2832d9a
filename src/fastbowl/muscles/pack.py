"""Build the packed arrays of the muscle kernels from a bowler file's ``[torque]`` section.

Schema (SI units; docs/torque-model.md has the full description):

- ``[torque.generators.<action>]`` for each of the 12 SEC generators (layout.GENERATORS):
  T0 (Nm), Tmax (Nm), omega_max, omega_c (rad/s), a_min (-), m, omega_1 (rad/s), k2 (1/rad^2),
  theta_opt (rad, in the generator's own angle), sec_stiffness (Nm/rad), source; optional
  k_ecc (-, default 4.3), omega_cc_min / omega_cc_max (rad/s, default -/+ omega_max),
  theta_offset (rad, default from fastbowl.muscles.layout.GEN_OFFSET), stand_in, reasoning.
- ``[torque.bowling_shoulder]``: max_torque (Nm, 71), source.
- ``[torque.activations.<action>]`` for the 13 actions (layout.ACTIONS): a0, a1, ts1, tr1, a2, ts2,
  tr2 (ts2 = delay after ramp 1, s), source.
- ``[torque.passive]``: front_mtp_stiffness (Nm/rad), front_mtp_rest_q21 (rad, optional, default 0),
  bowling_elbow_k_es (Nm/rad), bowling_elbow_k_ed (Nm s/rad), bowling_elbow_p1 (Nm),
  bowling_elbow_p2 (1/rad), bowling_elbow_p3 (rad), bowling_elbow_natural_angle (rad),
  front_ankle_neutral (rad, ABCF with phi_A = 0), riener_edrich_ankle / _knee / _hip (inline tables
  of the published degree-based coefficients), source.

Every problem raises :class:`~fastbowl.errors.InputError` naming the file, the key and the reason.
"""

from __future__ import annotations

import numpy as np

from fastbowl.errors import InputError
from fastbowl.muscles.activation import ACT_NCOL, COLUMNS, check_activation_bounds
from fastbowl.muscles.layout import ACTIONS, BOWLING_SHOULDER, GEN_OFFSET, GENERATORS
from fastbowl.muscles.passive import (
    ANK_NEUTRAL, ANKLE_KEYS, EL_KD, EL_KS, EL_NAT, EL_P1, EL_P2, EL_P3, HIP_KEYS, KNEE_KEYS, MTP_K,
    MTP_Q0, PAS_N, RE_ANKLE, RE_HIP, RE_KNEE,
)
from fastbowl.muscles.torque_surface import GEN_NCOL, K_ECC, T0, pack_surface_row
from fastbowl.schema import DOC_KEYS as _DOC
from fastbowl.schema import number, unknown_keys
from fastbowl.schema import table as _table

GEN_REQUIRED = ("T0", "Tmax", "omega_max", "omega_c", "a_min", "m", "omega_1", "k2", "theta_opt",
                "sec_stiffness")
GEN_OPTIONAL = ("k_ecc", "omega_cc_min", "omega_cc_max", "theta_offset")
PASSIVE_SCALARS = {
    "front_mtp_stiffness": MTP_K, "bowling_elbow_k_es": EL_KS, "bowling_elbow_k_ed": EL_KD,
    "bowling_elbow_p1": EL_P1, "bowling_elbow_p2": EL_P2, "bowling_elbow_p3": EL_P3,
    "bowling_elbow_natural_angle": EL_NAT, "front_ankle_neutral": ANK_NEUTRAL,
}
PASSIVE_BLOCKS = {"riener_edrich_ankle": (RE_ANKLE, ANKLE_KEYS),
                  "riener_edrich_knee": (RE_KNEE, KNEE_KEYS),
                  "riener_edrich_hip": (RE_HIP, HIP_KEYS)}


def pack_generators(table: dict, source: str | None = None) -> np.ndarray:
    """``gen`` float64[13, GEN_NCOL] from the ``[torque]`` table (rows: layout.ACTIONS)."""
    gens = _table(table, "generators", source, "torque")
    unknown_keys(gens, set(GENERATORS), source, "torque.generators", "generator (joint action)")
    gen = np.zeros((len(ACTIONS), GEN_NCOL))
    for i, action in enumerate(GENERATORS):
        where = f"torque.generators.{action}"
        g = _table(gens, action, source, "torque.generators")
        unknown_keys(g, set(GEN_REQUIRED) | set(GEN_OPTIONAL) | _DOC, source, where, "key")
        v = {k: number(g, k, source, where, positive=k in ("T0", "omega_max", "omega_c", "m",
                                                              "sec_stiffness"))
             for k in GEN_REQUIRED}
        if v["Tmax"] <= v["T0"]:
            raise InputError(source, f"{where}.Tmax", f"must exceed T0 ({v['T0']:g}), got {v['Tmax']:g}")
        if not 0.0 < v["a_min"] <= 1.0:
            raise InputError(source, f"{where}.a_min", f"must be in (0, 1], got {v['a_min']:g}")
        if v["k2"] < 0.0:
            raise InputError(source, f"{where}.k2", f"must not be negative, got {v['k2']:g}")
        k_ecc = number(g, "k_ecc", source, where, positive=True) if "k_ecc" in g else K_ECC
        w_lo = number(g, "omega_cc_min", source, where) if "omega_cc_min" in g else None
        w_hi = number(g, "omega_cc_max", source, where) if "omega_cc_max" in g else None
        if w_lo is not None and w_lo >= 0.0:
            raise InputError(source, f"{where}.omega_cc_min", "must be negative (eccentric)")
        if w_hi is not None and w_hi <= 0.0:
            raise InputError(source, f"{where}.omega_cc_max", "must be positive (concentric)")
        off = number(g, "theta_offset", source, where) if "theta_offset" in g else GEN_OFFSET[i]
        gen[i] = pack_surface_row(v["T0"], v["omega_max"], v["omega_c"], v["a_min"], v["m"],
                                  v["omega_1"], v["k2"], v["theta_opt"], Tmax=v["Tmax"],
                                  k_sec=v["sec_stiffness"], k_ecc=k_ecc, omega_lo=w_lo,
                                  omega_hi=w_hi, theta_offset=off)
    bs = _table(table, "bowling_shoulder", source, "torque")
    unknown_keys(bs, {"max_torque"} | _DOC, source, "torque.bowling_shoulder", "key")
    gen[BOWLING_SHOULDER, T0] = number(bs, "max_torque", source, "torque.bowling_shoulder",
                                        positive=True)
    return gen


def pack_activations(table: dict, source: str | None = None,
                     allow_out_of_bounds: bool = False) -> np.ndarray:
    """``act`` float64[13, 7] from the ``[torque]`` table (rows: layout.ACTIONS), bounds-checked
    against Table 8.1 unless ``allow_out_of_bounds``."""
    acts = _table(table, "activations", source, "torque")
    unknown_keys(acts, set(ACTIONS), source, "torque.activations", "joint action")
    act = np.zeros((len(ACTIONS), ACT_NCOL))
    for i, action in enumerate(ACTIONS):
        where = f"torque.activations.{action}"
        a = _table(acts, action, source, "torque.activations")
        unknown_keys(a, set(COLUMNS) | _DOC, source, where, "key")
        vals = {c: number(a, c, source, where) for c in COLUMNS}
        check_activation_bounds(action, vals, source=source,
                                allow_out_of_bounds=allow_out_of_bounds)
        act[i] = [vals[c] for c in COLUMNS]
    return act


def pack_passive(table: dict, source: str | None = None) -> np.ndarray:
    """``passive`` float64[PAS_N] from the ``[torque]`` table's ``passive`` subtable."""
    p = _table(table, "passive", source, "torque")
    where = "torque.passive"
    unknown_keys(p, set(PASSIVE_SCALARS) | set(PASSIVE_BLOCKS)
                 | {"front_mtp_rest_q21", "front_mtp_model"} | _DOC, source, where, "key")
    out = np.zeros(PAS_N)
    for k, idx in PASSIVE_SCALARS.items():
        out[idx] = number(p, k, source, where, nonneg=True)
    out[MTP_Q0] = number(p, "front_mtp_rest_q21", source, where) if "front_mtp_rest_q21" in p else 0.0
    for k, (start, keys) in PASSIVE_BLOCKS.items():
        blk = _table(p, k, source, where)
        unknown_keys(blk, set(keys) | _DOC, source, f"{where}.{k}", "coefficient")
        for j, c in enumerate(keys):
            out[start + j] = number(blk, c, source, f"{where}.{k}")
    return out


def pack_torque_model(table: dict, source: str | None = None, allow_out_of_bounds: bool = False):
    """(gen, act, passive) from a ``[torque]`` table."""
    return (pack_generators(table, source), pack_activations(table, source, allow_out_of_bounds),
            pack_passive(table, source))
