"""Key instants and the ball release velocity (thesis sections 5.5.1, 5.6.6, 7.2.2.2).

- Front foot contact (FFC): the first force sample whose vertical force exceeds 25 N.
- Ball release (BR): the first marker frame after FFC at which the ball-marker-to-wrist-centre
  distance has grown by more than 2 cm over its value while the ball was held. "While held" is
  taken as the median distance from FFC up to that frame (robust to marker noise; the grip is
  at a steady distance). The search starts at FFC.
- Release-window start (section 7.2.2.2): the last frame before BR at which the distance was
  still "constant", taken as within ``hold_tolerance`` (default 5 mm) of the held value.
- Ball release velocity: a least-squares fit over 10 frames from BR of x(t) = x0 + vx t
  (no horizontal force) and y(t) = y0 + vy t + g t²/2 (gravity only), at t = 0 = BR.
"""

from __future__ import annotations

import numpy as np

from fastbowl.errors import InputError

RELEASE_GROWTH_M = 0.02
RELEASE_FIT_FRAMES = 10


def ball_release_frame(dist: np.ndarray, start: int, src: str,
                       growth: float = RELEASE_GROWTH_M, hold_tolerance: float = 0.005) -> tuple[int, int, float]:
    """(release frame, release-window start frame, held distance m) from the distance series (n,)."""
    for k in range(start + 1, dist.size):
        held = float(np.median(dist[start:k]))
        if dist[k] - held > growth:
            w = k - 1
            while w > start and abs(dist[w] - held) > hold_tolerance:
                w -= 1
            return k, w, held
    raise InputError(src, "ball marker", f"the ball-to-wrist distance never grows by more than "
                     f"{growth * 100:.0f} cm after front foot contact: no ball release in the trial")


def release_velocity(t: np.ndarray, ball: np.ndarray, g: float = -9.81) -> tuple[np.ndarray, float]:
    """Ball velocity (2,) m/s at t[0] from positions ball (n, 2) m at times t (n,) s.

    Returns (velocity, RMS fit residual in m).
    """
    tt = t - t[0]
    a = np.column_stack([np.ones_like(tt), tt])
    cx, rx, *_ = np.linalg.lstsq(a, ball[:, 0], rcond=None)
    cy, ry, *_ = np.linalg.lstsq(a, ball[:, 1] - 0.5 * g * tt ** 2, rcond=None)
    res = np.concatenate([ball[:, 0] - a @ cx, ball[:, 1] - 0.5 * g * tt ** 2 - a @ cy])
    return np.array([cx[1], cy[1]]), float(np.sqrt(np.mean(res ** 2)))
