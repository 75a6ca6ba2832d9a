"""Body fat percentage from the six Yuhasz (1967) skinfolds (thesis section 6.1).

    male:   %fat = 0.1051 * S + 2.585
    female: %fat = 0.1548 * S + 3.580

with S the sum (mm) of the triceps, subscapular, supraspinale, abdominal, front thigh and medial
calf skinfolds. The thesis bowler's 7.7% corresponds to S = 48.7 mm with the male equation.
"""

from __future__ import annotations

from pathlib import Path

from fastbowl.errors import InputError
from fastbowl.schema import load_toml, number

SITES = ("triceps", "subscapular", "supraspinale", "abdominal", "thigh", "calf")
_COEFFICIENTS = {"male": (0.1051, 2.585), "female": (0.1548, 3.580)}
#: A single skinfold thicker than this (mm) is taken to be a typing error, not a measurement.
MAX_SKINFOLD_MM = 80.0


def yuhasz_body_fat(skinfolds_mm: dict[str, float], sex: str = "male") -> float:
    """Body fat % from the six skinfolds (mm) by the Yuhasz equation for ``sex``."""
    if sex not in _COEFFICIENTS:
        raise ValueError(f"sex must be 'male' or 'female', got {sex!r}")
    a, b = _COEFFICIENTS[sex]
    return a * sum(float(skinfolds_mm[s]) for s in SITES) + b


def read_skinfolds(path: str | Path) -> tuple[dict[str, float], str]:
    """Read a skinfold TOML: the six sites in mm, optional ``sex = "male"|"female"`` (default male).

    Raises InputError naming the site for a missing, unknown, non-numeric or implausible value.
    """
    src = str(path)
    data = load_toml(path)
    sex = data.pop("sex", "male")
    if sex not in _COEFFICIENTS:
        raise InputError(src, "sex", f"must be 'male' or 'female', got {sex!r}")
    data.pop("source", None)
    unknown = set(data) - set(SITES)
    if unknown:
        raise InputError(src, ", ".join(sorted(unknown)),
                         f"unknown skinfold site(s); expected {', '.join(SITES)} (mm)")
    out = {}
    for site in SITES:
        if site not in data:
            raise InputError(src, site, "missing (the Yuhasz equation needs all six skinfolds, mm)")
        v = number(data, site, src, "")
        if v <= 0:
            raise InputError(src, site, f"must be positive (mm), got {v}")
        if v > MAX_SKINFOLD_MM:
            raise InputError(src, site, f"{v} mm is implausible for a skinfold (> {MAX_SKINFOLD_MM} mm)")
        out[site] = float(v)
    return out, sex
