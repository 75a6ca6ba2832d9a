"""Lab axes → model axes, and gaps in marker trajectories.

Model axes (conventions.md §1): x horizontal in the direction of the run-up, y up, z = x × y
(out of the sagittal plane). The sagittal projection keeps (x, y) and drops z (thesis 5.5.3).

How the axes are chosen (each can be overridden):

- **Up**: the upward normal of the first force plate when there is one (a plate lies flat on
  the floor), else lab +Z (``POINT:Y_SCREEN`` is only a display hint). Override with ``up``.
- **Run-up direction**: the horizontal direction of the hip centre's displacement from the first
  to the last valid frame (the bowler runs through the volume). Override with
  ``direction="+x"``, ``"-y"``... (a lab axis; it must be horizontal).
- **Origin**: the lab origin; heights are lab heights along "up" (the force plate surface is
  normally at height 0).
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline

from fastbowl.errors import InputError

_AXES = {"x": 0, "y": 1, "z": 2}


def parse_axis(spec: str, src: str, what: str) -> np.ndarray:
    """'+x', '-z', 'y' → unit lab vector (3,)."""
    s = spec.strip().lower()
    sgn = -1.0 if s.startswith("-") else 1.0
    s = s.lstrip("+-")
    if s not in _AXES:
        raise InputError(src, what, f"{spec!r} is not a lab axis (use +x, -x, +y, -y, +z, -z)")
    v = np.zeros(3)
    v[_AXES[s]] = sgn
    return v


def model_frame(hip_centre: np.ndarray, up: np.ndarray, direction: np.ndarray | None,
                src: str) -> np.ndarray:
    """Rotation (3, 3) whose rows are the model x, y, z axes in lab coordinates.

    Args:
        hip_centre: (n_frames, 3) lab positions (m), NaN allowed, used when ``direction`` is None.
        up: (3,) upward unit vector in lab axes.
        direction: (3,) run-up direction in lab axes, or None to infer it.
    """
    up = up / np.linalg.norm(up)
    if direction is None:
        ok = np.flatnonzero(np.all(np.isfinite(hip_centre), axis=1))
        if ok.size < 2:
            raise InputError(src, "hip centre", "too few valid frames to find the run-up direction")
        d = hip_centre[ok[-1]] - hip_centre[ok[0]]
    else:
        d = np.asarray(direction, dtype=float)
    d = d - up * (d @ up)
    if np.linalg.norm(d) < 1e-3:
        raise InputError(src, "run-up direction", "the hip centre barely moves horizontally "
                         "(or the given direction is vertical); give --direction")
    x = d / np.linalg.norm(d)
    z = np.cross(x, up)
    return np.vstack([x, up, z])


def to_model(p: np.ndarray, frame: np.ndarray) -> np.ndarray:
    """(..., 3) lab positions or vectors → (..., 3) model coordinates (x, y, z)."""
    return p @ frame.T


def fill_gaps(name: str, xyz: np.ndarray, max_gap: int, src: str, label: str) -> tuple[np.ndarray, list]:
    """Fill interior NaN runs of at most ``max_gap`` frames by cubic interpolation.

    Args:
        xyz: (n_frames, 3) trajectory with NaN in gaps.

    Returns:
        (filled trajectory, list of {"point", "label", "first_frame", "last_frame"} filled).

    Raises InputError for a longer gap, or a gap touching the first or last frame.
    """
    bad = ~np.all(np.isfinite(xyz), axis=1)
    if not bad.any():
        return xyz, []
    n = len(bad)
    runs = []
    i = 0
    while i < n:
        if bad[i]:
            j = i
            while j + 1 < n and bad[j + 1]:
                j += 1
            runs.append((i, j))
            i = j + 1
        else:
            i += 1
    for a, b in runs:
        length = b - a + 1
        if a == 0 or b == n - 1:
            raise InputError(src, f"marker {label} ({name})",
                             f"missing in frames {a}-{b} at the edge of the trial; cannot fill")
        if length > max_gap:
            raise InputError(src, f"marker {label} ({name})",
                             f"gap of {length} frames ({a}-{b}, NaN or invalid residual) is longer "
                             f"than --max-gap {max_gap}")
    ok = np.flatnonzero(~bad)
    spl = CubicSpline(ok, xyz[ok], axis=0)
    out = xyz.copy()
    out[bad] = spl(np.flatnonzero(bad))
    return out, [{"point": name, "label": label, "first_frame": int(a), "last_frame": int(b)} for a, b in runs]
