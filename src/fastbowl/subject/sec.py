"""Series elastic component (SEC) stiffness from muscle architecture (thesis eqs 6.6-6.9, Appendix 6).

For each joint action the muscles act in parallel, so ``k_SEC = sum_i k_i`` (eq 6.6), with

    k_i = T_iso * [d_i PCSA_i cos(a_i) / sum_j d_j PCSA_j cos(a_j)] / dtheta_i      (eq 6.7)
    dtheta_i = 0.05 * L_SEC,i / d_i                                                   (eq 6.8)
    L_SEC = L_t + L_m - L_f cos(a)                                                    (eq 6.9)

T_iso is the peak isometric torque of the action (Nm): the share of each muscle stretches its SEC by
5% (Finni and Komi 2002). Muscle lengths are scaled by the bowler's height over the literature's
reference height; moment arms by the height over their own reference height.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from fastbowl.errors import InputError
from fastbowl.schema import load_toml, number

#: SEC strain at maximal isometric torque (Finni and Komi 2002; thesis section 6.2.1.5).
SEC_STRAIN = 0.05

_MUSCLE_KEYS = {"joint_action", "name", "region", "pennation_deg", "belly_length_mm",
                "fibre_length_mm", "tendon_length_mm", "pcsa_mm2", "moment_arm_mm",
                "thesis_lsec_scaled_mm", "thesis_k_nm_rad", "note"}
_NUMERIC = ("pennation_deg", "belly_length_mm", "fibre_length_mm", "tendon_length_mm",
            "pcsa_mm2", "moment_arm_mm")


@dataclass(frozen=True)
class Muscle:
    """One muscle's architecture (mm, mm^2, degrees, as tabulated in the literature)."""

    joint_action: str
    name: str
    region: str
    pennation_deg: float
    belly_length_mm: float
    fibre_length_mm: float
    tendon_length_mm: float
    pcsa_mm2: float
    moment_arm_mm: float


@dataclass(frozen=True)
class MuscleStiffness:
    name: str
    lsec_m: float          #: scaled SEC length, m
    moment_arm_m: float    #: scaled moment arm, m
    share: float           #: fraction of T_iso carried (eq 6.7 bracket)
    dtheta_rad: float      #: SEC angle change at T_iso (eq 6.8)
    k_nm_rad: float        #: stiffness, Nm/rad


@dataclass(frozen=True)
class ActionStiffness:
    joint_action: str
    t_iso_nm: float
    k_sec_nm_rad: float
    muscles: tuple[MuscleStiffness, ...]


@dataclass(frozen=True)
class Architecture:
    """A muscle table: the muscles and, per region, the reference heights of its lengths."""

    muscles: tuple[Muscle, ...]
    regions: dict
    source: str

    def actions(self) -> list[str]:
        seen: list[str] = []
        for m in self.muscles:
            if m.joint_action not in seen:
                seen.append(m.joint_action)
        return seen


def default_architecture_path() -> Path:
    """The shipped Appendix 6 table (``fastbowl/subject/data/felton2014_muscles.toml``)."""
    return Path(str(resources.files("fastbowl.subject") / "data" / "felton2014_muscles.toml"))


def load_architecture(path: str | Path | None = None) -> Architecture:
    """Read and check a muscle-architecture TOML (format of the shipped ``felton2014_muscles.toml``)."""
    path = Path(path) if path is not None else default_architecture_path()
    src = str(path)
    data = load_toml(path)
    regions = data.get("regions", {})
    rows = data.get("muscle")
    if not isinstance(rows, list) or not rows:
        raise InputError(src, "muscle", "no [[muscle]] tables")
    muscles = []
    for i, row in enumerate(rows):
        where = f"muscle[{i}]" + (f" ({row.get('name')})" if isinstance(row, dict) and "name" in row else "")
        unknown = set(row) - _MUSCLE_KEYS
        if unknown:
            raise InputError(src, where, f"unknown key(s) {sorted(unknown)}")
        for key in ("joint_action", "name", "region") + _NUMERIC:
            if key not in row:
                raise InputError(src, f"{where}.{key}", "missing")
        for key in _NUMERIC:
            v = number(row, key, src, where)
            if v < 0 or (v == 0 and key != "pennation_deg"):
                raise InputError(src, f"{where}.{key}", f"must be positive, got {v}")
        if row["pennation_deg"] >= 90:
            raise InputError(src, f"{where}.pennation_deg", "must be below 90 degrees")
        if row["region"] not in regions:
            raise InputError(src, f"{where}.region", f"region {row['region']!r} has no [regions] table")
        muscles.append(Muscle(**{k: row[k] for k in ("joint_action", "name", "region") + _NUMERIC}))
    return Architecture(tuple(muscles), regions, data.get("source", src))


def lsec_mm(m: Muscle) -> float:
    """Unscaled SEC length (eq 6.9, Pierrynowski 1995), mm."""
    return m.tendon_length_mm + m.belly_length_mm - m.fibre_length_mm * math.cos(math.radians(m.pennation_deg))


def _scale(region: dict, key: str, height_m: float | None) -> float:
    ref = region.get(key)
    if ref is None or height_m is None:
        return 1.0
    return height_m / ref


def action_stiffness(arch: Architecture, joint_action: str, t_iso_nm: float,
                     height_m: float | None = None, strain: float = SEC_STRAIN) -> ActionStiffness:
    """SEC stiffness of one joint action (Nm/rad) for a bowler of ``height_m`` (m).

    ``height_m=None`` uses the table's lengths as they stand (no scaling).
    """
    rows = [m for m in arch.muscles if m.joint_action == joint_action]
    if not rows:
        raise KeyError(joint_action)
    if not (t_iso_nm > 0 and math.isfinite(t_iso_nm)):
        raise ValueError(f"T_iso for {joint_action} must be positive, got {t_iso_nm}")
    d = [m.moment_arm_mm * 1e-3 * _scale(arch.regions[m.region], "moment_arm_reference_height_m", height_m)
         for m in rows]
    L = [lsec_mm(m) * 1e-3 * _scale(arch.regions[m.region], "reference_height_m", height_m) for m in rows]
    weights = [di * m.pcsa_mm2 * math.cos(math.radians(m.pennation_deg)) for di, m in zip(d, rows)]
    total = sum(weights)
    out = []
    for m, di, Li, w in zip(rows, d, L, weights):
        dtheta = strain * Li / di
        k = t_iso_nm * (w / total) / dtheta
        out.append(MuscleStiffness(m.name, Li, di, w / total, dtheta, k))
    return ActionStiffness(joint_action, t_iso_nm, sum(x.k_nm_rad for x in out), tuple(out))
