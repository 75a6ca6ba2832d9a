"""The wobbling masses' springs (thesis section 4.3): each wobbling element hangs on two cubic
radial spring-dampers of zero rest length between a point of its rigid segment and a point of
itself (layout.SPRINGS), F = -(k s^3 + c ds/dt) e, with s the distance and e the unit vector
from the rigid-side to the wobbling-side point."""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True, inline="always")
def spring_force(k, c, rx, ry, vx, vy):
    """(on, Fx, Fy): the force (N) on the wobbling-side point, r = (rx, ry) m its position and
    v = (vx, vy) m/s its velocity relative to the rigid-side point (which takes -F). ``on`` is
    False when the points coincide (no direction; F = 0)."""
    dist = math.sqrt(rx * rx + ry * ry)
    if dist > 1e-15:
        ex = rx / dist
        ey = ry / dist
        sd = ex * vx + ey * vy
        mag = -(k * dist * dist * dist + c * sd)
        return True, mag * ex, mag * ey
    return False, 0.0, 0.0


@njit(cache=True, inline="always")
def spring_energy(k, rx, ry):
    """Energy (J) stored in a spring stretched by r = (rx, ry) m: k s^4 / 4."""
    s2 = rx * rx + ry * ry
    return 0.25 * k * (s2 * s2)
