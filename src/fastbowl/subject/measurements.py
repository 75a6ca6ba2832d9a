"""Read and check a Yeadon (1990) measurement file (the ``yeadon`` package's text format).

The file holds ``name: value`` lines (``#`` starts a comment): the 95 measurements named in
``yeadon.Human.measnames``, ``measurementconversionfactor`` (to metres) and optionally
``totalmass`` (kg; -1 = not given). Every problem is reported as an InputError naming the
measurement, before ``yeadon`` sees the values (``yeadon`` itself prints and silently "fixes"
some bad stadia, and its mass scaling changes its class-wide densities).
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

from fastbowl.errors import InputError

#: Perimeters above this (m) are not a human's (the issue's plausibility rule).
MAX_PERIMETER_M = 3.0
#: Widths and depths above this (m) are not a human's.
MAX_WIDTH_M = 1.0
#: Lengths are checked against the height when given, else against this (m).
MAX_HEIGHT_M = 2.5

#: Lengths that must increase along each chain (else a solid has a negative height).
_CHAINS = (
    ("Ls1L", "Ls2L", "Ls3L", "Ls4L", "Ls5L"), ("Ls6L", "Ls7L", "Ls8L"),
    ("La2L", "La3L", "La4L"), ("La5L", "La6L", "La7L"),
    ("Lb2L", "Lb3L", "Lb4L"), ("Lb5L", "Lb6L", "Lb7L"),
    ("Lj1L", "Lj3L", "Lj4L", "Lj5L"), ("Lj6L", "Lj8L", "Lj9L"),
    ("Lk1L", "Lk3L", "Lk4L", "Lk5L"), ("Lk6L", "Lk8L", "Lk9L"),
)
#: (perimeter, width) pairs of stadia given by perimeter and width: 2 <= p/w <= pi.
_PERIM_WIDTH = (
    [(f"Ls{i}p", f"Ls{i}w") for i in range(4)]
    + [(f"L{s}{i}p", f"L{s}{i}w") for s in "ab" for i in range(4, 8)]
    + [(f"L{s}6p", f"L{s}6d") for s in "jk"]
    + [(f"L{s}{i}p", f"L{s}{i}w") for s in "jk" for i in (8, 9)]
)

#: Real stadia measured a little rounder than a stadium can be (p/w slightly above pi) are taken as
#: circles without a warning up to this ratio.
_ROUND_TOLERANCE = 1.02


class MeasurementWarning(UserWarning):
    """A measurement that yeadon will reinterpret (the warning names it)."""


_LINE = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*:\s*(.*?)\s*$")


def measurement_names() -> tuple[str, ...]:
    import yeadon

    return tuple(yeadon.Human.measnames)


@dataclass
class Measurements:
    """The 95 measurements in metres, the measured mass (kg or None) and where they came from."""

    values: dict[str, float]
    total_mass_kg: float | None
    source: str


def _number(src: str, key: str, text: str, lineno: int) -> float:
    try:
        v = float(text)
    except ValueError:
        raise InputError(src, key, f"line {lineno}: value {text!r} is not a number") from None
    if not math.isfinite(v):
        raise InputError(src, key, f"line {lineno}: value {text!r} is not finite")
    return v


def read_measurements(path: str | Path, height_m: float | None = None) -> Measurements:
    """Parse and check a measurement file; return the measurements in metres.

    ``height_m`` (m), when given, bounds every length. Raises InputError for a missing, unknown,
    repeated, non-numeric, zero or negative measurement, a perimeter over 3 m, a width over 1 m,
    a length over the height, or lengths out of order along a limb. A stadium whose
    perimeter/width ratio lies outside [2, pi] is treated as a circle (yeadon's rule) with a
    warning naming it.
    """
    src = str(path)
    try:
        text = Path(path).read_text()
    except FileNotFoundError:
        raise InputError(src, None, "file not found") from None
    except UnicodeDecodeError:
        raise InputError(src, None, "not a text file") from None
    names = measurement_names()
    raw: dict[str, float] = {}
    factor = None
    mass = None
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.split("#", 1)[0].strip()
        if not stripped:
            continue
        match = _LINE.match(stripped)
        if not match:
            raise InputError(src, None, f"line {lineno}: expected 'name: value', got {stripped!r}")
        key, value = match.groups()
        if key in raw or (key == "measurementconversionfactor" and factor is not None) \
                or (key == "totalmass" and mass is not None):
            raise InputError(src, key, f"line {lineno}: given more than once")
        if value == "":
            raise InputError(src, key, f"line {lineno}: no value")
        v = _number(src, key, value, lineno)
        if key == "measurementconversionfactor":
            if v <= 0:
                raise InputError(src, key, f"must be positive (e.g. 0.01 for cm), got {v}")
            factor = v
        elif key == "totalmass":
            mass = v
        elif key not in names:
            raise InputError(src, key, f"line {lineno}: unknown measurement name")
        else:
            raw[key] = v
    if factor is None:
        raise InputError(src, "measurementconversionfactor",
                         "missing (1 for metres, 0.01 for cm, 0.001 for mm)")
    missing = [n for n in names if n not in raw]
    if missing:
        raise InputError(src, ", ".join(missing[:8]) + (" ..." if len(missing) > 8 else ""),
                         f"missing measurement(s) ({len(missing)} of {len(names)})")
    if mass is not None and mass != -1 and not 20.0 <= mass <= 250.0:
        raise InputError(src, "totalmass", f"{mass} kg is implausible (expected 20-250 kg, or -1)")
    total_mass = None if mass in (None, -1) else mass
    values = {k: raw[k] * factor for k in names}
    check_measurements(values, src, height_m)
    return Measurements(values, total_mass, src)


def check_measurements(values: dict[str, float], src: str, height_m: float | None = None) -> None:
    """Check measurements in metres (see ``read_measurements``); raise InputError on the first problem."""
    limit = height_m if height_m is not None else MAX_HEIGHT_M
    for key, v in values.items():
        if v <= 0:
            raise InputError(src, key, f"must be positive, got {v:g} m")
        kind = key[-1]
        if kind == "p" and v > MAX_PERIMETER_M:
            raise InputError(src, key, f"perimeter {v:.3f} m is implausible (> {MAX_PERIMETER_M} m); "
                             "check measurementconversionfactor")
        if kind in "wd" and v > MAX_WIDTH_M:
            raise InputError(src, key, f"width/depth {v:.3f} m is implausible (> {MAX_WIDTH_M} m)")
        if kind == "L" and v > limit:
            what = f"the height {height_m} m" if height_m is not None else f"{MAX_HEIGHT_M} m"
            raise InputError(src, key, f"length {v:.3f} m is longer than {what}")
    for chain in _CHAINS:
        for a, b in zip(chain, chain[1:]):
            if not values[b] > values[a]:
                raise InputError(src, b, f"{b} = {values[b]:.4f} m must be greater than "
                                 f"{a} = {values[a]:.4f} m (lengths along a limb increase)")
    if values["Ls4d"] > values["Ls4w"]:
        warnings.warn(MeasurementWarning(f"{src}: Ls4d (depth {values['Ls4d']:.3f} m) exceeds Ls4w (width "
                      f"{values['Ls4w']:.3f} m); yeadon treats that stadium as a circle"), stacklevel=2)
    for p, w in _PERIM_WIDTH:
        ratio = values[p] / values[w]
        if not 2.0 <= ratio <= math.pi * _ROUND_TOLERANCE:
            warnings.warn(MeasurementWarning(f"{src}: {p}/{w}: perimeter/width = {ratio:.2f} is outside [2, pi], which no "
                          "stadium has; yeadon treats it as a circle of that perimeter "
                          f"({p} = {values[p]:.3f} m, {w} = {values[w]:.3f} m ignored)"), stacklevel=2)
