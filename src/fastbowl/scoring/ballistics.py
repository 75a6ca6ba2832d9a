"""Drag-free flight of the released ball to the ground: the landing distance and its inverse.

Positions m, velocities m/s, model axes (x run-up direction, y up), gravity ``g`` < 0 (m/s^2,
the bowler file's value). The ground is y = ``ground`` (0: the floor the model stands on). Drag
is left out: the thesis models none, and the landing distance is used like for like (a
target's distance against a simulated one, or 9.1's release rule against the matched
delivery's). Its size: a 0.16 kg, 72 mm ball with C_d 0.45 at 35 m/s decelerates by about
8.5 m/s^2, which shortens a 0.4 s flight by roughly 0.7 m.
"""

from __future__ import annotations

import math

from fastbowl.simulate import ballistics as _law


def flight_time(height: float, vy: float, g: float = -9.81) -> float:
    """Time (s) from release at ``height`` above the ground with vertical velocity ``vy`` to y = 0
    (the law: fastbowl.simulate.ballistics)."""
    if g >= 0:
        raise ValueError("gravity must be negative (y up)")
    if height < 0:
        raise ValueError(f"release {height} m below the ground")
    return _law.flight_time(height, vy, -g)


def landing_distance(position, velocity, g: float = -9.81, ground: float = 0.0) -> float:
    """Horizontal distance (m) the ball travels from the release point ``position`` [x, y] with
    ``velocity`` [vx, vy] until it reaches y = ``ground``."""
    if g >= 0:
        raise ValueError("gravity must be negative (y up)")
    if float(position[1]) < ground:
        raise ValueError(f"release {position[1]} m below the ground")
    return float(_law.landing_distance(float(position[0]), float(position[1]), float(velocity[0]),
                                       float(velocity[1]), ground, -g))


def velocity_for_landing(speed: float, distance: float, height: float, g: float = -9.81) -> tuple[float, float]:
    """The release velocity [vx, vy] (m/s) of the given speed that lands ``distance`` m ahead from
    ``height`` m: the flatter of the two trajectories (the one below the maximum-range angle; a fast
    bowler's delivery, not a lob). ValueError if no angle reaches the distance."""
    if speed <= 0 or distance <= 0 or height <= 0:
        raise ValueError("speed, distance and height must be positive")

    def reach(theta):
        return speed * math.cos(theta) * flight_time(height, speed * math.sin(theta), g)

    # maximum range from a height: tan(theta*) = v / sqrt(v^2 + 2 |g| h)
    hi = math.atan(speed / math.sqrt(speed * speed - 2.0 * g * height))
    if reach(hi) < distance:
        raise ValueError(f"{distance} m is out of reach at {speed} m/s from {height} m "
                         f"(at most {reach(hi):.2f} m)")
    lo = -0.5 * math.pi
    for _ in range(200):  # reach() rises monotonically from 0 on [lo, hi]
        mid = 0.5 * (lo + hi)
        if reach(mid) < distance:
            lo = mid
        else:
            hi = mid
    theta = 0.5 * (lo + hi)
    return speed * math.cos(theta), speed * math.sin(theta)
