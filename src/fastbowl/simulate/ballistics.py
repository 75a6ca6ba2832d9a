"""Drag-free flight of the released ball: the one place the law is written.

Compiled functions of scalars with a Python entry: the integrator's release rule calls them in
compiled code, the score functions (fastbowl.scoring.ballistics) from Python. Gravity ``g`` is the magnitude (m/s^2, > 0); heights in m above
the ground, velocities m/s (x forward, y up).
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def flight_time(height, vy, g):
    """Time (s) from release ``height`` m above the ground with vertical velocity ``vy`` until
    the ball reaches the ground (0 if it never leaves it: a release below the ground)."""
    disc = vy * vy + 2.0 * g * height
    if disc < 0.0:
        return 0.0
    return (vy + math.sqrt(disc)) / g


@njit(cache=True)
def landing_distance(x, y, vx, vy, ground, g):
    """Horizontal travel (m) of a ball released at (x, y) with velocity (vx, vy) until it falls
    to height ``ground``."""
    return vx * flight_time(y - ground, vy, g)
