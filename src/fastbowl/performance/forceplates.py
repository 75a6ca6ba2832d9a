"""Force-plate forces from the FORCE_PLATFORM parameters (plate types 2 and 4), in lab axes.

Type 2: six channels Fx, Fy, Fz, Mx, My, Mz in the plate's own axes (already in N, N·mm).
Type 4: six raw channels; forces and moments are CAL_MATRIX (6×6) times the channels.
The plate's axes come from its CORNERS (C3D convention: corner 1 is in the plate's +x,+y
quadrant, corners run 1→2→3→4): x̂ ∥ c1 − c2, ŷ ∥ c1 − c4, ẑ = x̂ × ŷ. This is the convention
ezc3d's own force-platform module uses, and the tests check that both agree on the real files.

Sign: C3D writers disagree on whether the channels give the force ON the plate or the reaction
ON the subject. fastbowl reports the ground reaction force on the bowler (vertical component
positive when loaded). With ``sign="auto"`` a plate whose largest vertical excursion is
negative is flipped, and :attr:`PlateForces.flipped` says so; ``"as-is"`` and ``"flip"`` force
the choice.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fastbowl.errors import InputError
from fastbowl.performance.c3d_read import C3DTrial

CONTACT_THRESHOLD_N = 25.0  # thesis section 5.5.1: first frame with the force above 25 N


@dataclass
class PlateForces:
    """One plate's ground reaction force.

    Attributes:
        index: 0-based plate number in FORCE_PLATFORM.
        type: plate type (2 or 4).
        force: (n_samples, 3) force in lab axes (N), the reaction on the subject.
        rotation: (3, 3) plate axes as columns in lab axes.
        normal_up: (3,) unit lab vector of the plate's upward normal.
        flipped: True when the channel signs were flipped to give the reaction on the subject.
    """

    index: int
    type: int
    force: np.ndarray
    rotation: np.ndarray
    normal_up: np.ndarray
    flipped: bool

    @property
    def vertical(self) -> np.ndarray:
        """(n_samples,) force along the plate's upward normal (N)."""
        return self.force @ self.normal_up


def _corners(trial: C3DTrial, n: int) -> np.ndarray:
    c = np.asarray(trial.param("FORCE_PLATFORM", "CORNERS"), dtype=float)
    c = c.reshape(3, 4, n) if c.size == 12 * n else None
    if c is None:
        raise InputError(trial.path, "FORCE_PLATFORM:CORNERS", f"expected 3×4×{n} values")
    return c


def _rotation(corners: np.ndarray, src: str, i: int) -> np.ndarray:
    """Plate axes (columns) in lab axes from the 3×4 corner array of one plate."""
    c1, c2, c4 = corners[:, 0], corners[:, 1], corners[:, 3]
    x = c1 - c2
    y = c1 - c4
    z = np.cross(x, y)
    if np.linalg.norm(x) < 1e-9 or np.linalg.norm(z) < 1e-9:
        raise InputError(src, "FORCE_PLATFORM:CORNERS", f"plate {i + 1}: degenerate corners")
    y = np.cross(z, x)
    return np.column_stack([v / np.linalg.norm(v) for v in (x, y, z)])


def plate_forces(trial: C3DTrial, sign: str = "auto") -> list[PlateForces]:
    """All plates' forces in lab axes; [] when the file has no FORCE_PLATFORM block or plates.

    Raises InputError for an unsupported plate type, a channel number outside the analog
    channels, or a malformed CAL_MATRIX.
    """
    src = trial.path
    used = trial.param("FORCE_PLATFORM", "USED")
    n = int(np.atleast_1d(used)[0]) if used is not None and np.size(used) else 0
    if n == 0 or trial.analogs.size == 0:
        return []
    types = np.atleast_1d(np.asarray(trial.param("FORCE_PLATFORM", "TYPE"), dtype=int))
    chan = np.asarray(trial.param("FORCE_PLATFORM", "CHANNEL"), dtype=int)
    if types.size < n or chan.size < 6 * n:
        raise InputError(src, "FORCE_PLATFORM", f"USED = {n} but TYPE/CHANNEL describe fewer plates")
    chan = chan.reshape(-1, n)  # rows = channel slot, columns = plate (ezc3d layout)
    corners = _corners(trial, n)
    out = []
    for i in range(n):
        t = int(types[i])
        if t not in (2, 4):
            raise InputError(src, "FORCE_PLATFORM:TYPE",
                             f"plate {i + 1} is type {t}; fastbowl reads types 2 and 4")
        ch = chan[:6, i] - 1
        if np.any(ch < 0) or np.any(ch >= trial.analogs.shape[0]):
            raise InputError(src, "FORCE_PLATFORM:CHANNEL",
                             f"plate {i + 1} uses channels {list(ch + 1)}, file has {trial.analogs.shape[0]}")
        raw = trial.analogs[ch]  # (6, n_samples)
        if t == 4:
            cal = np.asarray(trial.param("FORCE_PLATFORM", "CAL_MATRIX"), dtype=float)
            if cal.size < 36 * n:
                raise InputError(src, "FORCE_PLATFORM:CAL_MATRIX", f"plate {i + 1} (type 4) has no 6×6 matrix")
            m = cal.reshape(6, 6, n)[:, :, i]
            store = trial.param("FORCE_PLATFORM", "MATRIX_STORE", ["BYCOLUMN"])
            # ezc3d returns CAL_MATRIX as (row, column, plate); MATRIX_STORE = BYROW means the
            # file was written row-major, so the 6×6 block must be transposed.
            if store and str(store[0]).strip().upper() == "BYROW":
                m = m.T
            raw = m @ raw
        rot = _rotation(corners[:, :, i], src, i)
        f = (rot @ raw[:3]).T  # (n_samples, 3) lab axes
        up = -rot[:, 2]  # C3D plates have z into the plate (downward), so −ẑ is up
        if up[np.argmax(np.abs(up))] < 0:
            up = -up  # a plate described with z up
        vert = f @ up
        flipped = False
        if sign == "flip" or (sign == "auto" and abs(vert.min()) > abs(vert.max())):
            f = -f
            flipped = True
        elif sign not in ("auto", "as-is", "flip"):
            raise ValueError(f"sign must be auto, as-is or flip, not {sign!r}")
        out.append(PlateForces(index=i, type=t, force=f, rotation=rot, normal_up=up, flipped=flipped))
    return out


def first_above(vertical: np.ndarray, threshold: float = CONTACT_THRESHOLD_N) -> int | None:
    """Index of the first sample whose value exceeds ``threshold`` (N), or None."""
    idx = np.flatnonzero(np.asarray(vertical) > threshold)
    return int(idx[0]) if idx.size else None


#: a plate is certainly loaded above this vertical force (N): the noise floor is measured on the
#: samples before the first one above it, less :data:`NOISE_GUARD_S`
LOADED_N = 200.0
NOISE_GUARD_S = 0.01
#: the contact threshold is the thesis's 25 N or this many noise SDs above the baseline, whichever
#: is larger: with Gaussian noise one pre-contact sample in 3.5 million crosses 5 SD
NOISE_FLOOR_SD = 5.0


@dataclass
class NoiseFloor:
    """The vertical force before contact: ``baseline`` (median, N), ``sd`` (1.4826 x the median
    absolute deviation, N), the ``samples`` it was measured on, and the contact ``threshold``
    above the baseline: max(25 N, 5 SD) (N)."""

    baseline: float
    sd: float
    samples: int

    @property
    def threshold(self) -> float:
        return max(CONTACT_THRESHOLD_N, NOISE_FLOOR_SD * self.sd)


def noise_floor(vertical: np.ndarray, rate: float) -> NoiseFloor:
    """The noise floor of a plate's vertical force (N) before the front foot loads it: the
    samples up to :data:`NOISE_GUARD_S` before the first above :data:`LOADED_N` (all samples
    when it never is). Median and MAD, so a few spikes do not move it."""
    v = np.asarray(vertical, dtype=float)
    j = first_above(v, LOADED_N)
    end = v.size if j is None else max(0, j - int(round(NOISE_GUARD_S * rate)))
    quiet = v[:end]
    if quiet.size < 5:
        return NoiseFloor(0.0, 0.0, int(quiet.size))
    med = float(np.median(quiet))
    return NoiseFloor(med, float(1.4826 * np.median(np.abs(quiet - med))), int(quiet.size))


def contact_onset(vertical: np.ndarray, floor: NoiseFloor) -> int | None:
    """Front foot contact (5.5.1): the first sample above the baseline + 25 N, found robustly to
    noise: the first sample above baseline + ``floor.threshold``, then back along the samples
    while they stay above baseline + 25 N (the thesis's threshold where the noise allows it).
    None if the force never crosses."""
    v = np.asarray(vertical, dtype=float) - floor.baseline
    j = first_above(v, floor.threshold)
    if j is None:
        return None
    while j > 0 and v[j - 1] > CONTACT_THRESHOLD_N:
        j -= 1
    return j


def crossing_time(vertical: np.ndarray, j: int, level: float, rate: float) -> float:
    """The instant (s, sample 0 = 0) the force crossed ``level`` (N) between samples j - 1 and j,
    linearly interpolated (j itself when j = 0 or the samples do not bracket it)."""
    if j <= 0:
        return 0.0
    a, b = float(vertical[j - 1]), float(vertical[j])
    if not a <= level < b:
        return j / rate
    return (j - 1 + (level - a) / (b - a)) / rate


def signed_extreme(x: np.ndarray) -> float:
    """The value of largest magnitude, with its sign (0 for no samples): a peak force as
    ``fastbowl simulate`` reports ``peak_grf_N`` (the braking peak of the horizontal force is
    negative)."""
    x = np.asarray(x, dtype=float)
    hi, lo = float(x.max(initial=0.0)), float(x.min(initial=0.0))
    return hi if abs(hi) >= abs(lo) else lo
